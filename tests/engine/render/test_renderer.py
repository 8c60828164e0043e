"""The renderer on EGL: silhouettes where the camera puts them, joint rotations, crowds."""

from __future__ import annotations

import numpy as np
import pytest
from boxbodies import box_corners, box_humanoid, box_segment, rest_palettes, rotation_about
from masks import at, bbox, body_mask, colour_mask

from snhc.content.model import Body, Joint, Material
from snhc.engine.render.camera import Camera
from snhc.engine.render.renderer import BACKGROUND, DEFAULT_LIGHTS, LIGHT_DIR, Renderer

SIZE = (320, 240)


@pytest.fixture
def body():
    return box_humanoid()


@pytest.fixture
def renderer(ctx):
    r = Renderer(ctx, SIZE)
    yield r
    r.release()


def front(body) -> Camera:
    return Camera.preset("front", body.bounds(), SIZE[0] / SIZE[1])


@pytest.mark.parametrize("preset", ["front", "side", "three-quarter"])
def test_rest_silhouette_is_where_the_camera_projects_it(renderer, body, preset):
    cam = Camera.preset(preset, body.bounds(), SIZE[0] / SIZE[1])
    renderer.render([(renderer.add_body(body), rest_palettes(body))], cam)
    img = renderer.read_rgb()
    assert img.shape == (SIZE[1], SIZE[0], 3) and img.dtype == np.uint8
    projected = cam.project(box_corners(body), SIZE)
    expected = np.r_[projected.min(axis=0), projected.max(axis=0)]
    # The boxes are convex, so the silhouette's extent is that of the projected corners.
    assert np.abs(bbox(body_mask(img)) - expected).max() <= 1.5
    # Framing: the whole body is in the picture and fills most of its height.
    assert expected[1] >= 0 and expected[3] <= SIZE[1]
    assert expected[3] - expected[1] > 0.7 * SIZE[1]


def test_box_centres_are_covered_and_gaps_are_not(renderer, body, ctx):
    cam = front(body)
    renderer.render([(renderer.add_body(body), rest_palettes(body))], cam)
    mask = body_mask(renderer.read_rgb())
    front_faces = np.array([(0.0, 1.6, 0.1), (0.0, 1.2, 0.1), (0.1, 0.4, 0.06),
                            (0.25, 1.0, 0.04), (-0.25, 1.0, 0.04)])
    assert at(mask, cam.project(front_faces, SIZE)).all()
    gaps = np.array([(0.0, 0.4, 0.06), (0.195, 1.2, 0.1), (0.5, 1.2, 0.0), (0.0, 1.85, 0.0)])
    assert not at(mask, cam.project(gaps, SIZE)).any()


def test_left_shoulder_plus_90_about_z_lifts_the_left_arm_to_the_image_right(renderer, body):
    handle = renderer.add_body(body)
    cam = front(body)
    palettes = rest_palettes(body)
    renderer.render([(handle, palettes)], cam)
    rest = renderer.read_rgb()
    lift = rotation_about(body.joints[body.joint_index("l_shoulder")].center, "z", 90)
    for name in ("l_shoulder", "l_elbow"):  # the palette of every joint below the shoulder
        palettes[0, body.joint_index(name)] = lift
    renderer.render([(handle, palettes)], cam)
    lifted = renderer.read_rgb()

    left_arm_rest, left_arm_up = colour_mask(rest, 1), colour_mask(lifted, 1)
    centre_col = cam.project([(0.0, 1.0, 0.0)], SIZE)[0, 0]
    # The humanoid's left arm (green) is on the image's right, hanging, then sideways.
    assert bbox(left_arm_rest)[0] > centre_col
    hang, up = bbox(left_arm_rest), bbox(left_arm_up)
    assert hang[3] - hang[1] > 3 * (hang[2] - hang[0])  # tall and thin
    assert up[2] - up[0] > 3 * (up[3] - up[1])  # wide and flat
    # The rotated arm covers the rotated points: the hand end at (0.25 + 0.66, 1.42 ± 0.04).
    hand = lift @ np.array([0.25, 0.78, 0.04, 1.0])
    assert hand[0] == pytest.approx(0.89) and hand[1] == pytest.approx(1.42)
    assert at(left_arm_up, cam.project([hand[:3] - (0.02, 0, 0)], SIZE)).all()
    assert not at(left_arm_rest, cam.project([hand[:3] - (0.02, 0, 0)], SIZE)).any()
    # Nothing else moved: the right arm (blue) and the red body are pixel-identical.
    assert (colour_mask(rest, 2) == colour_mask(lifted, 2)).all()
    assert (colour_mask(rest, 0) == colour_mask(lifted, 0)).all()


