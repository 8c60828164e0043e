"""The engine: scenes of characters animated by real .bap files, without and with a renderer.

The body here is the H-Anim 1.1 default skeleton from shared/data/spec/hanim_joints.csv (real
joint centres, no geometry): enough for the animation and skeleton systems. Rendering real
bodies is tested in test_render_frames.py / tests/tools/test_render_cli.py.
"""

from __future__ import annotations

import csv
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from snhc.content.model import Body, Joint
from snhc.engine.engine import Engine
from snhc.engine.scene import Placement, Skeleton
from snhc.engine.sources.bapfile import BapFileSource
from snhc.engine.sources.live import LiveSource

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def skeleton(shared_data) -> Body:
    rows = list(csv.DictReader(open(shared_data / "spec" / "hanim_joints.csv")))
    rows = [r for r in rows if r["type"] == "joint"]
    index = {r["name"]: i for i, r in enumerate(rows)}
    joints = [Joint(r["name"], index[r["parent"]] if r["parent"] else -1,
                    np.array([float(v) for v in r["default_center_m"].split()]))
              for r in rows]
    return Body("hanim-default", joints, [], [])


@pytest.fixture
def applause(data_file) -> BapFileSource:
    return BapFileSource(data_file("bap/epfl_1998/applause.bap"))


def rotation_angle(m: np.ndarray) -> float:
    return math.acos(max(-1.0, min(1.0, (np.trace(m[:3, :3]) - 1) / 2)))


def local_rotation(world: np.ndarray, graph, joint: str) -> np.ndarray:
    j = graph.index(joint)
    p = graph.parents[j]
    parent = world[p] if p >= 0 else np.eye(4)
    return np.linalg.inv(parent[:3, :3]) @ world[j][:3, :3]


def test_scene_plays_at_the_file_rate_and_length(skeleton, applause):
    engine = Engine()
    engine.add_character(skeleton, applause)
    assert engine.fps == 30.0
    assert engine.frames == 59 and engine.duration == pytest.approx(59 / 30)


def test_frame_zero_bends_shoulders_and_elbows_by_five_degrees(skeleton, applause):
    # applause.bap frame 0: BAP 32, 33 = -8726 and BAP 38, 39 = +8726 (1e-5 rad): 5.000°
    engine = Engine()
    e = engine.add_character(skeleton, applause)
    engine.update(0.0)
    skel = engine.world.get(e, Skeleton)
    assert skel.palette.shape == (len(skeleton.joints), 4, 4)
    for joint in ("l_shoulder", "r_shoulder", "l_elbow", "r_elbow"):
        angle = rotation_angle(local_rotation(skel.world, skel.graph, joint))
        assert math.degrees(angle) == pytest.approx(5.0, abs=1e-3), joint
    assert rotation_angle(local_rotation(skel.world, skel.graph, "l_hip")) == pytest.approx(0)


def test_several_characters_each_with_its_own_start_time(skeleton, applause, data_file):
    sad = BapFileSource(data_file("bap/epfl_1998/sad.bap"))
    engine = Engine()
    a = engine.add_character(skeleton, applause)
    b = engine.add_character(skeleton, applause, start=1.0, placement=Placement.at(x=1.0))
    c = engine.add_character(skeleton, sad, start=0.5)
    engine.update(1.0)
    sa, sb = engine.world.get(a, Skeleton), engine.world.get(b, Skeleton)
    # b started one second later: at scene time 1.0 it shows applause's frame 0, offset by 1 m
    reference = Engine()
    r = reference.add_character(skeleton, applause)
    reference.update(0.0)
    frame0 = reference.world.get(r, Skeleton).palette
    shifted = frame0.copy()
    shifted[:, 0, 3] += 1.0
    np.testing.assert_allclose(sb.palette, shifted, atol=1e-5)
    assert not np.allclose(sa.palette, frame0, atol=1e-4)  # a is a second into its clip
    assert engine.world.get(c, Skeleton).palette is not None
    assert engine.duration == pytest.approx(max(1.0 + 59 / 30, 0.5 + sad.duration))


