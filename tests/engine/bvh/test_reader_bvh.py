"""The BVH reader: channel orders (first listed = outermost), position channels, End Sites,
the file's own FK, and one-line errors for malformed files."""

from __future__ import annotations

import os
import re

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


def test_a_byte_order_mark_line_ends_and_tabs_are_accepted():
    text = _file("Zrotation", "0 0 0 45")
    for variant in ("\ufeff" + text, text.replace("\n", "\r\n"), text.replace("\n", "\r"),
                    text.replace("Frame Time: 0.04", "Frame\tTime\t:\t\t0.04"),
                    text.replace("Frames: 1", "FRAMES:\t1")):
        bvh = parse_bvh(variant, "v.bvh")
        assert bvh.fps == 25.0 and bvh.motion.tolist() == [[0, 0, 0, 45]]


@pytest.mark.slow
def test_a_deep_hierarchy_parses_without_recursion_and_a_deeper_one_is_one_line():
    def chain(n: int) -> str:
        return ("HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 1 Zrotation\n"
                + "JOINT j\n{\nOFFSET 0 1 0\n" * (n - 1) + "}\n" * n
                + "MOTION\nFrames: 1\nFrame Time: 0.04\n0\n")

    bvh = parse_bvh(chain(10_000), "deep.bvh")
    assert len(bvh.joints) == 10_000 and bvh.joints[-1].parent == 9_998
    assert len(bvh.levels()) == 10_000
    np.testing.assert_allclose(bvh.forward_kinematics()[1][0, -1], [0, 9_999, 0])
    with pytest.raises(ParseError, match=r"deep.bvh:30003:1: more than 10,000 joints"):
        parse_bvh(chain(10_001), "deep.bvh")


@pytest.mark.parametrize(("edit", "words"), [
    (("Frame Time: 0.04", "Frame Time: 1e-300"), "frame time 1e-300 s is outside 0.0001 to 100"),
    (("Frame Time: 0.04", "Frame Time: 1e300"), "frame time 1e+300 s is outside"),
    (("OFFSET 1 2 3", "OFFSET 1 2 3e300"), "3e+300 is beyond ±1e+09 (MAX_VALUE)"),
    (("0 0 0 1\n", "0 0 1e10 1\n"), "frame has a value beyond ±1e+09"),
    (("Frame Time: 0.04", "Frame Time: inf"), "frame time inf is not a positive number"),
    (("Frame Time: 0.04", "Frame Time: nan"), "frame time nan is not a positive number"),
])
def test_numbers_out_of_bounds_are_one_located_line(edit, words):
    with pytest.raises(ParseError, match=re.escape(words)):
        parse_bvh(_file("Zrotation", "0 0 0 1").replace(*edit), "bad.bvh")


def test_fifos_devices_and_folders_are_refused_before_reading(tmp_path):
    from snhc.content.bap import read_bap
    from snhc.content.errors import SourceError

    os.mkfifo(tmp_path / "fifo")
    for path, words in [(tmp_path / "fifo", "not a regular file"), ("/dev/zero", "not a "
                        "regular file"), (tmp_path, "a folder"), (tmp_path / "no", "cannot read")]:
        for read in (read_bvh, read_bap):
            with pytest.raises(SourceError, match=words):
                read(path)


def test_joint_names_with_control_characters_are_kept_escaped():
    bvh = parse_bvh(_file("Zrotation", "0 0 0 1").replace("JOINT Arm", "JOINT A\x1b[2Jrm"))
    assert bvh.names == ["Hips", "A\\x1b[2Jrm"]