def test_crowd_renders_n_characters_in_one_instanced_draw(ctx, body):
    n = 7
    renderer = Renderer(ctx, SIZE, shadows=False)
    handle = renderer.add_body(body)
    offsets = (np.arange(n) - (n - 1) / 2) * 0.8
    palettes = rest_palettes(body, n)
    palettes[:, :, 0, 3] = offsets[:, None]  # place character i at x = offsets[i]
    lo, hi = body.bounds()
    cam = Camera.preset("front", [lo - (offsets[-1], 0, 0), hi + (offsets[-1], 0, 0)],
                        SIZE[0] / SIZE[1])
    query = ctx.query(primitives=True)
    with query:
        renderer.render([(handle, palettes)], cam)
    assert renderer.draw_calls == 2  # the crowd + the floor
    assert query.primitives == n * handle.num_triangles + 2
    mask = body_mask(renderer.read_rgb())
    heads = np.c_[offsets, np.full(n, 1.6), np.full(n, 0.1)]
    chests = np.c_[offsets, np.full(n, 1.2), np.full(n, 0.1)]
    assert at(mask, cam.project(heads, SIZE)).all()
    assert at(mask, cam.project(chests, SIZE)).all()
    between = np.c_[offsets[:-1] + 0.4, np.full(n - 1, 1.6), np.zeros(n - 1)]
    assert not at(mask, cam.project(between, SIZE)).any()
    renderer.release()


def test_two_meshes_with_their_own_instances_use_their_own_palettes(ctx, body):
    renderer = Renderer(ctx, SIZE, shadows=False)
    a, b = renderer.add_body(body), renderer.add_body(body)
    left, right = rest_palettes(body, 1), rest_palettes(body, 2)
    left[:, :, 0, 3] = -0.8
    right[:, :, 0, 3] = [[0.0], [0.8]]
    lo, hi = body.bounds()
    cam = Camera.preset("front", [lo - (1, 0, 0), hi + (1, 0, 0)], SIZE[0] / SIZE[1])
    renderer.render([(a, left), (b, right)], cam)
    assert renderer.draw_calls == 3
    mask = body_mask(renderer.read_rgb())
    heads = [(-0.8, 1.6, 0.1), (0.0, 1.6, 0.1), (0.8, 1.6, 0.1)]
    assert at(mask, cam.project(heads, SIZE)).all()
    renderer.release()


def test_seamless_skin_blends_two_joints(renderer, body):
    """A vertex weighted 0.5/0.5 between a still joint and one moved by +0.4 m moves 0.2 m."""
    seg = body.segments[2]  # the torso, as a seamless-skin segment over vl1 and l_hip
    vl1, l_hip = body.joint_index("vl1"), body.joint_index("l_hip")
    v = len(seg.positions)
    seg.skin_joints = np.tile(np.array([vl1, l_hip, 0, 0], np.uint16), (v, 1))
    seg.skin_weights = np.tile(np.array([0.5, 0.5, 0, 0], np.float32), (v, 1))
    body.segments = [seg]
    palettes = rest_palettes(body)
    palettes[0, l_hip, 0, 3] = 0.4
    cam = front(body)
    renderer.render([(renderer.add_body(body), palettes)], cam)
    got = bbox(body_mask(renderer.read_rgb()))
    projected = cam.project(seg.positions.astype(np.float64) + (0.2, 0, 0), SIZE)
    expected = np.r_[projected.min(axis=0), projected.max(axis=0)]
    assert np.abs(got - expected).max() <= 1.5


def test_unskinned_draw_ignores_the_palettes(ctx, body):
    renderer = Renderer(ctx, SIZE)
    handle = renderer.add_body(body)
    cam = front(body)
    renderer.render([(handle, rest_palettes(body))], cam)
    rest = renderer.read_rgb()
    moved = rest_palettes(body)
    moved[:, :, 0, 3] = 0.3
    renderer.render([(handle, moved)], cam, skinning=False)
    assert (body_mask(renderer.read_rgb()) == body_mask(rest)).all()
    renderer.release()


def test_lighting_shows_the_shape(renderer, body):
    """Faces of the skull that turn to different sides get visibly different shades."""
    handle = renderer.add_body(body)
    cam = Camera.preset("three-quarter", body.bounds(), SIZE[0] / SIZE[1])

    def red_at(point) -> int:
        renderer.render([(handle, rest_palettes(body))], cam)
        col, row = cam.project([point], SIZE)[0].astype(int)
        return int(renderer.read_rgb()[row, col, 0])

    front, left = red_at((0.0, 1.625, 0.1)), red_at((0.1, 1.625, 0.0))
    cam.orbit(-2 * cam.yaw, 0.0)  # the mirror view, from the humanoid's right
    right = red_at((-0.1, 1.625, 0.0))
    assert abs(front - left) > 10
    # The key light comes from the humanoid's right (-X): the left side is in its shade.
    assert right > left + 10


