"""The rig families the shared avatars do not show, on the KayKit rig renamed: Ready Player Me
(Mixamo names without the prefix), Unreal, Blender's Rigify (`DEF-` bones, the hips named
`spine`), FBX-style paths, H-Anim, and a VRM 1.0 bone map; each maps to the same body."""

from __future__ import annotations

import numpy as np
import pytest

from snhc.content.gltf import load_avatar

KAYKIT = ("hips", "spine", "chest", "head", "upperarm.l", "lowerarm.l", "wrist.l", "upperleg.l",
          "lowerleg.l", "foot.l", "toes.l")
RENAMED = {
    "Mixamo": ("Hips", "Spine", "Spine2", "Head", "LeftArm", "LeftForeArm", "LeftHand",
               "LeftUpLeg", "LeftLeg", "LeftFoot", "LeftToeBase"),
    "Unreal": ("pelvis", "spine_01", "spine_03", "head", "upperarm_l", "lowerarm_l", "hand_l",
               "thigh_l", "calf_l", "foot_l", "ball_l"),
    "Blender": ("DEF-spine", "DEF-spine.001", "DEF-spine.002", "head", "DEF-upper_arm.L",
                "DEF-forearm.L", "DEF-hand.L", "DEF-thigh.L", "DEF-shin.L", "DEF-foot.L",
                "DEF-toe.L"),
    "Biovision": ("Armature|Hips", "Armature|Spine", "Armature|Chest", "Armature|Head",
                  "Armature|LeftShoulder", "Armature|LeftElbow", "Armature|LeftWrist",
                  "Armature|LeftHip", "Armature|LeftKnee", "Armature|LeftAnkle",
                  "Armature|LeftToe"),
    "H-Anim": ("HumanoidRoot", "vl5", "vt7", "skullbase", "l_shoulder", "l_elbow", "l_wrist",
               "l_hip", "l_knee", "l_ankle", "l_metatarsal"),
}


def rename(doc, names) -> None:
    by_name = {n["name"]: n for n in doc["nodes"]}
    for side in "lr":  # KayKit's hand ends: a name no family knows
        by_name[f"hand.{side}"]["name"] = f"end_{side}"
    for old, new in zip(KAYKIT, names, strict=True):
        by_name[old]["name"] = new
        right = old.replace(".l", ".r")
        if right != old:
            for a, b in (("Left", "Right"), ("_l", "_r"), (".L", ".R"), ("l_", "r_")):
                if a in new:
                    by_name[right]["name"] = new.replace(a, b)
                    break


@pytest.fixture
def reference(kaykit):
    return load_avatar(kaykit()).body


@pytest.mark.parametrize("family", RENAMED)
def test_each_family_maps_the_same_rig(kaykit, reference, family):
    avatar = load_avatar(kaykit(lambda doc: rename(doc, RENAMED[family])))
    assert avatar.mapping == f"{family} names"
    assert [j.name for j in avatar.body.joints] == [j.name for j in reference.joints]
    np.testing.assert_allclose(avatar.body.centers, reference.centers, atol=1e-9)


def test_a_vrm_1_bone_map_wins_over_the_names(kaykit, reference):
    def vrm(doc):
        index = {n["name"]: i for i, n in enumerate(doc["nodes"])}
        bones = {"hips": "hips", "spine": "spine", "chest": "chest", "head": "head",
                 "UpperArm": "upperarm", "LowerArm": "lowerarm", "Hand": "wrist",
                 "UpperLeg": "upperleg", "LowerLeg": "lowerleg", "Foot": "foot", "Toes": "toes"}
        human = {}
        for bone, node in bones.items():
            if bone[0].isupper():
                for side, s in (("left", "l"), ("right", "r")):
                    human[f"{side}{bone}"] = {"node": index[f"{node}.{s}"]}
            else:
                human[bone] = {"node": index[node]}
        for n in doc["nodes"]:
            n["name"] = "bone"  # names say nothing: the map decides
        doc["extensionsUsed"] = ["VRMC_vrm"]
        doc["extensions"] = {"VRMC_vrm": {"specVersion": "1.0", "humanoid": {
            "humanBones": human}, "meta": {"name": "renamed", "authors": ["a", "b"]}}}
    avatar = load_avatar(kaykit(vrm))
    assert avatar.mapping == "VRM 1.0 humanoid" and avatar.body.name == "renamed"
    assert avatar.body.provenance["author"] == "a, b"
    assert [j.name for j in avatar.body.joints] == [j.name for j in reference.joints]
