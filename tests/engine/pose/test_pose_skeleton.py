"""The encoded standard hierarchy and the fold rule's target choice."""

from snhc.engine.pose.skeleton import CHAIN_OF, STANDARD_JOINTS, STANDARD_PARENT, fold_target

NANCY = frozenset(
    "HumanoidRoot sacroiliac l_hip r_hip l_knee r_knee l_ankle r_ankle vl1 l_shoulder r_shoulder "
    "l_elbow r_elbow l_wrist r_wrist vc4 skullbase".split()
)


def test_hierarchy_is_the_hanim_default_skeleton(hanim_rows):
    assert {r["name"]: r["parent"] for r in hanim_rows} == STANDARD_PARENT
    assert len(STANDARD_JOINTS) == 89


def test_every_standard_joint_is_on_exactly_one_chain():
    assert set(CHAIN_OF) == set(STANDARD_JOINTS)


def test_spine_folds_up_to_the_nearest_vertebra_and_down_below_the_lowest():
    assert fold_target("vt6", NANCY) == "vl1"  # up: vt6 -> ... -> vt12 -> vl1
    assert fold_target("vc7", NANCY) == "vl1"
    assert fold_target("vc2", NANCY) == "vc4"
    assert fold_target("vl5", NANCY) == "vl1"  # nothing above on the spine: the first below
    assert fold_target("skullbase", NANCY) == "skullbase"


def test_limbs_fold_only_along_their_own_chain():
    assert fold_target("l_sternoclavicular", NANCY) == "l_shoulder"
    assert fold_target("r_acromioclavicular", NANCY) == "r_shoulder"
    assert fold_target("l_subtalar", NANCY) == "l_ankle"
    assert fold_target("r_midtarsal", NANCY) == "r_ankle"
    # fingers and toes are chains of their own: never folded into the wrist or the ankle
    for joint in ("l_index1", "r_thumb1", "l_pinky0", "l_metatarsal", "l_eyeball_joint"):
        assert fold_target(joint, NANCY) is None
    assert fold_target("l_index0", NANCY | {"l_index2"}) == "l_index2"
    assert fold_target("not_a_joint", NANCY) is None
