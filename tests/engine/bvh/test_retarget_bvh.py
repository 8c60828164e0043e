"""BVH -> BAP on real mocap: after import onto the built-in avatar and Nancy, every mapped limb
bone points where the file's own FK points it (2°), the spine and neck chains too (5°), the walk
walks; resampling keeps the motion."""

from __future__ import annotations

import numpy as np
import pytest

from snhc import load_body
from snhc.engine.bvh.reader import read_bvh
from snhc.engine.bvh.retarget import retarget
from snhc.engine.pose import ClipBinding, JointGraph, forward_kinematics, joint_positions
from snhc.engine.pose.skeleton import CHAINS

BONES = (("shoulder", "elbow"), ("elbow", "wrist"), ("hip", "knee"), ("knee", "ankle"))
LIMBS = [(f"{s}_{a}", f"{s}_{b}") for s in "lr" for a, b in BONES]
FILES = ["cmu_walk", "karate"]
BODIES = ["avatar", "nancy"]


@pytest.fixture(scope="module")
def imported(shared_data):
    """(file, body) -> (result, graph, posed joint centres (F, J, 3), the file's FK positions)."""
    cache: dict = {}

    def get(file: str, body_name: str):
        if (file, body_name) not in cache:
            path = shared_data / "bvh" / f"{file}.bvh"
            model = shared_data / "vrml" / "nancy_3name3d_v1.2b.wrl"
            if not path.exists() or (body_name == "nancy" and not model.exists()):
                pytest.skip(f"missing {path} or {model}")
            body = load_body(model if body_name == "nancy" else None)
            bvh = read_bvh(path)
            result = retarget(bvh, body)
            graph = JointGraph.from_body(body)
            binding = ClipBinding(result.clip, graph)
            world = forward_kinematics(graph, binding.sample(np.arange(binding.num_frames)
                                                             / binding.fps))
            cache[file, body_name] = (result, graph, joint_positions(graph, world),
                                      bvh.forward_kinematics()[1], bvh.names)
        return cache[file, body_name]

    return get


def _angles(result, graph, posed, fk, names, a: str, b: str) -> np.ndarray:
    """Per-frame angle (degrees) between the body's bone a->b and the file's bone."""
    by_joint = {j: n for n, j in result.mapped.items()}
    ours = posed[:, graph.index(b)] - posed[:, graph.index(a)]
    theirs = fk[:, names.index(by_joint[b])] - fk[:, names.index(by_joint[a])]
    cos = np.sum(ours * theirs, -1) / (np.linalg.norm(ours, axis=-1)
                                       * np.linalg.norm(theirs, axis=-1))
    return np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))


@pytest.mark.slow
@pytest.mark.parametrize("body", BODIES)
@pytest.mark.parametrize("file", FILES)
def test_limb_bones_point_where_the_files_bones_point(imported, file, body):
    result, graph, posed, fk, names = imported(file, body)
    for a, b in LIMBS:
        worst = _angles(result, graph, posed, fk, names, a, b).max()
        assert worst < 2.0, f"{a}->{b}: {worst:.2f}°"


@pytest.mark.parametrize("body", BODIES)
@pytest.mark.parametrize("file", FILES)
def test_spine_and_neck_chains_end_to_end(imported, file, body):
    result, graph, posed, fk, names = imported(file, body)
    # the spine runs from its lowest mapped joint to the neck; the pelvis below it is the
    # root's frame (docs/interchange.md)
    spine = [n for n in CHAINS["spine"][0] if n in result.mapped.values()]
    low, neck = spine[0], next(n for n in spine if n.startswith("vc"))
    assert _angles(result, graph, posed, fk, names, low, neck).max() < 5.0
    assert _angles(result, graph, posed, fk, names, neck, "skullbase").max() < 5.0


@pytest.mark.parametrize("body", BODIES)
def test_the_walk_walks(imported, body):
    _, graph, posed, _, _ = imported("cmu_walk", body)
    root = posed[:, graph.index("HumanoidRoot")]
    assert root[-1, 2] - root[0, 2] > 2.5  # forward (+Z), metres: about 3.2 m on both
    assert np.abs(root[:, 0]).max() < 0.2  # and straight
    ahead = np.sign(posed[:, graph.index("l_ankle"), 2] - posed[:, graph.index("r_ankle"), 2])
    assert np.count_nonzero(np.diff(ahead)) >= 4  # the feet overtake each other, step by step
    feet = posed[:, [graph.index("l_ankle"), graph.index("r_ankle")], 1]
    assert 0.0 < feet.min() < 0.1  # on the floor, not through it nor floating


def test_the_report_names_what_was_mapped_and_left_out(imported):
    walk = imported("cmu_walk", "nancy")[0]
    assert walk.family == "CMU/Daz"
    assert walk.mapped["lShldr"] == "l_shoulder" and walk.mapped["lShin"] == "l_knee"
    assert {"lButtock", "lCollar", "chest", "lIndex1"} <= set(walk.left_out)  # Nancy has none
    karate = imported("karate", "avatar")[0]
    assert karate.family == "Biovision" and not karate.left_out
    assert karate.mapped["LeftShoulder"] == "l_shoulder"
    assert karate.mapped["LeftCollar"] == "l_sternoclavicular"
    assert "left out" in walk.report() and "lButtock" in walk.report()


def test_resampling_keeps_the_motion(shared_data):
    bvh = read_bvh(shared_data / "bvh" / "cmu_walk.bvh")
    body = load_body(None)
    full = retarget(bvh, body).clip
    slow = retarget(bvh, body, fps=30).clip
    assert slow.fps == 30 and slow.num_frames == 86  # 2.858 s of 120 fps frames
    # 120 / 30 = 4: every resampled frame is an original one, to rounding
    diff = np.abs(slow.values - full.values[::4][:86])
    assert diff.max() <= 2


UNKNOWN = """HIERARCHY
ROOT Body
{
  OFFSET 0 0 0
  CHANNELS 3 Zrotation Xrotation Yrotation
  JOINT Tail
  {
    OFFSET 0 -1 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 0 -1 0
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.1
0 0 0 0 0 0
0 0 0 10 0 0
"""


def test_names_snhc_does_not_know_and_bad_rates_are_one_line():
    from snhc.content.errors import ConfigError, SnhcError
    from snhc.engine.bvh.reader import parse_bvh

    body = load_body(None)
    with pytest.raises(SnhcError, match="no joint name is one snhc knows"):
        retarget(parse_bvh(UNKNOWN, "tail.bvh"), body)
    named = parse_bvh(UNKNOWN.replace("Body", "Hips").replace("Tail", "LeftHip"), "hip.bvh")
    for fps in (0.0, -5.0, float("nan"), 5000.0):
        with pytest.raises(ConfigError, match="frame rate"):
            retarget(named, body, fps=fps)
    assert retarget(named, body, fps=25).clip.num_frames == 3  # 0.1 s at 25 fps: 0, 0.04, 0.08


def test_blocks_of_frames_give_the_same_baps_and_progress(shared_data, monkeypatch):
    from snhc.engine.bvh import retarget as module

    bvh = read_bvh(shared_data / "bvh" / "karate.bvh")
    body = load_body(None)
    whole = retarget(bvh, body).clip
    monkeypatch.setattr(module, "CHUNK", 50)
    done: list[int] = []
    blocks = retarget(bvh, body, progress=done.append).clip
    assert done == [50, 50, 50, 50, 15]
    np.testing.assert_array_equal(blocks.values, whole.values)
    np.testing.assert_array_equal(blocks.masks, whole.masks)
