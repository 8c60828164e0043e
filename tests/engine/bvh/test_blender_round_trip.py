"""Real files through another tool's BVH conventions (`blender_bvh`: what Blender's BVH add-on
writes after importing a file): the motion comes back where it was.

* SphereMan (and joe, nana, surprise) have their skull base centre at the origin, under their
  feet: `.bap -> .bvh -> .bap` and the same file through Blender once turned them upside down
  (limbs 179° off, the root 2.1 m away). An H-Anim-named file is fitted onto the body's own
  joint centres.
* cmu_walk's first frame is its T-pose, legs almost straight: the hip's turn about its bone
  once came out at 98° there (17° on the next frame; 124.6° from Blender's copy, the foot 3.45
  cm off). It is now continuous with the next frame, and the copy imports as the original.
"""

from __future__ import annotations

import numpy as np
import pytest
from blender_bvh import Z_UP, blender_export

from snhc import joint_positions, load_body, read_bap
from snhc.content.bap import BAPS
from snhc.engine.bvh.reader import parse_bvh, read_bvh
from snhc.engine.bvh.retarget import retarget
from snhc.engine.bvh.writer import write_bvh
from snhc.engine.pose import JointGraph

SKULL_AT_ORIGIN = ["SphereMan_1.1.wrl", "joe_1.1.wrl", "nana_1.1.wrl", "surprise.wrl"]
NUMBER = {b.name: b.number - 1 for b in BAPS}


def _body(data_file, name: str):
    return load_body(data_file(f"vrml/freewrl_hanim/decompressed/{name}"))  # a skeleton will do


@pytest.mark.slow
@pytest.mark.parametrize("model", SKULL_AT_ORIGIN)
def test_a_body_with_its_skull_base_at_the_origin_comes_back_upright(data_file, tmp_path,
                                                                     model):
    body = _body(data_file, model)
    graph = JointGraph.from_body(body)
    assert np.allclose(graph.centers[graph.index("skullbase")], 0.0)  # as the model has it
    clip = read_bap(data_file("bap/epfl_1998/applause.bap"))
    write_bvh(clip, body, tmp_path / "clip.bvh")
    exported = read_bvh(tmp_path / "clip.bvh")
    want = joint_positions(clip, body)
    for spelling in (exported, parse_bvh(blender_export(exported), "blender.bvh")):
        back = retarget(spelling, body)
        assert back.family == "H-Anim"
        got = joint_positions(back.clip, body)
        assert np.abs(got - want).max() < 1e-3, model  # metres, every joint, every frame


def test_the_blender_copy_is_z_up_with_six_channels_and_tabs(data_file):
    walk = read_bvh(data_file("bvh/cmu_walk.bvh"))
    text = blender_export(walk)
    copy = parse_bvh(text, "blender.bvh")
    assert "\n\tJOINT abdomen\n" in text and "Frame Time: 0.008333\n" in text
    assert all(len(j.channels) == 6 for j in copy.joints)
    assert copy.fps == 120.0  # 1 / 0.008333 snaps to 120
    up = copy.rest_positions()[copy.names.index("head")] - copy.rest_positions()[0]
    assert up[2] > 0.9 * np.linalg.norm(up)  # +Z up
    np.testing.assert_allclose(copy.forward_kinematics()[1],
                               walk.forward_kinematics()[1] @ Z_UP.T, atol=1e-3)


@pytest.fixture(scope="module")
def walks(shared_data):
    """cmu_walk imported onto the avatar as it is and through Blender's conventions."""
    path = shared_data / "bvh" / "cmu_walk.bvh"
    if not path.exists():
        pytest.skip(f"missing {path}")
    walk = read_bvh(path)
    body = load_body(None)
    copy = parse_bvh(blender_export(walk), "blender.bvh")
    return walk, body, retarget(walk, body).clip, retarget(copy, body).clip


@pytest.mark.slow
def test_the_blender_copy_of_a_walk_imports_as_the_walk_every_frame(walks):
    _, body, direct, through = walks
    gap = np.linalg.norm(joint_positions(direct, body) - joint_positions(through, body), axis=-1)
    assert gap.max() < 1e-3  # metres, frame 0 included


@pytest.mark.slow
def test_the_first_frame_of_a_walk_continues_into_the_next(walks):
    _, _, clip, _ = walks
    degrees = np.degrees(clip.values * 1e-5)
    for side in "lr":
        for joint in ("hip", "knee", "ankle"):
            k = NUMBER[f"{side}_{joint}_twisting"]
            assert abs(degrees[0, k] - degrees[1, k]) < 5.0, (side, joint, degrees[:3, k])


@pytest.mark.slow
def test_the_first_frame_puts_the_foot_where_the_files_foot_points(walks):
    walk, body, clip, _ = walks
    rot, pos = walk.forward_kinematics()
    foot = walk.names.index("lFoot")
    toes = np.einsum("fij,j->fi", rot[:, foot], walk.joints[foot].end)  # to the End Site
    graph = JointGraph.from_body(body)
    posed = joint_positions(clip, body)
    ours = posed[:, graph.index("l_metatarsal")] - posed[:, graph.index("l_ankle")]
    cos = np.sum(ours * toes, -1) / np.linalg.norm(ours, axis=-1) / np.linalg.norm(toes, axis=-1)
    angle = np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))
    # the two feet are shaped differently: about 6° everywhere (13.3° at frame 0 before)
    assert angle[0] < 8.0 and angle.max() < 8.0, angle[:3]
