"""`snhc render` and `snhc demo` lose nothing: bad outputs and inputs refused before the first
frame (one line each), Ctrl-C leaving the earlier output and no partial one, and bounded memory
on long clips (a 3,000-frame GIF, two frames of a 300,000-frame clip)."""

from __future__ import annotations

import os

import numpy as np
import pytest

from snhc.tools.cli import main


# -- nothing lost, nothing half-written, every mistake one line -------------------------------
def bap_with_fps(path, fps: str):
    """Three frames of one shoulder BAP at the header's frame rate `fps`."""
    mask = " ".join("1" if i == 30 else "0" for i in range(186))
    path.write_text(f"3.1 rate {fps} 3\n" + "".join(f"{mask}\n{k} {k * 1000}\n" for k in range(3)))
    return str(path)


@pytest.fixture
def empty_body(tmp_path):
    from snhc.content.load import load_body
    from snhc.content.model import Body
    from snhc.content.pack import save_pack

    avatar = load_body(None)
    return str(save_pack(Body("no-mesh", avatar.joints, [], avatar.materials), tmp_path / "p"))


@pytest.mark.slow
@pytest.mark.parametrize(
    ("case", "message"),
    [
        (["--out", "{tmp}/folder.mp4"], "is a folder"),
        (["--out", "{tmp}/keep.txt/x.mp4"], "keep.txt is a file, not a folder"),
        (["--out", "{tmp}/keep.txt/frames/"], "keep.txt is a file, not a folder"),
        (["--out", "/dev/null/x.mp4"], "/dev/null is a file, not a folder"),
        (["--out", "{tmp}/full.mp4"], "is not a regular file"),
        (["--out", "/proc/x.gif"], "cannot write"),
        (["--out", "{tmp}/x.mp4", "--contact-sheet", "{tmp}/s.bap"], "the contact sheet is a .png"),
        (["--out", "{tmp}/x.gif", "--fps-file", "0.001"], "a GIF frame lasts at most 655.35 s"),
        (["--out", "{tmp}/x.mp4", "--fps-file", "1e-300"], "an .mp4 stores 0.001 to 480 fps"),
        (["--out", "{tmp}/x.mp4", "--fps-file", "1e300"], "an .mp4 stores 0.001 to 480 fps"),
        (["--out", "{tmp}/x.gif", "--body", "EMPTY"], "has no triangles to draw"),
    ],
)
def test_bad_outputs_and_inputs_are_refused_before_rendering(tmp_path, applause, capsys, ctx,
                                                             empty_body, case, message):
    (tmp_path / "folder.mp4").mkdir()
    (tmp_path / "keep.txt").write_text("keep")
    (tmp_path / "full.mp4").symlink_to("/dev/full")
    argv = ["render", applause]
    for arg in case:
        arg = arg.format(tmp=tmp_path).replace("EMPTY", empty_body)
        if argv[-1] == "--fps-file":
            argv[1] = bap_with_fps(tmp_path / "rate.bap", arg)
            argv.pop()
        else:
            argv.append(arg)
    before = sorted(tmp_path.rglob("*"))
    assert main(argv) == 1
    out, err = capsys.readouterr()
    assert message in err and len(err.splitlines()) == 1 and "Traceback" not in err
    assert "frames/s" not in err  # refused before the first frame
    assert sorted(tmp_path.rglob("*")) == before and (tmp_path / "keep.txt").read_text() == "keep"


@pytest.mark.parametrize(("out", "message"), [
    ("link.gif", "link.gif: is a symbolic link to"),  # never written through a link
    ("hard.gif", "is the input"),  # the .bap itself, under another name
    ("clip.gif", "is the input"),  # a link to the .bap
])
def test_an_output_that_is_a_link_or_the_input_is_refused(tmp_path, capsys, ctx, out, message):
    clip = bap_with_fps(tmp_path / "clip.bap", "10")
    (tmp_path / "foreign.gif").write_bytes(b"someone else's")
    (tmp_path / "link.gif").symlink_to(tmp_path / "foreign.gif")
    (tmp_path / "hard.gif").hardlink_to(clip)
    (tmp_path / "clip.gif").symlink_to(clip)
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    assert main(["render", clip, "--out", str(tmp_path / out)]) == 1
    err = capsys.readouterr().err
    assert message in err and len(err.splitlines()) == 1 and "Traceback" not in err
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == before


@pytest.mark.parametrize(("out", "message"), [("keep.txt", "keep.txt is a file, not a folder"),
                                              ("/dev/null/x", "/dev/null is a file, not a folder")])
def test_demo_refuses_an_output_folder_it_cannot_use(tmp_path, capsys, monkeypatch, out,
                                                     message):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.chdir(tmp_path)
    (tmp_path / "keep.txt").write_text("keep")
    assert main(["demo", "--out", out]) == 1
    err = capsys.readouterr().err
    assert message in err and len(err.splitlines()) == 1
    assert [p.name for p in tmp_path.iterdir()] == ["keep.txt"]


@pytest.mark.parametrize("start", ["nan", "inf", "-inf", "1e308", "-1"])
def test_a_with_start_that_is_no_time_is_a_usage_error(applause, capsys, start):
    with pytest.raises(SystemExit) as stop:
        main(["render", applause, "--with", f"{applause}@{start}", "--out", "x.gif"])
    assert stop.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith("usage: snhc render") and "START must be 0 to 86400 seconds" in err


