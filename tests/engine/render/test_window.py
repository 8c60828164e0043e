"""The glfw window under Xvfb, in a subprocess (EGL and GLX must not meet in the test process)."""

from __future__ import annotations

import json
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from boxbodies import box_corners, box_humanoid, rotation_about
from masks import bbox, body_mask, colour_mask

from snhc.engine.render.camera import Camera

HERE = Path(__file__).resolve().parent
SIZE = (320, 240)


@pytest.fixture(scope="module")
def window_run(tmp_path_factory):
    """Run window_check.py once (EGL first, then the window) and return its report and dir."""
    xvfb = shutil.which("xvfb-run")
    if xvfb is None:
        reason = "xvfb-run not found (apt-get install -y xvfb xauth)"
        if os.environ.get("CI") == "true":
            pytest.fail(reason)
        pytest.skip(reason)
    out = tmp_path_factory.mktemp("window")
    env = dict(os.environ, OMP_NUM_THREADS="1")
    env.pop("DISPLAY", None)
    proc = subprocess.run(
        [xvfb, "-a", "-s", "-screen 0 800x600x24", sys.executable, "window_check.py",
         str(out), "--egl-first"],
        cwd=HERE, env=env, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return json.loads((out / "report.json").read_text()), out


@pytest.mark.slow
@pytest.mark.window
def test_window_opens_a_gl33_context_after_an_egl_one_and_shows_no_error(window_run):
    report, _ = window_run
    assert report["framebuffer_size"] == list(SIZE)
    assert report["gl_error"] == "GL_NO_ERROR"


@pytest.mark.window
def test_window_screenshot_shows_the_posed_body_where_the_camera_puts_it(window_run):
    _, out = window_run
    img = np.load(out / "front.npy")
    assert img.shape == (SIZE[1], SIZE[0], 3)
    body = box_humanoid()
    cam = Camera.preset("front", body.bounds(), SIZE[0] / SIZE[1])
    lift = rotation_about(body.joints[body.joint_index("l_shoulder")].center, "z", 90)
    arm = box_corners(body, ["l_shoulder", "l_elbow"])
    lifted = (np.c_[arm, np.ones(len(arm))] @ lift.T)[:, :3]
    px = cam.project(np.r_[box_corners(body, [j.name for j in body.joints
                                               if j.name not in ("l_shoulder", "l_elbow")]),
                           lifted], SIZE)
    expected = np.r_[px.min(axis=0), px.max(axis=0)]
    assert np.abs(bbox(body_mask(img)) - expected).max() <= 1.5
    # The lifted left arm (green) is on the image's right, wide and flat.
    green = bbox(colour_mask(img, 1))
    assert green[0] > SIZE[0] / 2 and green[2] - green[0] > 3 * (green[3] - green[1])


@pytest.mark.window
def test_window_text_line_is_drawn_top_left(window_run):
    _, out = window_run
    plain, text = np.load(out / "front.npy"), np.load(out / "text.npy")
    rows, cols = np.nonzero(np.any(plain != text, axis=2))
    assert rows.min() >= 0 and rows.max() < 40 and cols.min() >= 0 and cols.max() < 200
    assert (text[rows, cols].min(axis=1) > 230).sum() > 50  # white glyph pixels


@pytest.mark.window
def test_mouse_drags_orbit_and_pan_and_the_wheel_zooms(window_run):
    report, _ = window_run
    d_yaw, d_pitch = report["orbit"]
    assert math.remainder(d_yaw, 2 * math.pi) == pytest.approx(-math.pi / 4)  # 100 px right
    assert d_pitch == pytest.approx(math.pi / 8)  # 50 px down: the eye rises
    pan = np.array(report["pan"])
    # A right-drag moves the scene right: the target goes the other way along camera-right,
    # which after the orbit to yaw -45° is (0.707, 0, 0.707).
    assert pan[1] == pytest.approx(0.0) and pan[0] == pytest.approx(pan[2]) and pan[0] < 0
    assert report["zoom"] == pytest.approx(0.81)


@pytest.mark.window
def test_resizing_the_window_resizes_the_renderer_and_the_camera_aspect(window_run):
    resized = window_run[0]["resized"]
    assert resized["framebuffer"] == [200, 150] and resized["renderer"] == [200, 150]
    assert resized["screenshot"] == [150, 200, 3]
    assert resized["aspect"] == pytest.approx(200 / 150)
