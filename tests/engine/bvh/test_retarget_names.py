"""Which naming family a file's joints belong to, and what each name means in H-Anim."""

from __future__ import annotations

from snhc.engine.bvh.names import NECK, SPINE, map_names


def meaning(names: list[str]) -> tuple[str, dict[str, str], list[str]]:
    mapped = map_names(names)
    return mapped.family, {names[i]: r for i, r in mapped.roles.items()}, mapped.left_out


def test_left_shoulder_is_the_upper_arm_in_biovision_and_the_clavicle_in_mixamo():
    family, roles, _ = meaning(["Hips", "LeftCollar", "LeftShoulder", "LeftElbow", "LeftWrist"])
    assert family == "Biovision" and roles["LeftShoulder"] == "l_shoulder"
    family, roles, _ = meaning(["mixamorig:Hips", "mixamorig:LeftShoulder", "mixamorig:LeftArm",
                                "mixamorig:LeftForeArm", "mixamorig:LeftHand"])
    assert family == "Mixamo" and roles["mixamorig:LeftShoulder"] == "l_sternoclavicular"
    assert roles["mixamorig:LeftArm"] == "l_shoulder"


def test_cmu_daz_and_genesis_names():
    family, roles, left = meaning(["hip", "abdomen", "chest", "neck", "head", "lCollar",
                                   "lShldr", "lForeArm", "lHand", "rThigh", "rShin", "rFoot",
                                   "lButtock", "lIndex1"])
    assert family == "CMU/Daz"
    assert roles["abdomen"] == roles["chest"] == SPINE and roles["neck"] == NECK
    assert roles["lForeArm"] == "l_elbow" and roles["rShin"] == "r_knee"
    assert left == ["lButtock", "lIndex1"]
    _, roles, left = meaning(["hip", "abdomenLower", "lShldrBend", "lShldrTwist",
                              "lForearmBend", "lForearmTwist", "lThighBend", "lThighTwist"])
    assert roles["lShldrBend"] == "l_shoulder" and roles["lForearmBend"] == "l_elbow"
    assert set(left) == {"lShldrTwist", "lForearmTwist", "lThighTwist"}


def test_hanim_names_are_themselves_and_each_joint_is_used_once():
    family, roles, _ = meaning(["HumanoidRoot", "sacroiliac", "l_hip", "vl5", "vc4", "skullbase"])
    assert family == "H-Anim" and roles["vc4"] == "vc4" and roles["l_hip"] == "l_hip"
    _, roles, left = meaning(["Hips", "LeftHip", "LeftUpLeg", "Neck", "Neck"])
    assert roles["LeftHip"] == "l_hip" and left == ["LeftUpLeg", "Neck"]  # second ones out
