"""BVH export on real data: bvhio reads it back with the joints where snhc's forward kinematics
puts them (1e-4 model units), and every joint's channels give back its BAP angles (0.01°)."""

from __future__ import annotations

import numpy as np
import pytest

import snhc
from snhc.content.bap import BAPS
from snhc.content.errors import SnhcError
from snhc.content.model import Body, Joint
from snhc.engine.bvh.writer import write_bvh

bvhio = pytest.importorskip("bvhio")

CLIPS = ("applause", "bof", "sad", "welcome")
BODIES = {"nancy": "vrml/nancy_3name3d_v1.2b.wrl", "boxman": "x3d/BoxMan.x3d", "avatar": None}


@pytest.fixture(scope="module")
def clips(shared_data):
    return {c: snhc.read_bap(shared_data / "bap" / "epfl_1998" / f"{c}.bap") for c in CLIPS}


@pytest.fixture(scope="module")
def bodies(converted):
    return {name: converted(rel).body if rel else snhc.load_body(None)
            for name, rel in BODIES.items()}


def motion_rows(path) -> np.ndarray:
    """The MOTION numbers as written: (frames, channels)."""
    lines = path.read_text().splitlines()
    start = lines.index("MOTION") + 3
    return np.array([[float(v) for v in line.split()] for line in lines[start:]])


@pytest.mark.slow
def test_bvhio_reads_joints_back_where_the_fk_puts_them(clips, bodies, tmp_path):
    for clip_name, clip in clips.items():
        for name, body in bodies.items():
            path = write_bvh(clip, body, tmp_path / f"{name}-{clip_name}.bvh")
            fk = snhc.joint_positions(clip, body)
            root = bvhio.readAsHierarchy(str(path))
            for k in (0, clip.num_frames // 2, clip.num_frames - 1):
                root.loadPose(k)
                read = {j.Name: np.array(j.PositionWorld) for j, _, _ in root.layout()}
                got = np.array([read[j.name] for j in body.joints]) / body.metres_per_unit
                np.testing.assert_allclose(got, fk[k], rtol=0, atol=1e-4,
                                           err_msg=f"{path.name} frame {k}")


def test_header_names_channels_and_frame_time(clips, bodies, tmp_path):
    clip, body = clips["applause"], bodies["nancy"]
    path = write_bvh(clip, body, tmp_path / "applause.bvh")
    bvh = bvhio.readAsBvh(str(path))
    assert bvh.FrameCount == clip.num_frames
    assert bvh.FrameTime == pytest.approx(1 / clip.fps, abs=1e-8)
    joints = [j for j, _, _ in bvh.Root.layout()]
    assert sorted(j.Name for j in joints) == sorted(j.name for j in body.joints)
    assert bvh.Root.Name == "HumanoidRoot"
    assert bvh.Root.Channels == ["Xposition", "Yposition", "Zposition",
                                 "Zrotation", "Xrotation", "Yrotation"]  # R = Rz·Rx·Ry
    assert all(j.Channels == ["Zrotation", "Xrotation", "Yrotation"] for j in joints[1:])


def test_every_bap_angle_comes_back_from_its_channel(clips, bodies, tmp_path):
    """On the avatar (all 89 joints) each rotation BAP is one channel: value × 1e-5 rad, in
    degrees, signed by its axis; the round trip .bap -> .bvh -> angles holds to 0.01°."""
    body = bodies["avatar"]
    for clip_name, clip in clips.items():
        path = write_bvh(clip, body, tmp_path / f"{clip_name}.bvh")
        rows = motion_rows(path)
        joints = [j.Name for j, _, _ in bvhio.readAsBvh(str(path)).Root.layout()]
        checked = 0
        for bap in BAPS:
            moves = clip.values[:, bap.number - 1].any()
            if bap.kind != "rotation" or bap.joint not in joints or not moves:
                continue
            axis = int(np.argmax(np.abs(bap.axis)))
            column = 3 + 3 * joints.index(bap.joint) + "zxy".index("xyz"[axis])
            expected = np.degrees(clip.values[:, bap.number - 1] * 1e-5) * np.sign(bap.axis[axis])
            np.testing.assert_allclose(rows[:, column], expected, atol=0.01,
                                       err_msg=f"{clip_name} BAP {bap.number} {bap.name}")
            checked += 1
        assert checked > 10, clip_name


def walking(clip):
    """The clip with a root translation added (the EPFL files have none): forward, up, sideways."""
    from dataclasses import replace

    values = clip.values.copy()
    k = np.arange(clip.num_frames)
    values[:, 180:183] = np.stack([20 * np.sin(k / 5), 15 * k - 300, 40 * k], axis=1)
    return replace(clip, values=values)


def test_root_translation_is_in_metres_and_matches_the_fk(clips, bodies, tmp_path):
    clip, body = walking(clips["sad"]), bodies["nancy"]
    path = write_bvh(clip, body, tmp_path / "walk.bvh")
    rows = motion_rows(path)
    root = body.centers[body.joint_index("HumanoidRoot")]
    mm = clip.values[:, 180:183]  # tr_vertical (+Y), tr_lateral (+X), tr_frontal (+Z)
    expected = root + np.stack([mm[:, 1], mm[:, 0], mm[:, 2]], axis=1) * 1e-3
    np.testing.assert_allclose(rows[:, :3], expected, atol=1e-6)
    fk = snhc.joint_positions(clip, body)
    hierarchy = bvhio.readAsHierarchy(str(path))
    hierarchy.loadPose(clip.num_frames - 1)
    read = {j.Name: np.array(j.PositionWorld) for j, _, _ in hierarchy.layout()}
    np.testing.assert_allclose([read[j.name] for j in body.joints], fk[-1], atol=1e-4)


def test_a_body_with_two_roots_is_one_clear_error(clips, tmp_path):
    joints = [Joint("HumanoidRoot", -1, np.zeros(3)), Joint("skullbase", -1, np.ones(3))]
    body = Body("two", joints, [], [])
    with pytest.raises(SnhcError, match="2 root joints"):
        write_bvh(clips["bof"], body, tmp_path / "two.bvh")


@pytest.mark.slow
def test_bap_to_bvh_to_bap_gives_the_same_values(clips, bodies, tmp_path):
    """Through the BVH reader and retargeting (`import_bvh`): on the avatar, which has every
    joint, each rotation BAP comes back to 0.01°; on Nancy, whose folded joints carry several
    BAPs in one rotation, the values differ but the pose is the same (FK to 1e-4)."""
    from snhc.engine.bvh import import_bvh

    avatar, nancy = bodies["avatar"], bodies["nancy"]
    rotations = [b.number - 1 for b in BAPS if b.kind == "rotation"
                 and b.joint in {j.name for j in avatar.joints}]
    for clip_name, clip in clips.items():
        back = import_bvh(write_bvh(clip, avatar, tmp_path / f"{clip_name}.bvh"), avatar)
        assert (back.num_frames, back.fps) == (clip.num_frames, clip.fps)
        degrees = np.degrees((back.values[:, rotations] - clip.values[:, rotations]) * 1e-5)
        assert np.abs(degrees).max() < 0.01, clip_name
        back = import_bvh(write_bvh(clip, nancy, tmp_path / f"n-{clip_name}.bvh"), nancy)
        np.testing.assert_allclose(snhc.joint_positions(back, nancy),
                                   snhc.joint_positions(clip, nancy), atol=1e-4)