@pytest.mark.parametrize("name", ["keep.mp4", "keep.gif", "keep/"])
def test_ctrl_c_leaves_the_old_output_and_no_partial_one(tmp_path, applause, capsys, ctx,
                                                         monkeypatch, name):
    from snhc.engine.engine import Engine

    target = tmp_path / name
    if name.endswith("/"):
        target.mkdir()
    else:
        target.write_bytes(b"the earlier render")
    drawn = []
    real = Engine.update

    def interrupted(self, t):
        drawn.append(t)
        if len(drawn) == 6:  # frames already written to the temporary, three in the ring
            raise KeyboardInterrupt  # what Ctrl-C raises in the middle of the clip
        return real(self, t)

    monkeypatch.setattr(Engine, "update", interrupted)
    assert main(["render", applause, "--out", str(target), "--size", "64x48",
                 "--contact-sheet"]) == 130
    assert "interrupted" in capsys.readouterr().err
    assert [p.name for p in tmp_path.iterdir()] == [target.name]  # no sheet, no temporary
    if name.endswith("/"):
        assert list(target.iterdir()) == []
    else:
        assert target.read_bytes() == b"the earlier render"


@pytest.mark.slow
@pytest.mark.parametrize("name, code, said", [("SIGINT", 130, "interrupted"),
                                              ("SIGTERM", 143, "terminated")])
def test_a_real_signal_stops_the_render_and_leaves_nothing(tmp_path, applause, name, code, said):
    # SIGTERM is how `timeout`, `kill` and service managers stop a run: it left the hidden
    # .clip.XXXX.partial.gif behind (the staging's cleanup ran only for Ctrl-C)
    import signal
    import subprocess
    import sys
    import time

    cmd = [sys.executable, "-m", "snhc.tools.cli", "render", applause, "--out",
           str(tmp_path / "clip.gif"), "--size", "64x48"]
    run = subprocess.Popen(cmd, stderr=subprocess.PIPE, text=True,
                           env={**os.environ, "OMP_NUM_THREADS": "1"})
    deadline = time.monotonic() + 60
    while not any(p.name.startswith(".clip.") for p in tmp_path.iterdir()):  # frames coming
        assert run.poll() is None and time.monotonic() < deadline, run.stderr.read()
        time.sleep(0.01)
    run.send_signal(getattr(signal, name))
    err = run.communicate(timeout=60)[1]
    assert run.returncode == code, err
    assert said in err and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []


# -- bounded memory on long clips ------------------------------------------------------------
@pytest.mark.slow
def test_two_frames_of_a_300000_frame_clip_pose_only_what_they_need(tmp_path, applause, nancy,
                                                                    ctx):
    """Posing every frame would take 300,000 x 17 joints x 4 x 8 bytes = 163 MB for Nancy
    (2.9 GB for the 296-BAP table the binding used to build)."""
    import tracemalloc

    from snhc import load_body, read_bap, render
    from snhc.content.bap import BapClip

    frames = 300_000
    one = read_bap(applause)
    row = one.values[20]  # a real pose, held: the clip costs no memory of its own
    clip = BapClip("3.1", "long", 30.0, np.broadcast_to(row, (frames, row.size)),
                   np.broadcast_to(one.masks[20], (frames, row.size)), np.arange(frames), 186)
    body = load_body(nancy)
    tracemalloc.start()
    render(clip, body, f"{tmp_path / 'two'}/", size=(64, 48), frames=range(0, 2))
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert sorted(p.name for p in (tmp_path / "two").iterdir()) == ["frame_00000.png",
                                                                   "frame_00001.png"]
    assert peak < 40_000_000, f"peak {peak / 1e6:.0f} MB"


RENDER_3000 = """
import sys
from pathlib import Path
from snhc.content.load import load_body
from snhc.engine.loop.headless import render_frames, scene_engine
from snhc.engine.sources import open_source
long, body, out = sys.argv[1:4]
body = load_body(body)
engine = scene_engine(body, [(open_source(long, body=body), 0.0)], (96, 72), "front")
engine.render_frame(20)
engine.update = lambda t: None  # frame 20 read back 3,000 times: the loop and writer measured
before = int(open('/proc/self/status').read().split('VmHWM:')[1].split()[0])
render_frames(engine, range(3000), Path(out), "gif", quiet=True)
print((int(open('/proc/self/status').read().split('VmHWM:')[1].split()[0]) - before) / 1024)
"""


@pytest.mark.slow
def test_a_3000_frame_gif_keeps_no_frames_in_memory(tmp_path, applause, nancy):
    """The render loop (readback ring included) and the GIF writer on a 3,000-frame .bap (a real
    frame of Nancy clapping, drawn once and read back for every frame so the test stays quick),
    in a fresh process that measures its peak resident memory: holding the frames would add
    about 45 MB."""
    import subprocess
    import sys

    from PIL import Image

    from snhc.content.bap import read_bap, write_bap

    clip = read_bap(applause)
    reps = -(-3000 // clip.num_frames)
    clip.values = np.tile(clip.values, (reps, 1))[:3000]
    clip.masks = np.tile(clip.masks, (reps, 1))[:3000]
    clip.frame_numbers = np.arange(3000)
    long = write_bap(clip, tmp_path / "long.bap")
    gif = tmp_path / "long.gif"
    done = subprocess.run([sys.executable, "-c", RENDER_3000, str(long), nancy, str(gif)],
                          capture_output=True, text=True, timeout=120,
                          env={**os.environ, "OMP_NUM_THREADS": "1"})
    assert done.returncode == 0, done.stderr
    growth_mb = float(done.stdout)
    with Image.open(gif) as im:
        assert im.n_frames == 3000
    assert growth_mb < 10, f"resident memory grew {growth_mb:.1f} MB"
