"""Real EPFL 1998 samples on real bodies: what the joints do in the world, not just arrays.

Bodies: the H-Anim default skeleton (89 joints), Nancy's 17 joints from the facts table, Nancy
converted from her VRML file, and the project's default avatar pack.
"""

from __future__ import annotations

import os

import numpy as np
import pytest

from snhc.content.bap import read_bap
from snhc.content.model import Body
from snhc.engine.pose import ClipBinding, JointGraph, Pose, forward_kinematics, joint_positions
from snhc.engine.pose.fk import transform_points

BODIES = ("hanim", "nancy", "nancy_vrml", "default_pack")


def _load(kind: str, request) -> Body:
    if kind in ("hanim", "nancy"):
        return request.getfixturevalue(f"{kind}_body")
    if kind == "nancy_vrml":
        from snhc.content.convert import convert

        shared = request.getfixturevalue("shared_data")
        return convert(shared / "vrml" / "nancy_3name3d_v1.2b.wrl").body
    from snhc.content.pack import DEFAULT_PACK, load_pack

    if not DEFAULT_PACK.exists() and os.environ.get("CI") != "true":
        pytest.skip(f"default avatar pack not built yet: {DEFAULT_PACK}")
    return load_pack(DEFAULT_PACK)


@pytest.fixture(scope="module", params=BODIES)
def body(request) -> Body:
    return _load(request.param, request)


class Played:
    """A clip played on a body: every frame's world matrices and joint positions in metres."""

    def __init__(self, body: Body, clip_path) -> None:
        self.body = body
        self.clip = read_bap(clip_path)
        self.graph = JointGraph.from_body(body)
        self.binding = ClipBinding(self.clip, self.graph)
        frames = Pose(self.binding.rotations, self.binding.translation)
        self.world = forward_kinematics(self.graph, frames)
        self.metres = joint_positions(self.graph, self.world) * body.metres_per_unit

    def at(self, joint: str) -> np.ndarray:
        """(F, 3) world position of a joint centre over the clip, metres."""
        return self.metres[:, self.graph.index(joint)]

    def has(self, joint: str) -> bool:
        return joint in self.graph.names


@pytest.fixture(scope="module")
def play(shared_data):
    def run(body: Body, name: str) -> Played:
        return Played(body, shared_data / "bap" / "epfl_1998" / f"{name}.bap")

    return run


def _bend(played: Played, side: str) -> np.ndarray:
    """(F,) elbow bend in degrees: 180 minus the angle between upper arm and forearm."""
    shoulder, elbow, wrist = (played.at(f"{side}_{j}") for j in ("shoulder", "elbow", "wrist"))
    u, v = shoulder - elbow, wrist - elbow
    cos = np.sum(u * v, -1) / np.linalg.norm(u, axis=-1) / np.linalg.norm(v, axis=-1)
    return 180.0 - np.degrees(np.arccos(np.clip(cos, -1, 1)))


def test_applause_bends_both_elbows_about_90_with_forearms_forward(body, play):
    played = play(body, "applause")
    assert played.clip.fps == 30 and played.binding.duration == pytest.approx(59 / 30)
    for side, bap in (("l", 38), ("r", 39)):
        k = int(np.argmax(played.clip.values[:, bap - 1]))  # the frame of strongest flexion
        bend = _bend(played, side)
        assert bend[0] < 25, "starts with the arms nearly straight"
        assert 70 < bend[k] < 110, f"{side} elbow bend {bend[k]:.1f} deg at frame {k}"
        forearm = played.at(f"{side}_wrist")[k] - played.at(f"{side}_elbow")[k]
        forearm /= np.linalg.norm(forearm)
        assert forearm[2] > 0.6, f"{side} forearm points {forearm.round(2)}, not forward (+Z)"
        assert played.at(f"{side}_wrist")[k, 2] > played.at(f"{side}_elbow")[k, 2] + 0.1
    # the hands meet in front of the body: the wrists come together
    gap = np.linalg.norm(played.at("l_wrist") - played.at("r_wrist"), axis=-1)
    assert gap.min() < 0.6 * gap[0]


def _palms(played: Played, world: np.ndarray | None = None):
    """(F, 3) palm centres (8 cm below each wrist at rest) and (F, 3) palm normals, per side.
    H-Anim rest pose: the arms hang with the palms to the thighs (left -X, right +X)."""
    world = played.world if world is None else world
    down = np.array([0.0, -0.08, 0.0]) / played.body.metres_per_unit
    out = {}
    for side, normal in (("l", [-1.0, 0.0, 0.0]), ("r", [1.0, 0.0, 0.0])):
        j = played.graph.index(f"{side}_wrist")
        centre = transform_points(world, j, (played.graph.centers[j] + down)[None])[:, 0]
        out[side] = (centre * played.body.metres_per_unit, world[:, j, :3, :3] @ normal)
    return out


