"""The BVH reader: channel orders (first listed = outermost), position channels, End Sites,
the file's own FK, and one-line errors for malformed files."""

from __future__ import annotations

import numpy as np
import pytest

from snhc.content.errors import ParseError
from snhc.engine.bvh.reader import parse_bvh, read_bvh


def _file(channels: str, values: str, root: str = "Xposition Yposition Zposition") -> str:
    return f"""HIERARCHY
ROOT Hips
{{
  OFFSET 0 0 0
  CHANNELS {len(root.split())} {root}
  JOINT Arm
  {{
    OFFSET 1 2 3
    CHANNELS {len(channels.split())} {channels}
    End Site
    {{
      OFFSET 0 1 0
    }}
  }}
}}
MOTION
Frames: 1
Frame Time: 0.04
{values}
"""


def test_the_first_listed_channel_is_the_outermost():
    # R = Rz(90)·Rx(90): Rx first turns the bone +Y to +Z, Rz leaves +Z alone
    zx = parse_bvh(_file("Zrotation Xrotation", "0 0 0 90 90"))
    xz = parse_bvh(_file("Xrotation Zrotation", "0 0 0 90 90"))
    bone = np.array([0.0, 1.0, 0.0])
    np.testing.assert_allclose(zx.local_rotations()[0, 1] @ bone, [0, 0, 1], atol=1e-12)
    np.testing.assert_allclose(xz.local_rotations()[0, 1] @ bone, [-1, 0, 0], atol=1e-12)
    assert zx.joints[1].rotation_order() == "zx"


def test_position_channels_move_the_root_and_fk_chains_offsets():
    bvh = parse_bvh(_file("Yrotation", "10 20 30 90"))
    rot, pos = bvh.forward_kinematics()
    np.testing.assert_allclose(pos[0, 0], [10, 20, 30])
    np.testing.assert_allclose(pos[0, 1], [11, 22, 33])  # the root does not turn
    np.testing.assert_allclose(rot[0, 1] @ bvh.joints[1].end, [0, 1, 0], atol=1e-12)
    assert bvh.fps == 25.0 and bvh.num_frames == 1


def test_a_root_without_position_channels_stays_at_its_offset():
    bvh = parse_bvh(_file("Zrotation", "0 45", root="Yrotation"))
    _, pos = bvh.forward_kinematics()
    np.testing.assert_allclose(pos[0, 1], [1, 2, 3])


@pytest.mark.parametrize(("text", "line", "words"), [
    (_file("Zrotation", "0 0 0"), 19, "3 values, the skeleton has 4 channels"),
    (_file("Zrotation", "0 0 0 abc"), 19, "'abc' is not a number"),
    (_file("Qrotation", "0 0 0 1"), 9, "not a channel"),
    (_file("Zrotation", "0 0 0 1").replace("MOTION", "MOTON"), 19, "no MOTION"),
    (_file("Zrotation", "0 0 0 1").replace("OFFSET 1 2 3", "OFFSET 1 2"), 9, "not a number"),
    (_file("Zrotation", "0 0 0 1").replace("Frame Time: 0.04", "Frame Time: 0"), 18, "positive"),
])
def test_malformed_files_name_the_line(text, line, words):
    with pytest.raises(ParseError) as err:
        parse_bvh(text, "bad.bvh")
    assert err.value.line == line and words in str(err.value)
    assert str(err.value).startswith(f"bad.bvh:{line}")


def test_cmu_walk_as_its_provenance_describes(data_file):
    bvh = read_bvh(data_file("bvh/cmu_walk.bvh"))
    assert len(bvh.joints) == 43 and bvh.num_frames == 344 and bvh.fps == 120.0
    assert bvh.joints[0].channels[:3] == ("Xposition", "Yposition", "Zposition")
    assert bvh.joints[0].rotation_order() == "zyx"  # orders differ within one file
    assert {j.rotation_order() for j in bvh.joints[1:]} == {"zxy"}
    _, pos = bvh.forward_kinematics()
    assert pos[-1, 0, 2] - pos[0, 0, 2] > 300  # the walker covers about 3.3 m (centimetres)


def test_karate_as_its_provenance_describes(data_file):
    bvh = read_bvh(data_file("bvh/karate.bvh"))
    assert len(bvh.joints) == 19 and bvh.num_frames == 215 and bvh.fps == 30.0
    assert sum(j.end is not None for j in bvh.joints) == 5
    assert bvh.joints[bvh.names.index("LeftElbow")].offset[1] < 0  # arms hang down at rest
