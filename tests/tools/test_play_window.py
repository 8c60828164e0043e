"""`snhc play` in a real glfw window under Xvfb, driven by real X key events (xdotool).

Each window runs in its own process (never EGL and GLX in one process: docs/platform.md).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
SNHC = [sys.executable, "-m", "snhc.tools.cli"]

# Start the player, wait for its screenshot, then use the mouse ($MOUSE: xdotool commands, each
# one word with ':' and ',' for spaces, WID for the window) and press keys ($KEYS) in its window,
# and wait for it.
SCRIPT = r"""
set -u
"$@" &
pid=$!
for _ in $(seq 1 600); do
  [ -f "$SHOT" ] && break; kill -0 $pid 2>/dev/null || break; sleep 0.05
done
if kill -0 $pid 2>/dev/null; then
  wid=$(timeout 20 xdotool search --sync --limit 1 --name "snhc play")
  xdotool windowfocus --sync "$wid"
  for step in ${MOUSE:-}; do  # a:b,c -> xdotool a b c; WID -> the window's id
    step=${step//WID/$wid}; xdotool ${step//[:,]/ }; sleep 0.1
  done
  for key in $KEYS; do xdotool key "$key"; sleep 0.1; done
fi
wait $pid
"""


def need_tools() -> None:
    missing = [t for t in ("xvfb-run", "xdotool") if shutil.which(t) is None]
    if missing:
        reason = f"window test needs {', '.join(missing)} (apt-get install -y xvfb xauth xdotool)"
        if os.environ.get("CI") == "true":
            pytest.fail(reason)
        pytest.skip(reason)


def play_under_xvfb(tmp_path: Path, keys: str, *args: str,
                    mouse: str = "") -> tuple[subprocess.CompletedProcess, Path]:
    shot = tmp_path / "shot.png"
    env = {**os.environ, "SHOT": str(shot), "KEYS": keys, "MOUSE": mouse, "OMP_NUM_THREADS": "1"}
    cmd = ["xvfb-run", "-a", "-s", "-screen 0 800x600x24", "bash", "-c", SCRIPT, "play",
           *SNHC, "play", *args, "--screenshot", str(shot), "--quit-after", "60"]
    done = subprocess.run(cmd, cwd=REPO, env=env, capture_output=True, text=True, timeout=120)
    return done, shot


def picture(shot: Path, size: tuple[int, int] | None = None) -> np.ndarray:
    """The screenshot as (H, W, 3) RGB, checked to be of `size` (W, H) and not empty."""
    from PIL import Image

    rgb = np.asarray(Image.open(shot).convert("RGB"))
    if size is not None:
        assert rgb.shape == (size[1], size[0], 3)
    assert rgb.reshape(-1, 3).std(axis=0).max() > 10, "the screenshot is empty"
    return rgb


@pytest.mark.slow
@pytest.mark.window
def test_play_opens_a_window_draws_and_quits_on_escape(tmp_path, data_file):
    need_tools()
    applause = data_file("bap/epfl_1998/applause.bap")
    nancy = data_file("vrml/nancy_3name3d_v1.2b.wrl")
    done, shot = play_under_xvfb(tmp_path, "bracketright bracketright bracketleft l space "
                                 "Home Right Right Escape", str(applause), "--body", str(nancy),
                                 "--size", "480x360", "-v")  # -v: the BAP report
    assert done.returncode == 0, done.stdout + done.stderr
    # space paused, two Rights stepped two frames, Esc quit (not the 60 s time limit)
    assert "quit: escape at frame" in done.stdout and "(paused)" in done.stdout, done.stdout
    # ] ] [ doubled, doubled and halved the speed; L turned the loop on; Home went back to
    # frame 0, from where the two steps land on frame 2
    assert "quit: escape at frame 2 (paused), speed 2x, loop on" in done.stdout, done.stdout
    assert "dropped 32 BAPs" in done.stdout  # the fold/drop report for Nancy
    rgb = picture(shot, (480, 360))
    top = rgb[:20].astype(int)  # the status line is drawn over the top rows
    assert np.abs(top - np.median(top, axis=(0, 1))).max() > 80


@pytest.mark.slow
@pytest.mark.window
def test_play_takes_a_bvh_and_a_bap_beside_it(tmp_path, data_file):
    need_tools()
    walk = data_file("bvh/cmu_walk.bvh")
    applause = data_file("bap/epfl_1998/applause.bap")
    done, shot = play_under_xvfb(tmp_path, "Escape", str(walk), "--with", str(applause),
                                 "--size", "320x240")
    assert done.returncode == 0, done.stdout + done.stderr
    assert f"note: {walk}: CMU/Daz names: 19 joints mapped" in done.stdout
    assert "quit: escape at frame" in done.stdout, done.stdout
    picture(shot, (320, 240))


@pytest.mark.slow
@pytest.mark.window
def test_play_crossfades_a_bap_into_a_bvh_in_a_loop(tmp_path, data_file):
    """`snhc play a.bap b.bvh --crossfade 0.5 --loop`: one scene, the sequence's length."""
    need_tools()
    applause = data_file("bap/epfl_1998/applause.bap")
    walk = data_file("bvh/cmu_walk.bvh")
    done, shot = play_under_xvfb(tmp_path, "Escape", str(applause), str(walk), "--crossfade",
                                 "0.5", "--loop", "--size", "320x240")
    assert done.returncode == 0, done.stdout + done.stderr
    assert "quit: escape at frame" in done.stdout and "loop on" in done.stdout, done.stdout
    picture(shot, (320, 240))


@pytest.mark.slow
@pytest.mark.window
def test_mouse_drag_orbits_and_the_wheel_zooms_in_the_real_window(tmp_path, data_file):
    """Real X pointer events: a left-drag of 100 px right and 50 px down, two wheel notches."""
    import math
    import re

    from snhc.content.load import load_body
    from snhc.engine.engine import Engine
    from snhc.engine.render.camera import Camera
    from snhc.engine.sources import open_source

    need_tools()
    applause = data_file("bap/epfl_1998/applause.bap")
    nancy = data_file("vrml/nancy_3name3d_v1.2b.wrl")
    mouse = ("mousemove:--window:WID:100,100 mousedown:1 mousemove:--window:WID:200,150 "
             "mouseup:1 click:4 click:4")
    done, _ = play_under_xvfb(tmp_path, "Escape", str(applause), "--body", str(nancy),
                              "--size", "480x360", mouse=mouse)
    assert done.returncode == 0, done.stdout + done.stderr
    found = re.search(r"view: yaw (\S+) deg, pitch (\S+) deg, distance (\S+)", done.stdout)
    assert found, done.stdout
    yaw, pitch, distance = (float(v) for v in found.groups())
    # grab-and-turn: 100 px right turns the eye 45 degrees toward -yaw; 50 px down raises it
    assert math.remainder(yaw - 0.0, 360) == pytest.approx(-45.0, abs=0.1)
    assert pitch == pytest.approx(22.5, abs=0.1)
    engine = Engine()  # the distance the window framed Nancy at on load, without GL
    engine.add_lineup(load_body(nancy), [(open_source(applause), 0.0)])
    points = engine.view_points()
    box = [points.min(axis=0), points.max(axis=0)]
    framed = Camera.preset("front", box, 480 / 360, points=points).distance
    assert distance == pytest.approx(framed * 0.9 ** 2, rel=1e-3)  # two notches toward the screen


def test_without_a_display_play_points_to_render(data_file):
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    applause = data_file("bap/epfl_1998/applause.bap")
    done = subprocess.run([*SNHC, "play", str(applause)], cwd=REPO, env=env,
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 1
    assert "no display" in done.stderr and "snhc render" in done.stderr
    assert "Traceback" not in done.stderr


LIVE = r"""
import sys, threading, time
import numpy as np
from PIL import Image
from snhc.content.load import load_body
from snhc.engine.loop.window import play_window
from snhc.engine.sources.live import LiveSource

src = LiveSource(fps=25.0, name="test stream")
stop = threading.Event()

def produce():  # a head that nods: BAP 50 skullbase_tilt, +-20 degrees
    k = 0
    while not stop.is_set():
        values = np.zeros(296, np.int64); mask = np.zeros(296, bool)
        values[49], mask[49] = int(34907 * np.sin(k / 5)), True
        src.push(k, values, mask); k += 1; time.sleep(0.01)

threading.Thread(target=produce, daemon=True).start()
body = load_body(sys.argv[1])
player = play_window(src, body, size=(320, 240), screenshot=sys.argv[2], screenshot_frame=5,
                     quit_after=1.5, report=False)
stop.set()
print(player.quit_reason, player.clock.frames, src.newest().serial > 0)
"""


@pytest.mark.slow
@pytest.mark.window
def test_a_live_source_plays_in_the_window(tmp_path, data_file):
    need_tools()
    shot = tmp_path / "live.png"
    nancy = data_file("vrml/nancy_3name3d_v1.2b.wrl")
    done = subprocess.run(["xvfb-run", "-a", "-s", "-screen 0 800x600x24", sys.executable, "-c",
                           LIVE, str(nancy), str(shot)], cwd=REPO, capture_output=True,
                          text=True, timeout=120, env={**os.environ, "OMP_NUM_THREADS": "1"})
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["time", "limit", "None", "True"]
    picture(shot)


FRAMING = r"""
import json, sys
import numpy as np
from snhc.content.load import load_body
from snhc.engine.engine import Engine
from snhc.engine.loop.window import WindowBackend
from snhc.engine.sources import open_source

body = load_body(sys.argv[1])
backend = WindowBackend((320, 240), "snhc framing", camera="three-quarter")
engine = Engine(backend.renderer)
engine.add_lineup(body, [(open_source(sys.argv[2]), 0.0), (open_source(sys.argv[3]), 0.5)])
backend.attach(engine)
engine.update(1.0)
np.save(sys.argv[4], backend.window.screenshot())
cam, floor = engine.camera, backend.renderer.floor
print(json.dumps({"camera": [cam.yaw, cam.pitch, cam.distance, cam.aspect, *cam.target],
                  "floor": [floor.y, *floor.center, floor.extent, floor.tile],
                  "window_camera_is_the_scenes": backend.window.camera is cam}))
backend.close()
"""


@pytest.mark.slow
@pytest.mark.window
def test_the_window_frames_the_scene_as_the_headless_render_does(tmp_path, data_file, ctx):
    """One framing rule: under Xvfb the window's camera and floor for a lineup of two are the
    headless ones exactly (the window used to put the floor under the first character only),
    and it draws the same picture (to 1/255 a channel: GLX's framebuffer rounds a hair
    differently from EGL's)."""
    import json

    from snhc.content.load import load_body
    from snhc.engine.loop.headless import scene_engine
    from snhc.engine.sources import open_source

    need_tools()
    nancy = data_file("vrml/nancy_3name3d_v1.2b.wrl")
    applause, welcome = (data_file(f"bap/epfl_1998/{n}.bap") for n in ("applause", "welcome"))
    shot = tmp_path / "window.npy"
    done = subprocess.run(["xvfb-run", "-a", "-s", "-screen 0 800x600x24", sys.executable, "-c",
                           FRAMING, str(nancy), str(applause), str(welcome), str(shot)],
                          cwd=REPO, capture_output=True, text=True, timeout=120,
                          env={**os.environ, "OMP_NUM_THREADS": "1"})
    assert done.returncode == 0, done.stderr
    window = json.loads(done.stdout.splitlines()[-1])
    engine = scene_engine(load_body(nancy), [(open_source(applause), 0.0),
                                                 (open_source(welcome), 0.5)],
                          (320, 240), "three-quarter", ctx=ctx)
    cam, floor = engine.camera, engine.renderer.floor
    assert window["camera"] == [cam.yaw, cam.pitch, cam.distance, cam.aspect, *cam.target]
    assert window["floor"] == [floor.y, *floor.center, floor.extent, floor.tile]
    assert window["window_camera_is_the_scenes"]
    engine.update(1.0)
    headless = engine.renderer.read_rgb()
    drawn = np.load(shot)
    assert drawn.shape == headless.shape
    assert np.abs(drawn.astype(int) - headless).max() <= 1  # GLX's and EGL's rounding
    engine.renderer.release()
