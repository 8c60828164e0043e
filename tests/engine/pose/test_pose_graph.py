"""JointGraph: levels, the BAP drive table, the fold rule on Nancy's 17 joints, the report."""

import numpy as np
import pytest

from snhc.content.bap import BAPS
from snhc.content.errors import SnhcError
from snhc.content.model import Body, Joint
from snhc.engine.pose import JointGraph
from snhc.engine.pose.graph import IDENTITY_SLOT, ROTATION_BAPS


def _slot_baps(graph: JointGraph, joint: str) -> list[int]:
    row = graph.slots[graph.index(joint)]
    return [int(s) + 1 for s in row if s != IDENTITY_SLOT]


def test_full_skeleton_drives_every_rotation_bap_on_its_own_joint(hanim_body):
    graph = JointGraph.from_body(hanim_body)
    assert graph.folded == {} and graph.dropped == []
    assert set(graph.drives) == set(ROTATION_BAPS)
    assert all(graph.drives[n] == BAPS[n - 1].joint for n in ROTATION_BAPS)
    # zxy: abduct (Z), flexion (X), twisting (Y)
    assert _slot_baps(graph, "l_shoulder") == [34, 32, 36]
    assert _slot_baps(graph, "l_wrist") == [42, 44, 46]  # wrist flexion is the -Z BAP
    assert _slot_baps(graph, "HumanoidRoot") == [185, 186, 184]
    # deepest, 26 below the root: the eyeballs (after 24 vertebrae and the skull base) and
    # the last finger joints (vt1, 2 clavicle joints, shoulder, elbow, wrist, 4 finger joints)
    assert len(graph.levels) == 27
    assert {graph.names[int(j)] for j in graph.levels[-1]} == {
        f"{s}_{f}3" for s in "lr" for f in ("index", "middle", "ring", "pinky")
    } | {"l_eyeball_joint", "r_eyeball_joint"}


def test_levels_follow_parents(nancy_body):
    graph = JointGraph.from_body(nancy_body)
    depth = {int(j): d for d, level in enumerate(graph.levels) for j in level}
    for j, parent in enumerate(graph.parents):
        assert depth[j] == (0 if parent < 0 else depth[int(parent)] + 1)
    assert [graph.names[int(j)] for j in graph.roots] == ["HumanoidRoot"]


def test_nancy_folds_spine_and_clavicles_and_drops_fingers_and_toes(nancy_body):
    graph = JointGraph.from_body(nancy_body)
    assert graph.folded[122] == "vl1"  # vl5_tilt: below her lowest vertebra
    assert graph.folded[87] == "vl1"  # vt6_roll
    assert graph.folded[69] == "vl1"  # vc7_roll
    assert graph.folded[53] == "vc4"  # vc1_tilt
    assert graph.folded[24] == "l_shoulder" and graph.folded[29] == "r_shoulder"
    assert graph.folded[18] == "l_ankle" and graph.folded[21] == "r_ankle"
    assert graph.drives[38] == "l_elbow" and 38 not in graph.folded
    assert set(graph.dropped) == set(range(123, 181)) | {22, 23}
    assert set(graph.drives) | set(graph.dropped) == set(ROTATION_BAPS)
    # composed from the trunk outwards: clavicle joints before the shoulder's own BAPs
    assert _slot_baps(graph, "l_shoulder") == [24, 26, 28, 30, 34, 32, 36]
    vl1 = _slot_baps(graph, "vl1")
    assert vl1[:3] == [120, 122, 121] and vl1.index(110) < vl1.index(107) < vl1.index(69)


def test_report_names_driven_folded_and_dropped(nancy_body):
    text = JointGraph.from_body(nancy_body).report()
    assert "17 joints, 17 driven by BAPs" in text
    assert ("folded into l_shoulder: l_sternoclavicular, l_acromioclavicular (BAP 24, 26, 28, 30)"
            in text)
    assert "folded into vc4: vc1, vc2, vc3 (BAP 51-59)" in text
    assert "dropped 60 BAPs (22-23, 123-180): no joint on chain l_toes, r_toes, l_pinky" in text
    short = JointGraph.from_body(nancy_body).report(used=[38, 39, 131])
    assert "l_elbow <- BAP 38" in short
    assert "dropped 1 BAPs (131): no joint on chain l_pinky" in short
    assert "sternoclavicular" not in short


def test_bad_order_and_bad_hierarchy_are_user_errors(nancy_body):
    with pytest.raises(SnhcError, match="rotation order"):
        JointGraph.from_body(nancy_body, order="xxy")
    loop = Body("loop", [Joint("a", 1, np.zeros(3)), Joint("b", 0, np.zeros(3))], [], [])
    with pytest.raises(SnhcError, match="not a tree"):
        JointGraph.from_body(loop)


def test_body_without_humanoid_root_moves_its_first_root():
    body = Body("two", [Joint("hips", -1, np.zeros(3)), Joint("l_knee", 0, np.ones(3))], [], [])
    graph = JointGraph.from_body(body)
    assert graph.drives[184] == "hips" and graph.folded[184] == "hips"
    assert graph.drives[10] == "l_knee"