def test_applause_palms_meet_in_front_of_the_chest(body, play):
    """Both elbow twistings are negative (-83 / -84.5 deg): not mirrored, so one forearm
    pronates and the other supinates, and the hands clap one onto the other (docs/bap-files.md)."""
    played = play(body, "applause")
    palms = _palms(played)
    (lc, ln), (rc, rn) = palms["l"], palms["r"]
    gap = np.linalg.norm(lc - rc, axis=-1)
    k = int(np.argmin(gap))
    assert gap[k] < 0.45 * gap[0], f"palms {gap[0]:.3f} -> {gap[k]:.3f} m apart"
    assert ln[k] @ rn[k] < -0.9, "the palms face each other"
    assert ln[k][1] > 0.7 and rn[k][1] < -0.7, "left palm up, right palm down onto it"
    root = played.at(played.graph.names[int(played.graph.roots[0])])[k]
    middle = (lc[k] + rc[k]) / 2 - root
    assert abs(middle[0]) < 0.03 and middle[2] > 0.25, f"hands meet at {middle.round(2)}"


def test_greta_order_would_clap_off_to_the_side(hanim_body, play):
    """The reason for the default order: with R = Rz·Ry·Rx (twist after flexion) the same
    applause values swing both forearms to the humanoid's left and the hands never meet."""
    played = play(hanim_body, "applause")
    greta = JointGraph.from_body(hanim_body, order="zyx")
    binding = ClipBinding(played.clip, greta)
    world = forward_kinematics(greta, Pose(binding.rotations, binding.translation))
    (lc, _), (rc, _) = _palms(played, world).values()
    gap = np.linalg.norm(lc - rc, axis=-1)
    assert gap.min() > 0.6 * gap[0]
    assert ((lc + rc) / 2)[np.argmin(gap), 0] > 0.15  # off to the left


def test_sad_brings_the_head_forward_and_down(body, play):
    played = play(body, "sad")
    assert played.clip.num_frames == 194
    head = played.at("skullbase")
    move = head[-1] - head[0]
    assert move[2] > 0.05 and move[1] < -0.03, f"skull base moved {move.round(3)} m"
    # a point on top of the head (20 cm above the skull base) moves forward and down more
    j = played.graph.index("skullbase")
    top_rest = played.graph.centers[j] + np.array([0.0, 0.2, 0.0]) / body.metres_per_unit
    top = transform_points(played.world, j, top_rest[None])[:, 0] * body.metres_per_unit
    top_move = top[-1] - top[0]
    assert top_move[2] > move[2] and top_move[1] < move[1]
    # the face looks down: the head's up axis leans forward by tens of degrees
    up = played.world[-1, j, :3, :3] @ np.array([0.0, 1.0, 0.0])
    assert np.degrees(np.arctan2(up[2], up[1])) > 30
    assert abs(move[0]) < 0.01  # straight ahead, no sideways drift


def test_bof_raises_both_shoulders_symmetrically(body, play):
    played = play(body, "bof")
    k = 45  # the top of the shrug (BAP 24/25 at +-20 deg, 28/29 at +13.6/-14.4 deg)
    assert played.clip.values[k, 23] == -played.clip.values[k, 24] > 0  # mirrored signs
    if played.has("l_sternoclavicular") or played.has("l_acromioclavicular"):
        ends = ("shoulder",)  # the clavicles lift the shoulder joints themselves
        rise = 0.03
    else:
        # no clavicles: their rotations fold into the shoulders (docs/pose.md), which keeps
        # the arms' net abduction, so the elbows swing out and up
        assert {played.graph.folded[n] for n in (24, 28)} == {"l_shoulder"}
        assert {played.graph.folded[n] for n in (25, 29)} == {"r_shoulder"}
        ends = ("elbow",)
        rise = 0.005
    for end in ends:
        left = played.at(f"l_{end}")[k] - played.at(f"l_{end}")[0]
        right = played.at(f"r_{end}")[k] - played.at(f"r_{end}")[0]
        assert left[1] > rise and right[1] > rise, f"{end}s rose {left[1]:.3f}, {right[1]:.3f} m"
        assert left[1] == pytest.approx(right[1], rel=0.25)
        assert np.sign(left[0]) == -np.sign(right[0])  # mirrored in X
        assert abs(left[0]) == pytest.approx(abs(right[0]), rel=0.5, abs=0.01)


def test_nancy_from_vrml_binds_like_the_facts_table(request):
    converted = JointGraph.from_body(_load("nancy_vrml", request))
    table = JointGraph.from_body(request.getfixturevalue("nancy_body"))
    assert sorted(converted.names) == sorted(table.names)
    assert converted.folded == table.folded and converted.dropped == table.dropped
