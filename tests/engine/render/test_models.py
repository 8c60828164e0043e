"""Real bodies: Nancy (VRML 97), BoxMan (X3D, with a seamless skin) and the default avatar.

Their materials are not saturated, so the tests hide the floor and find the body as every
pixel that is not the background colour.
"""

from __future__ import annotations

import numpy as np
import pytest
from boxbodies import rest_palettes, rotation_about
from masks import bbox

from snhc.content.model import Body
from snhc.engine.render.camera import Camera
from snhc.engine.render.renderer import BACKGROUND, Renderer

SIZE = (320, 240)
MODELS = ["vrml/nancy_3name3d_v1.2b.wrl", "x3d/BoxMan.x3d", "default"]


@pytest.fixture(params=MODELS)
def body(request, data_file) -> Body:
    if request.param == "default":
        from snhc.content.pack import DEFAULT_PACK, load_pack

        if not (DEFAULT_PACK / "manifest.json").exists():
            pytest.skip(f"the default avatar pack is not built yet ({DEFAULT_PACK})")
        return load_pack(DEFAULT_PACK)
    from snhc.content.convert import convert

    return convert(data_file(request.param)).body


@pytest.fixture
def renderer(ctx):
    r = Renderer(ctx, SIZE, shadows=False)
    yield r
    r.release()


def not_background(img: np.ndarray) -> np.ndarray:
    bg = np.round(np.array(BACKGROUND) * 255)
    return np.abs(img.astype(float) - bg).max(axis=2) > 3


def expected_bbox(cam: Camera, points: np.ndarray) -> np.ndarray:
    # A projected triangle is a triangle: the silhouette's extent is that of its vertices.
    px = cam.project(points, SIZE)
    return np.r_[px.min(axis=0), px.max(axis=0)]


def all_vertices(body: Body) -> np.ndarray:
    return np.concatenate([s.positions for s in body.segments]).astype(np.float64)


def descendants(body: Body, root: int) -> list[int]:
    below = [root]
    for i, j in enumerate(body.joints):  # parents come before their children
        if j.parent in below:
            below.append(i)
    return below


@pytest.mark.slow
@pytest.mark.parametrize("preset", ["front", "three-quarter"])
def test_rest_silhouette_is_where_the_camera_projects_the_vertices(renderer, body, preset):
    handle = renderer.add_body(body)
    renderer.floor.visible = False
    cam = Camera.preset(preset, body.bounds(), SIZE[0] / SIZE[1])
    renderer.render([(handle, rest_palettes(body))], cam)
    got = bbox(not_background(renderer.read_rgb()))
    assert np.abs(got - expected_bbox(cam, all_vertices(body))).max() <= 1.5


def test_left_shoulder_plus_90_about_z_lifts_the_left_arm_to_the_image_right(renderer, body):
    handle = renderer.add_body(body)
    renderer.floor.visible = False
    cam = Camera.preset("front", body.bounds(), SIZE[0] / SIZE[1])
    palettes = rest_palettes(body)
    renderer.render([(handle, palettes)], cam)
    rest = not_background(renderer.read_rgb())

    shoulder = body.joint_index("l_shoulder")
    arm = descendants(body, shoulder)
    lift = rotation_about(body.joints[shoulder].center, "z", 90)
    palettes[0, arm] = lift  # rest-pose FK of one rotation: the whole chain below turns
    renderer.render([(handle, palettes)], cam)
    lifted = not_background(renderer.read_rgb())

    # The posed silhouette is where the rotated vertices project.
    points = []
    for seg in body.segments:
        p = np.c_[seg.positions.astype(np.float64), np.ones(len(seg.positions))]
        if seg.skin_joints is None:
            in_arm = np.full(len(p), seg.joint in arm)
            still = ~in_arm
        else:  # a skin: vertices driven only by the arm move, those without arm weight stay
            used = seg.skin_weights > 0
            in_arm = (np.isin(seg.skin_joints, arm) | ~used).all(axis=1)
            still = (~np.isin(seg.skin_joints, arm) | ~used).all(axis=1)
        # Blended vertices (some arm weight, some not) are left out of this exact check.
        points += [(p[in_arm] @ lift.T)[:, :3], p[still, :3]]
    got = bbox(lifted)
    assert np.abs(got - expected_bbox(cam, np.concatenate(points))).max() <= 1.5

    # The pixels the arm moved into are on the image's right of the shoulder, near its height.
    col, row = cam.project([body.joints[shoulder].center], SIZE)[0]
    new = lifted & ~rest
    rows, cols = np.nonzero(new)
    assert len(rows) > 50
    assert cols.min() > col - 3
    arm_length = SIZE[1] * 0.3  # generous: the arm is about a third of the figure
    assert np.abs(rows - row).max() < arm_length / 2