def test_floor_is_under_the_feet_and_shadowed(ctx, body):
    renderer = Renderer(ctx, SIZE)
    handle = renderer.add_body(body)
    assert renderer.floor.y == pytest.approx(0.0)
    cam = Camera.preset("three-quarter", body.bounds(), SIZE[0] / SIZE[1])
    renderer.render([(handle, rest_palettes(body))], cam)
    lit = renderer.read_rgb().astype(int)
    renderer.shadows = False
    renderer.render([(handle, rest_palettes(body))], cam)
    unlit = renderer.read_rgb().astype(int)
    darker = (unlit.sum(axis=2) - lit.sum(axis=2)) > 60
    assert darker.sum() > 100  # a shadow darkens the floor ...
    # ... where the light ray through the left hand meets the floor
    light = LIGHT_DIR / np.linalg.norm(LIGHT_DIR)
    hand = np.array([0.25, 0.8, 0.0])
    col, row = cam.project([hand - light * hand[1] / light[1]], SIZE)[0].astype(int)
    assert darker[row, col]
    assert not (body_mask(lit.astype(np.uint8)) & darker).any()  # ... never the body
    renderer.release()


def test_set_lights_moves_the_light_and_its_shadow(ctx, body):
    """A key light from the humanoid's left instead of its right: the left face of the skull
    brightens, and the shadow goes to the other side of the figure."""
    renderer = Renderer(ctx, SIZE)
    handle = renderer.add_body(body)
    above = Camera.preset("front", body.bounds(), SIZE[0] / SIZE[1])
    above.pitch = 0.3  # from in front and above: the floor shows on both sides
    above.frame(body.bounds())
    side = Camera.preset("three-quarter", body.bounds(), SIZE[0] / SIZE[1])

    def render(cam, shadows=True):
        renderer.shadows = shadows
        renderer.render([(handle, rest_palettes(body))], cam)
        return renderer.read_rgb().astype(int)

    def shadow_side():  # mean column of the darkened floor pixels, from the image centre
        cols = np.nonzero((render(above, False).sum(axis=2) - render(above).sum(axis=2)) > 60)[1]
        assert len(cols) > 100
        return cols.mean() - SIZE[0] / 2

    def skull_left_red():  # the skull's left face (+X), seen in the three-quarter view
        col, row = side.project([(0.1, 1.625, 0.0)], SIZE)[0].astype(int)
        return render(side)[row, col, 0]

    key = np.array(LIGHT_DIR)
    renderer.set_lights([(key, (1.0, 1.0, 1.0))])  # travels toward +X: from the right
    right_shadow, right_red = shadow_side(), skull_left_red()
    renderer.set_lights([(key * (-1, 1, 1), (1.0, 1.0, 1.0))])  # from the left
    left_shadow, left_red = shadow_side(), skull_left_red()
    assert left_red > right_red + 20
    # in a front view +X is the image's right: the shadow falls where the light travels
    assert right_shadow > 10 and left_shadow < -10
    renderer.release()


def test_no_lights_leave_the_ambient_only_and_cast_no_shadow(ctx, body):
    renderer = Renderer(ctx, SIZE)
    handle = renderer.add_body(body)
    cam = Camera.preset("three-quarter", body.bounds(), SIZE[0] / SIZE[1])
    renderer.render([(handle, rest_palettes(body))], cam)
    lit = renderer.read_rgb().astype(int)
    assert renderer.draw_calls == 3  # shadow, body, floor
    renderer.set_lights([])
    renderer.render([(handle, rest_palettes(body))], cam)
    dark = renderer.read_rgb().astype(int)
    assert renderer.draw_calls == 2  # no shadow pass
    mask = body_mask(lit.astype(np.uint8))
    assert dark[mask].sum() < 0.8 * lit[mask].sum()  # the bodies are darker
    renderer.set_lights(DEFAULT_LIGHTS)
    renderer.render([(handle, rest_palettes(body))], cam)
    np.testing.assert_array_equal(renderer.read_rgb(), lit)
    renderer.release()


@pytest.mark.parametrize("lights, message", [
    ([((0, 0, 0), (1, 1, 1))], "non-zero 3-vector"),
    ([((0, -1, 0), (1, 1))], "RGB triple"),
    ([((0, -1, 0), (1, 1, 1))] * 5, "at most 4"),
])
def test_bad_lights_are_refused(renderer, lights, message):
    with pytest.raises(ValueError, match=message):
        renderer.set_lights(lights)


def test_palettes_of_the_wrong_shape_are_refused(renderer, body):
    handle = renderer.add_body(body)
    with pytest.raises(ValueError, match=r"\(N, 8, 4, 4\)"):
        renderer.render([(handle, np.zeros((1, 3, 4, 4)))], front(body))


