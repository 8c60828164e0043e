"""Every shared avatar loads as an H-Anim body: its rig mapped, its frame turned to +Y up and
facing +Z, in metres, its skins, textures and morph targets kept (shared/data/avatars)."""

from __future__ import annotations

import numpy as np
import pytest

from snhc.content.gltf import load_avatar
from snhc.content.gltf.humanoid import REQUIRED

# file -> (mapping source, joints of the body, mesh height after the re-pose (m), textured
# materials, turned)
AVATARS = {
    "Michelle.glb": ("Mixamo names", 53, 1.651, 1, ""),
    "Godette_vrm_v4.vrm": ("VRM 0.x humanoid", 46, 1.493, 4, "half turn"),
    "Casual.glb": ("Quaternius names", 49, 1.856, 0, ""),
    "kaykit_manny/manny_med_mod.gltf": ("KayKit names", 20, 2.205, 1, ""),
    "CesiumMan.glb": ("CesiumMan names", 20, 1.511, 1, ""),
}


@pytest.fixture(scope="module")
def avatars(shared_data):
    return {name: load_avatar(shared_data / "avatars" / name) for name in AVATARS}


@pytest.mark.parametrize("name", AVATARS)
def test_each_avatar_is_a_whole_humanoid_in_the_body_frame(avatars, name):
    source, joints, height, textured, turned = AVATARS[name]
    avatar = avatars[name]
    body = avatar.body
    names = [j.name for j in body.joints]
    assert avatar.mapping == source
    assert len(body.joints) == joints and set(REQUIRED) <= set(names)
    assert len(set(names)) == len(names)
    assert names[0] == "HumanoidRoot" and body.joints[0].parent == -1
    assert all(0 <= j.parent < len(names) for j in body.joints[1:])
    lo, hi = body.bounds()
    assert hi[1] - lo[1] == pytest.approx(height, abs=0.01)  # metres, +Y up
    assert abs(lo[1]) < 0.02  # standing on y = 0
    c = {j.name: j.center for j in body.joints}
    assert c["l_hip"][0] > c["r_hip"][0] and c["l_shoulder"][0] > c["r_shoulder"][0]  # +X left
    foot = _bound_to(body, [names.index(j) for j in ("l_ankle", "l_metatarsal") if j in names])
    assert foot[:, 2].max() - c["l_ankle"][2] > 1.5 * (c["l_ankle"][2] - foot[:, 2].min())
    assert c["skullbase"][1] > c["l_shoulder"][1] > c["l_hip"][1] > c["l_knee"][1]
    assert sum(m.texture is not None for m in body.materials) == textured
    assert turned in avatar.turned


def _bound_to(body, joints: list[int]) -> np.ndarray:
    """The vertices whose largest weight is on one of `joints` (the foot: its toes reach
    further forward of the ankle than its heel reaches back)."""
    return np.concatenate([s.positions[np.isin(s.skin_joints[np.arange(len(s.positions)),
                                                             s.skin_weights.argmax(axis=1)],
                                               joints)] for s in body.segments])


@pytest.mark.parametrize("name", AVATARS)
def test_skin_weights_are_four_renormalised_influences_on_existing_joints(avatars, name):
    body = avatars[name].body
    for seg in body.segments:
        assert seg.skin_joints is not None and seg.skin_weights is not None
        assert seg.skin_joints.shape == seg.skin_weights.shape == (len(seg.positions), 4)
        assert int(seg.skin_joints.max()) < len(body.joints)
        np.testing.assert_allclose(seg.skin_weights.sum(axis=1), 1.0, atol=1e-5)
        assert (seg.skin_weights >= 0).all()
        assert len(seg.triangles) and int(seg.triangles.max()) < len(seg.positions)
        np.testing.assert_allclose(np.linalg.norm(seg.normals, axis=1), 1.0, atol=1e-4)


def test_a_pelvis_is_added_and_the_legs_hang_from_it(avatars):
    avatar = avatars["Michelle.glb"]
    names = [j.name for j in avatar.body.joints]
    pelvis = names.index("sacroiliac")
    assert "sacroiliac" in avatar.added
    assert avatar.body.joints[names.index("l_hip")].parent == pelvis
    assert avatar.body.joints[pelvis].parent == 0


def test_a_rig_without_a_neck_gets_one_at_the_head(avatars):
    avatar = avatars["kaykit_manny/manny_med_mod.gltf"]
    body = avatar.body
    names = [j.name for j in body.joints]
    assert "vc7" in avatar.added
    assert body.joints[names.index("skullbase")].parent == names.index("vc7")
    np.testing.assert_allclose(body.joints[names.index("vc7")].center,
                               body.joints[names.index("skullbase")].center)


def test_names_family_by_family(avatars):
    mapped = {name: a.mapped for name, a in avatars.items()}
    assert mapped["Michelle.glb"]["mixamorig:LeftShoulder"] == "l_sternoclavicular"
    assert mapped["Michelle.glb"]["mixamorig:LeftArm"] == "l_shoulder"
    assert mapped["Michelle.glb"]["mixamorig:Neck"] == "vc7"
    assert mapped["kaykit_manny/manny_med_mod.gltf"]["wrist.l"] == "l_wrist"
    assert avatars["kaykit_manny/manny_med_mod.gltf"].merged["hand.l"] == "l_wrist"  # an end
    assert mapped["Casual.glb"]["Hand.L"] == "l_wrist"
    assert mapped["CesiumMan.glb"]["Skeleton_arm_joint_L__4_"] == "l_shoulder"
    assert mapped["CesiumMan.glb"]["Skeleton_arm_joint_R"] == "r_shoulder"
    godette = avatars["Godette_vrm_v4.vrm"]
    assert godette.mapped["upper_arm.l_Armature"] == "l_shoulder"  # from the VRM bone map
    assert godette.merged["HairBall_L"] == "skullbase"  # spring bones ride on the head


def test_node_scales_and_axes_are_carried_into_metres(avatars):
    assert avatars["Casual.glb"].scale == pytest.approx(100.0, rel=1e-4)  # joints scaled 100
    assert avatars["Michelle.glb"].scale == pytest.approx(1.0, rel=1e-4)
    cesium = avatars["CesiumMan.glb"].body  # bind space is Z-up; the Z_UP node is undone
    c = {j.name: j.center for j in cesium.joints}
    assert c["skullbase"][1] - c["l_ankle"][1] > 1.0


def test_four_skins_sharing_one_rig_are_one_body(avatars):
    casual = avatars["Casual.glb"]
    assert len({s.name.split(".")[0] for s in casual.body.segments}) == 4  # body, feet, ...
    assert not casual.diagnostics


def test_morph_targets_and_uvs_are_kept(avatars):
    face = next(s for s in avatars["Godette_vrm_v4.vrm"].body.segments
                if s.name.startswith("FaceMesh"))
    assert len(face.morph_targets) == 15
    assert all(d.shape == face.positions.shape for d in face.morph_targets.values())
    assert face.uvs is not None and face.uvs.shape == (len(face.positions), 2)


def test_the_report_says_what_was_mapped_merged_turned_and_swung(avatars):
    lines = avatars["Godette_vrm_v4.vrm"].report()
    text = "\n".join(lines)
    assert lines[0].startswith("rig        VRM 0.x humanoid: 45 joints mapped")
    assert "HairBall_L->skullbase" in text and "half turn about +Y" in text
    assert "l_shoulder 85 deg" in text  # T-pose arms swung down
