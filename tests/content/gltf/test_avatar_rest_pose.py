"""The rest-pose rule on real data: on every shared avatar the EPFL applause and sad clips, and
the CMU walk retargeted from BVH, point the upper arms, forearms, thighs and shins where they
point on the built-in avatar, at every frame, with the avatar's own limb lengths (issue 18:
within 8 degrees median and 20 worst; measured 0.00 / 0.00). Without the rule a T-pose avatar
would be a quarter turn off."""

from __future__ import annotations

import numpy as np
import pytest

import snhc
from snhc.content.gltf import load_avatar
from snhc.engine.bvh import import_bvh

AVATARS = ("Michelle.glb", "Godette_vrm_v4.vrm", "Casual.glb",
           "kaykit_manny/manny_med_mod.gltf", "CesiumMan.glb")
BONES = [(f"{s}_{a}", f"{s}_{b}") for s in "lr"
         for a, b in (("shoulder", "elbow"), ("elbow", "wrist"), ("hip", "knee"),
                      ("knee", "ankle"))]


def directions(body, positions: np.ndarray) -> np.ndarray:
    """(F, 8, 3) unit bone directions in the body's own frame."""
    names = [j.name for j in body.joints]
    d = np.stack([positions[:, names.index(b)] - positions[:, names.index(a)]
                  for a, b in BONES], axis=1)
    return d / np.linalg.norm(d, axis=-1, keepdims=True)


def angles(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.degrees(np.arccos(np.clip(np.sum(a * b, axis=-1), -1.0, 1.0)))


@pytest.fixture(scope="module")
def bodies(shared_data):
    out = {name: load_avatar(shared_data / "avatars" / name) for name in AVATARS}
    out["built-in"] = snhc.load_body(None)
    return out


@pytest.mark.parametrize("clip", ["applause", "sad"])
@pytest.mark.parametrize("name", AVATARS)
def test_a_bap_clip_gives_the_built_in_avatars_limb_directions(bodies, data_file, name, clip):
    bap = snhc.read_bap(data_file(f"bap/epfl_1998/{clip}.bap"))
    reference = bodies["built-in"]
    want = directions(reference, snhc.joint_positions(bap, reference))
    body = bodies[name].body
    xyz = snhc.joint_positions(bap, body)
    off = angles(directions(body, xyz), want)
    assert np.median(off) <= 8.0 and off.max() <= 20.0, (np.median(off), off.max())
    # the avatar's own limb lengths: each bone keeps its rest length in every frame
    names = [j.name for j in body.joints]
    for a, b in BONES:
        rest = np.linalg.norm(body.joints[names.index(b)].center -
                              body.joints[names.index(a)].center)
        np.testing.assert_allclose(np.linalg.norm(xyz[:, names.index(b)] -
                                                  xyz[:, names.index(a)], axis=1), rest,
                                   rtol=1e-6)


@pytest.mark.parametrize("name", AVATARS)
def test_mocap_retargeted_onto_the_avatar_moves_its_limbs_as_on_the_built_in(bodies, data_file,
                                                                              name):
    walk = data_file("bvh/cmu_walk.bvh")
    reference = bodies["built-in"]
    want = directions(reference, snhc.joint_positions(import_bvh(walk, reference), reference))
    body = bodies[name].body
    off = angles(directions(body, snhc.joint_positions(import_bvh(walk, body), body)), want)
    assert np.median(off) <= 8.0 and off.max() <= 20.0, (np.median(off), off.max())


def test_without_the_rule_a_t_pose_avatar_would_be_a_quarter_turn_off(bodies, data_file):
    avatar = bodies["Michelle.glb"]
    names = [j.name for j in avatar.body.joints]
    bound = avatar.bind_centres[[names.index(b) for _, b in BONES]] - \
        avatar.bind_centres[[names.index(a) for a, _ in BONES]]
    bound /= np.linalg.norm(bound, axis=1, keepdims=True)
    ref = bodies["built-in"]
    rest = directions(ref, ref.centers[None])[0]
    upper_arms = angles(bound, rest)[[0, 4]]
    assert (upper_arms > 80).all()  # bound in a T-pose; swung down by the rule
    assert avatar.swings["l_shoulder"] == pytest.approx(upper_arms[0], abs=1e-6)