def test_resize_changes_the_image_size(renderer, body):
    handle = renderer.add_body(body)
    renderer.resize((160, 100))
    cam = Camera.preset("front", body.bounds(), 1.6)
    renderer.render([(handle, rest_palettes(body))], cam)
    assert renderer.read_rgb().shape == (100, 160, 3)


def test_multisampling_smooths_the_silhouette_edges(ctx, body):
    """With 4 samples, edge pixels blend body and background; without, they are one or other."""
    cam = front(body)
    images = {}
    for samples in (0, 4):
        renderer = Renderer(ctx, SIZE, shadows=False, samples=samples)
        handle = renderer.add_body(body)
        renderer.floor.visible = False
        renderer.render([(handle, rest_palettes(body))], cam)
        images[samples] = renderer.read_rgb().astype(int)
        renderer.release()
    bg = np.round(np.array(BACKGROUND) * 255)

    def blended(img):  # neither the background nor a lit red face: a mix of both
        green = img[..., 1]
        return ((green < bg[1] - 20) & (green > 60) & (img[..., 0] > 100)).sum()

    assert blended(images[4]) > 3 * blended(images[0]) + 50
    # The body is where it was: the masks differ only along edges.
    diff = body_mask(images[0].astype(np.uint8)) ^ body_mask(images[4].astype(np.uint8))
    assert diff.sum() < 0.1 * body_mask(images[0].astype(np.uint8)).sum()


def test_palette_texture_grows_for_bigger_crowds_and_keeps_working(ctx, body):
    renderer = Renderer(ctx, SIZE, shadows=False)
    handle = renderer.add_body(body)
    lo, hi = body.bounds()
    cam = Camera.preset("front", [lo - (1.2, 0, 0), hi + (1.2, 0, 0)], SIZE[0] / SIZE[1])
    for n in (1, 4, 2):  # grow, then a smaller frame in the grown texture
        palettes = rest_palettes(body, n)
        offsets = np.linspace(-1.2, 1.2, n) if n > 1 else np.zeros(1)
        palettes[:, :, 0, 3] = offsets[:, None]
        renderer.render([(handle, palettes)], cam)
        heads = np.c_[offsets, np.full(n, 1.6), np.full(n, 0.1)]
        assert at(body_mask(renderer.read_rgb()), cam.project(heads, SIZE)).all()
    assert renderer._palette.height >= 4
    renderer.release()


def test_see_through_material_blends_over_what_is_behind_it(ctx):
    """A half-transparent red box in front of an opaque blue one lets the blue show through."""
    glass = Material("glass", diffuse=(0.9, 0.1, 0.1), transparency=0.5)
    wall = Material("wall", diffuse=(0.1, 0.1, 0.9))
    body = Body("panes", [Joint("HumanoidRoot", -1, np.zeros(3))],
                [box_segment("front", 0, 0, (-0.5, 0.5, 0.2), (0.1, 1.5, 0.3)),
                 box_segment("back", 0, 1, (-0.1, 0.5, -0.5), (0.5, 1.5, -0.4))],
                [glass, wall])
    # On black, what shows through the glass is only what is behind it.
    renderer = Renderer(ctx, SIZE, shadows=False, background=(0.0, 0.0, 0.0))
    handle = renderer.add_body(body)
    renderer.floor.visible = False
    cam = Camera.preset("front", body.bounds(), SIZE[0] / SIZE[1])
    renderer.render([(handle, rest_palettes(body))], cam)
    img = renderer.read_rgb().astype(int)
    (c1, r1), (c2, r2), (c3, r3) = cam.project(
        [(-0.3, 1.0, 0.3), (0.0, 1.0, 0.3), (0.3, 1.0, -0.4)], SIZE).astype(int)
    glass_only, overlap, wall_only = img[r1, c1], img[r2, c2], img[r3, c3]
    assert renderer.draw_calls == 2  # the opaque part, then the see-through part (no floor)
    assert glass_only[0] > glass_only[2] + 20 and glass_only.max() < 200  # dim red
    assert overlap[2] > glass_only[2] + 30  # the blue wall shows through the glass
    assert overlap[0] > wall_only[0] + 30  # and the glass tints it red
    renderer.release()


def test_a_released_mesh_frees_its_buffers_and_another_can_be_added(ctx, body):
    renderer = Renderer(ctx, SIZE, shadows=False)
    first = renderer.add_body(body)
    vbo = first.buffers[0]
    first.release()
    assert type(vbo.mglo).__name__ == "InvalidObject"  # moderngl marks released objects
    second = renderer.add_body(body)
    renderer.render([(second, rest_palettes(body))], front(body))
    assert body_mask(renderer.read_rgb()).sum() > 1000
    renderer.release()
