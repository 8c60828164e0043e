"""Camera matrices, presets that frame the bounds, and the mouse operations."""

from __future__ import annotations

import math

import numpy as np
import pytest

from snhc.engine.render.camera import Camera

SIZE = (640, 480)
BOUNDS = np.array([[-0.3, 0.0, -0.15], [0.3, 1.75, 0.15]])


def corners(bounds) -> np.ndarray:
    lo, hi = bounds
    return np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                     for z in (lo[2], hi[2])])


def test_front_view_looks_down_minus_z_with_the_humanoid_left_on_the_image_right():
    cam = Camera.preset("front", BOUNDS, SIZE[0] / SIZE[1])
    assert cam.eye[2] > BOUNDS[1][2] and cam.eye[0] == pytest.approx(0.0)
    centre = cam.project([cam.target], SIZE)[0]
    assert centre == pytest.approx([320.0, 240.0])
    left, up = cam.project([cam.target + (0.1, 0, 0), cam.target + (0, 0.1, 0)], SIZE)
    assert left[0] > 320 and left[1] == pytest.approx(240)
    assert up[1] < 240  # row 0 is the top


def test_side_view_is_on_the_humanoid_left_and_faces_minus_x():
    cam = Camera.preset("side", BOUNDS, SIZE[0] / SIZE[1])
    assert cam.eye[0] > BOUNDS[1][0]
    nose = cam.project([cam.target + (0, 0, 0.1)], SIZE)[0]
    assert nose[0] < 320  # the humanoid faces +Z: the image's left, seen from its left


@pytest.mark.parametrize("preset", ["front", "side", "three-quarter"])
@pytest.mark.parametrize("aspect", [4 / 3, 0.5, 2.5])
def test_presets_frame_every_corner_and_fill_the_view(preset, aspect):
    size = (int(480 * aspect), 480)
    cam = Camera.preset(preset, BOUNDS, aspect, margin=1.1)
    px = cam.project(corners(BOUNDS), size)
    assert (px >= 0).all() and (px[:, 0] <= size[0]).all() and (px[:, 1] <= size[1]).all()
    # The tightest corner sits at the margin: 1/1.1 of the half-width or half-height.
    ndc = np.abs(px / np.array(size) * 2 - 1)
    assert ndc.max() == pytest.approx(1 / 1.1, abs=1e-6)


def test_view_and_projection_are_the_opengl_conventions():
    cam = Camera(target=np.array([0.0, 1.0, 0.0]), distance=3.0)
    view = cam.view()
    assert view @ np.r_[cam.eye, 1] == pytest.approx([0, 0, 0, 1])
    assert view @ np.r_[cam.target, 1] == pytest.approx([0, 0, -3, 1])
    near, far = cam.near_far
    clip = cam.projection() @ np.array([[0, 0, -near, 1], [0, 0, -far, 1]]).T
    assert clip[2] / clip[3] == pytest.approx([-1, 1])
    # Rotation part orthonormal, right-handed
    r = view[:3, :3]
    assert r @ r.T == pytest.approx(np.eye(3)) and np.linalg.det(r) == pytest.approx(1)


def test_orbit_keeps_distance_and_clamps_pitch():
    cam = Camera.preset("front", BOUNDS)
    d = np.linalg.norm(cam.eye - cam.target)
    cam.orbit(math.pi / 2, 0)
    assert cam.eye[0] - cam.target[0] == pytest.approx(d)  # now on +X, like "side"
    cam.orbit(0, 10.0)
    assert cam.pitch == pytest.approx(math.radians(89))
    assert np.linalg.norm(cam.eye - cam.target) == pytest.approx(d)


def test_zoom_scales_the_distance():
    cam = Camera.preset("front", BOUNDS)
    d = cam.distance
    cam.zoom(0.5)
    assert cam.distance == pytest.approx(d / 2)
    with pytest.raises(ValueError):
        cam.zoom(0)


def test_pan_moves_the_scene_by_the_dragged_fraction_of_the_view():
    cam = Camera.preset("three-quarter", BOUNDS, SIZE[0] / SIZE[1])
    point = np.array(cam.target, copy=True)
    before = cam.project([point], SIZE)[0]
    cam.pan(0.1, 0.05)  # right by a tenth of the height, up by a twentieth
    after = cam.project([point], SIZE)[0]
    assert after - before == pytest.approx([0.1 * 480, -0.05 * 480], abs=1e-6)


def test_unknown_preset_is_refused():
    with pytest.raises(ValueError, match="three-quarter"):
        Camera.preset("top", BOUNDS)