def test_batched_characters_match_one_by_one_sampling(skeleton, applause):
    engine = Engine()
    starts = [0.0, 0.2, 0.37, 1.1]
    ids = [engine.add_character(skeleton, applause, start=s) for s in starts]
    engine.update(1.5)
    for e, s in zip(ids, starts, strict=True):
        alone = Engine()
        x = alone.add_character(skeleton, applause, start=s)
        alone.update(1.5)
        np.testing.assert_allclose(engine.world.get(e, Skeleton).palette,
                                   alone.world.get(x, Skeleton).palette, atol=1e-6)


def test_interpolates_between_bap_frames(skeleton, applause):
    engine = Engine()
    e = engine.add_character(skeleton, applause)
    angles = []
    for t in (10 / 30, 10.5 / 30, 11 / 30):
        engine.update(t)
        skel = engine.world.get(e, Skeleton)
        angles.append(rotation_angle(local_rotation(skel.world, skel.graph, "l_shoulder")))
    lo, hi = sorted((angles[0], angles[2]))
    assert lo - 1e-9 <= angles[1] <= hi + 1e-9


def test_live_source_drives_the_pose(skeleton):
    live = LiveSource(fps=25.0, name="test stream")
    engine = Engine()
    e = engine.add_character(skeleton, live)
    assert engine.duration is None and engine.frames is None
    engine.update(0.0)
    skel = engine.world.get(e, Skeleton)
    assert rotation_angle(local_rotation(skel.world, skel.graph, "skullbase")) == pytest.approx(0)
    values = np.zeros(296, dtype=np.int64)
    mask = np.zeros(296, dtype=bool)
    values[48 - 1], mask[48 - 1] = 17453, True  # BAP 48 skullbase_roll: 10°
    live.push(0, values, mask)
    engine.update(0.04)
    angle = rotation_angle(local_rotation(skel.world, skel.graph, "skullbase"))
    assert math.degrees(angle) == pytest.approx(10.0, abs=1e-2)


def test_report_names_folded_and_dropped_baps(skeleton, applause):
    engine = Engine()
    engine.add_character(skeleton, applause)
    report = "\n".join(engine.report())
    assert report.startswith("applause.bap: ")
    assert "l_shoulder" in report


@pytest.mark.slow
def test_the_player_path_never_imports_torch(data_file, tmp_path):
    # a fresh process: load the commands, convert Nancy, render frame 0 headless, as
    # `snhc render` does
    code = (
        "import sys\n"
        "import snhc.tools.commands.play, snhc.tools.commands.demo\n"
        "from snhc.tools.cli import main\n"
        f"assert main(['render', {str(data_file('bap/epfl_1998/applause.bap'))!r}, '--body', "
        f"{str(data_file('vrml/nancy_3name3d_v1.2b.wrl'))!r}, '--size', '64x48', '-q', "
        f"'--frames', '0:1', '-o', {str(tmp_path / 'frames')!r} + '/']) == 0\n"
        "assert 'torch' not in sys.modules, 'torch imported'\n"
        "assert 'pyglet' not in sys.modules, 'pyglet imported without --audio'\n"
        "print('ok')\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "ok"


# -- rendering a real body -------------------------------------------------------------------
@pytest.fixture(scope="module")
def nancy(shared_data) -> Body:
    from snhc.content.convert import convert

    return convert(shared_data / "vrml" / "nancy_3name3d_v1.2b.wrl").body


def one_character_scene(ctx, body, source, preset="front", size=(160, 120), shadows=True):
    """A renderer and an engine with one character, framed by `preset`."""
    from snhc.engine.render.renderer import Renderer

    renderer = Renderer(ctx, size, shadows=shadows)
    engine = Engine(renderer)
    engine.add_character(body, source)
    engine.frame_camera(preset, aspect=size[0] / size[1])
    return engine, renderer


def test_applause_on_nancy_renders_every_frame_without_gl_errors(ctx, nancy, applause):
    from snhc.engine.render.renderer import BACKGROUND

    engine, renderer = one_character_scene(ctx, nancy, applause)
    background = np.array(BACKGROUND) * 255
    images = []
    for k in range(engine.frames):
        rgb = engine.render_frame(k)
        assert ctx.error == "GL_NO_ERROR", f"frame {k}"
        assert rgb.shape == (120, 160, 3)
        images.append(rgb)
    body = np.abs(images[0].astype(float) - background).sum(axis=2) > 40
    assert body.mean() > 0.02, "the body covers part of the image"
    # the arms clap: the image changes over the clip, and frame k is the same every time
    assert np.abs(images[0].astype(int) - images[30].astype(int)).max() > 50
    np.testing.assert_array_equal(engine.render_frame(30), images[30])
    renderer.release()


def test_two_characters_share_one_mesh_and_both_appear(ctx, nancy, applause, data_file):
    from snhc.engine.render.renderer import BACKGROUND, Renderer

    size = (200, 100)
    renderer = Renderer(ctx, size)
    engine = Engine(renderer)
    width = float(np.ptp(nancy.bounds()[:, 0]))
    sad = BapFileSource(data_file("bap/epfl_1998/sad.bap"))
    engine.add_character(nancy, applause, placement=Placement.at(x=-1.5 * width))
    engine.add_character(nancy, sad, start=0.5, placement=Placement.at(x=1.5 * width))
    engine.frame_camera("front", aspect=2.0)
    rgb = engine.render_frame(20)
    assert ctx.error == "GL_NO_ERROR"
    assert renderer.draw_calls <= 3  # one instanced draw + shadow + floor, not one per character
    body = np.abs(rgb.astype(float) - np.array(BACKGROUND) * 255).sum(axis=2) > 60
    upper = body[: size[1] // 2]  # above the floor's horizon: only the figures differ there
    assert upper[:, : size[0] // 2].mean() > 0.01 and upper[:, size[0] // 2 :].mean() > 0.01
    renderer.release()


def test_the_scenes_light_entities_light_the_picture(ctx, nancy, applause):
    from snhc.engine.render.renderer import DEFAULT_LIGHTS
    from snhc.engine.scene import Light

    size = (160, 120)
    engine, renderer = one_character_scene(ctx, nancy, applause, size=size)
    assert [(light.direction, light.color) for _, light in engine.lights()] == [
        tuple(map(tuple, map(np.asarray, pair))) for pair in DEFAULT_LIGHTS]
    default = engine.render_frame(10).astype(int)
    (key_entity, _), _ = engine.lights()
    engine.world.add(key_entity, Light((0.0, -1.0, 0.0), (0.2, 0.2, 2.0)))  # blue, overhead
    blue = engine.render_frame(10).astype(int)
    assert renderer.lights[0][0] == pytest.approx((0.0, -1.0, 0.0))
    # above the horizon (the image's middle row in a level front view) only the body is lit
    changed = np.abs(blue - default).max(axis=2) > 30
    changed[size[1] // 2:] = False
    assert changed.mean() > 0.01
    blueness = (blue[changed, 2] - blue[changed, 0]).mean()
    assert blueness > (default[changed, 2] - default[changed, 0]).mean() + 40
    for entity, _ in engine.lights():
        engine.world.destroy(entity)
    engine.render_frame(10)
    assert renderer.lights == [] and renderer.draw_calls == 2  # no lights, no shadow pass
    renderer.release()


@pytest.mark.slow
@pytest.mark.parametrize("preset", ["front", "side", "three-quarter"])
@pytest.mark.parametrize("who", ["nancy", "default"])
def test_the_camera_frames_the_whole_animation_and_the_figure_fills_the_height(
        ctx, nancy, applause, preset, who):
    """Over the clip, the figure stays inside the picture and spans most of its height."""
    from snhc.content.pack import DEFAULT_PACK, load_pack
    from snhc.engine.render.renderer import BACKGROUND

    demo = REPO / "content" / "default" / "demo.bap"
    body, source = (nancy, applause) if who == "nancy" else (load_pack(DEFAULT_PACK),
                                                             BapFileSource(demo))
    size = (160, 120)
    engine, renderer = one_character_scene(ctx, body, source, preset, size, shadows=False)
    renderer.floor.visible = False
    background = np.round(np.array(BACKGROUND) * 255)
    seen = np.zeros(size[::-1], bool)
    for k in range(0, engine.frames, max(engine.frames // 20, 1)):
        figure = np.abs(engine.render_frame(k).astype(float) - background).max(axis=2) > 3
        assert not (figure[0].any() or figure[-1].any() or figure[:, 0].any()
                    or figure[:, -1].any()), f"frame {k} leaves the picture"
        seen |= figure
    rows = np.nonzero(seen.any(axis=1))[0]
    assert rows[-1] - rows[0] + 1 > 0.8 * size[1]
    renderer.release()


@pytest.mark.parametrize("who", ["nancy", "default"])
def test_one_bap_l_shoulder_abduct_plus_90_lifts_the_left_arm_to_the_image_right(
        ctx, nancy, tmp_path, who):
    """A real .bap file with one BAP set, through the whole player path (file, pose, render)."""
    from snhc.content.bap import NUM_BAPS, BapClip, by_name, write_bap
    from snhc.content.pack import DEFAULT_PACK, load_pack
    from snhc.engine.render.renderer import BACKGROUND
    from snhc.engine.scene import CameraView
    from snhc.engine.sources import open_source

    bap = by_name("l_shoulder_abduct").number - 1
    values, masks = np.zeros((2, NUM_BAPS), np.int64), np.zeros((2, NUM_BAPS), bool)
    values[1, bap], masks[1, bap] = round(math.radians(90) * 1e5), True  # frame 1: +90 degrees
    path = tmp_path / "lift.bap"
    write_bap(BapClip("3.1", "lift", 10.0, values, masks, np.arange(2), 296), path)
    body = nancy if who == "nancy" else load_pack(DEFAULT_PACK)
    size = (240, 180)
    engine, renderer = one_character_scene(ctx, body, open_source(path), size=size,
                                           shadows=False)
    renderer.floor.visible = False
    background = np.round(np.array(BACKGROUND) * 255)
    rest, lifted = engine.render_frame(0), engine.render_frame(1)
    figure = [np.abs(img.astype(float) - background).max(axis=2) > 3 for img in (rest, lifted)]
    camera = engine.world.single(CameraView).camera
    col, row = camera.project([body.joints[body.joint_index("l_shoulder")].center], size)[0]
    rows, cols = np.nonzero(figure[1] & ~figure[0])  # where the arm went
    assert len(rows) > 100
    assert cols.min() > col - 3  # the humanoid's left is the image's right in a front view
    assert np.ptp(cols) > 2 * np.ptp(rows)  # held out sideways: wide and flat
    assert abs(np.median(rows) - row) < 0.1 * size[1]  # at shoulder height
    right_shoulder = camera.project([body.joints[body.joint_index("r_shoulder")].center],
                                    size)[0][0]
    # the humanoid's right side (the image's left) has not moved
    np.testing.assert_array_equal(rest[:, : int(right_shoulder)], lifted[:, : int(right_shoulder)])
    renderer.release()


def test_the_head_view_frames_head_and_shoulders_and_keeps_a_turned_head_in():
    """`--view head`: the head and the shoulders fill the picture, several times as large as
    the whole-body view shows them, and a head turned 60 deg and nodding 30 deg stays in."""
    from snhc.content.pack import DEFAULT_PACK, load_pack
    from snhc.engine import framing
    from snhc.engine.pose import forward_kinematics, pose_from_values
    from snhc.engine.render.camera import Camera

    body = load_pack(DEFAULT_PACK)
    engine = Engine()
    live = LiveSource(fps=30.0)
    engine.add_character(body, live)
    size = (640, 480)
    cams = {view: Camera.preset("front", framing.box(points), 4 / 3, points=points)
            for view, points in (("head", engine.head_view_points()),
                                 ("body", engine.view_points()))}
    corners, owner = framing.joint_box_corners(body)
    graph = engine.graph_for(body)
    head = corners[owner == graph.index("skullbase"), :3]

    def height(cam, points):
        y = cam.project(points, size)[:, 1]
        return y.max() - y.min()

    assert height(cams["head"], head) > 3 * height(cams["body"], head)
    assert height(cams["head"], head) > 0.35 * size[1]
    shoulders = np.array([body.joints[graph.index(n)].center for n in ("l_shoulder",
                                                                        "r_shoulder")])
    xy = cams["head"].project(shoulders, size)
    assert (xy[:, 0] > 0).all() and (xy[:, 0] < size[0]).all() and (xy[:, 1] < size[1]).all()
    for turn, nod in ((60, 0), (-60, -30), (0, 30)):
        si = np.zeros(296)
        si[48], si[49] = np.radians(turn), np.radians(nod)
        world = forward_kinematics(graph, pose_from_values(graph, si[None]))[0]
        moved = (np.c_[head, np.ones(len(head))] @ world[graph.index("skullbase")].T)[:, :3]
        xy = cams["head"].project(moved, size)
        assert (xy >= 0).all() and (xy[:, 0] < size[0]).all() and (xy[:, 1] < size[1]).all()
