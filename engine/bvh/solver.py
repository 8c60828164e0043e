"""The retargeting solver: BVH world rotations and positions -> one body's BAPs, all frames at
once, down the body's tree one joint at a time (docs/interchange.md, "BVH in"):

1. Each body joint that a BVH joint maps to gets a target world rotation: the BVH joint's world
   rotation times a rest correction C, the smallest rotation taking the body's rest bone (its
   centre to the next mapped joint's) onto the BVH's rest bone. That takes the rest poses into
   account (T-pose arms against H-Anim's arms down) and keeps the BVH's twist; a last swing
   makes the bone point exactly where the BVH bone points in that frame. The root, the
   sacroiliac and the skull base are frames, taken as they are (both skeletons rest upright
   facing +Z; the face looks where the file's head looks). The torso joints share one C, from
   the lowest mapped one to the neck, so the torso leans as the file's does without bending each
   vertebra by the two skeletons' different curvatures. A joint with no mapped child keeps its
   mapped parent's C.
2. The local rotation (the parent's solved world⁻¹ · target) is decomposed into the joint's own
   BAPs in the player's rotation order (`JointGraph.order`, R = Rz·Rx·Ry): three channels by
   Euler angles; two (elbow, knee, ankle, clavicles) so that the bone still points exactly where
   the target points (`rotations.two_axis`); one by its angle. A hinge (elbow, knee: flexion and
   twisting only) bends in one plane, so the joint above it first turns about its own bone to
   put the next bone's direction in that plane.
3. Unmapped body joints stay at rest: the bone between two mapped joints is rigid.
"""

from __future__ import annotations

import numpy as np

from snhc.content.bap import BAPS, NUM_BAPS
from snhc.content.errors import SnhcError
from snhc.engine.bvh import rotations as rot
from snhc.engine.pose.graph import JointGraph
from snhc.engine.pose.skeleton import CHAIN_OF, CHAINS

CERVICAL = CHAINS["spine"][0][-8:-1]  # vc7 ... vc1
TORSO = CHAINS["spine"][0][:-8]  # vl5 ... vt1
# joints taken as frames: both skeletons rest upright facing +Z, and the face must look where
# the file's head looks
FRAMES = ("HumanoidRoot", "sacroiliac", "skullbase")


class Solver:
    """Solves the body's joints top-down, all frames at once (module docstring, steps 1-3)."""

    def __init__(self, graph: JointGraph, assign: dict[int, int], world_rot: np.ndarray,
                 world_pos: np.ndarray, rest: np.ndarray) -> None:
        self.graph = graph
        self.assign = assign
        self.world_rot = world_rot
        self.world_pos = world_pos
        self.rest = rest
        self.frames = len(world_rot)
        self.child = {j: self._primary_child(j) for j in assign}
        self.channels = {j: _own_channels(graph, name) for j, name in enumerate(graph.names)}
        self.correction: dict[int, np.ndarray] = {}
        self.torso_correction = self._torso_correction()
        self.solved = np.empty((self.frames, len(graph.names), 3, 3))
        self.values = np.zeros((self.frames, NUM_BAPS), dtype=np.int64)
        self.written: list[int] = []

    def _torso_correction(self) -> np.ndarray:
        """One rest correction for all torso joints: from the lowest mapped one to the neck
        (or the skull base), the body's rest chord onto the file's."""
        names = self.graph.names
        torso = [j for j in self.assign if names[j] in TORSO]
        top = [j for j in self.assign if names[j] in (*CERVICAL, "skullbase")]
        if not torso or not top:
            return np.eye(3)
        low = min(torso, key=lambda j: TORSO.index(names[j]))
        high = min(top, key=lambda j: (*CERVICAL, "skullbase").index(names[j]))
        body = self.graph.centers[high] - self.graph.centers[low]
        return rot.between(body, self.rest[self.assign[high]] - self.rest[self.assign[low]])

    def _mapped_parent(self, j: int) -> int | None:
        p = int(self.graph.parents[j])
        while p >= 0 and p not in self.assign:
            p = int(self.graph.parents[p])
        return p if p >= 0 else None

    def _primary_child(self, j: int) -> int | None:
        """The mapped joint whose bone continues j's: same chain, else the spine, else any."""
        kids = [k for k in self.assign if k != j and self._mapped_parent(k) == j]
        if not kids:
            return None
        chain = CHAIN_OF.get(self.graph.names[j], ("", 0))[0]
        for want in (chain, "spine"):
            for k in kids:
                if CHAIN_OF.get(self.graph.names[k], ("", 0))[0] == want:
                    return k
        return kids[0]

    def bone(self, j: int) -> np.ndarray | None:
        """j's rest bone in the body, unit (centre to its primary child's centre)."""
        k = self.child.get(j)
        return None if k is None else rot.unit(self.graph.centers[k] - self.graph.centers[j])

    def target_direction(self, j: int) -> np.ndarray:
        """(F, 3) unit: where the BVH bone for j points in each frame."""
        k = self.child[j]
        assert k is not None
        return rot.unit(self.world_pos[:, self.assign[k]] - self.world_pos[:, self.assign[j]])

    def target(self, j: int) -> np.ndarray:
        """(F, 3, 3) the world rotation j should have (step 1)."""
        b = self.assign[j]
        h = self.bone(j)
        parent = self._mapped_parent(j)
        name = self.graph.names[j]
        if parent is None or name in FRAMES:
            self.correction[j] = np.eye(3)  # a frame, taken as it is
            return self.world_rot[:, b]
        if name in TORSO:  # the torso turns as one: a bent bone would tilt the chest
            self.correction[j] = self.torso_correction
            return self.world_rot[:, b] @ self.torso_correction
        if h is None:  # no bone of its own: keep the parent's rest correction
            self.correction[j] = self.correction.get(parent, np.eye(3))
            return self.world_rot[:, b] @ self.correction[j]
        k = self.child[j]
        assert k is not None
        rest_bone = rot.unit(self.rest[self.assign[k]] - self.rest[b])
        self.correction[j] = rot.between(h, rest_bone)
        goal = self.world_rot[:, b] @ self.correction[j]
        return rot.between(goal @ h, self.target_direction(j)) @ goal

    def solve(self) -> np.ndarray:
        graph = self.graph
        for level in graph.levels:
            for j in level:
                j = int(j)
                p = int(graph.parents[j])
                parent = self.solved[:, p] if p >= 0 else np.broadcast_to(np.eye(3), (self.frames,
                                                                                      3, 3))
                if j not in self.assign or not self.channels[j]:
                    self.solved[:, j] = parent
                    continue
                goal = self.target(j)
                goal = self._hinge_fix(j, parent, goal)
                local = np.swapaxes(parent, -1, -2) @ goal
                self.solved[:, j] = parent @ self._set_baps(j, local)
        return self.values

    def _hinge_fix(self, j: int, parent: np.ndarray, goal: np.ndarray) -> np.ndarray:
        """Turn j about its own bone so that its child's bone is in the child's bending plane."""
        k = self.child.get(j)
        h = self.bone(j)
        if k is None or h is None or self.child.get(k) is None:
            return goal
        chans = self.channels[k]
        hk = self.bone(k)
        assert hk is not None
        if len(chans) != 2 or abs(hk[chans[1][0]]) < 0.7:  # not flexion + twist about the bone
            return goal
        outer, inner = chans[0][0], chans[1][0]
        e1 = np.eye(3)[outer]
        t = self.target_direction(k)
        grandchild = self.child[k]
        assert grandchild is not None
        goal_k = self.world_rot[:, self.assign[k]] @ rot.between(hk, rot.unit(
            self.rest[self.assign[grandchild]] - self.rest[self.assign[k]]))
        reach = np.sqrt(max(1.0 - float(hk[inner]) ** 2, 0.0))
        for _ in range(3):  # the child's own twist moves its reach a little: settle it
            twist = rot.twist_angle(np.swapaxes(goal, -1, -2) @ goal_k, np.eye(3)[inner])
            wanted = (rot.axis_angle(np.eye(3)[inner], twist) @ hk) @ e1
            u = np.einsum("fji,fj->fi", goal, t)  # child's target in j's frame
            along = u @ h
            a_ = u @ e1 - h[outer] * along
            b_ = np.cross(h, u) @ e1
            c_ = h[outer] * along
            radius = np.hypot(a_, b_)
            # turning j sweeps u·e1 over c ± radius; the child reaches |u·e1| <= reach: aim at
            # the wanted value, else at the nearest one the child can still reach
            low, high = np.maximum(-reach, c_ - radius), np.minimum(reach, c_ + radius)
            aim = np.where(low <= high, np.clip(wanted, low, high), wanted)
            ratio = np.clip((aim - c_) / np.maximum(radius, 1e-12), -1.0, 1.0)
            delta = np.arctan2(b_, a_)
            spread = np.arccos(ratio)
            psi = np.stack([delta + spread, delta - spread])
            psi = (psi + np.pi) % (2 * np.pi) - np.pi
            psi = np.where(np.abs(psi[0]) <= np.abs(psi[1]), psi[0], psi[1])
            psi = np.where(radius < 1e-6, 0.0, psi)
            goal = goal @ rot.axis_angle(np.broadcast_to(h, (self.frames, 3)), -psi)
        return goal

    def _set_baps(self, j: int, local: np.ndarray) -> np.ndarray:
        """Decompose a local rotation into j's BAPs (step 2); returns the rotation they make."""
        chans = self.channels[j]
        axes = [c[0] for c in chans]
        if len(chans) == 3:
            angles = rot.euler(local, "".join("xyz"[a] for a in axes))
        elif len(chans) == 2:
            missing = 3 - axes[0] - axes[1]
            h = self.bone(j)
            rest = h if h is not None else np.eye(3)[missing]
            angles = rot.two_axis(local, rest, axes[0], axes[1])
        else:
            angles = rot.twist_angle(local, np.eye(3)[axes[0]])[..., None]
        for n, (_, number, sign) in enumerate(chans):
            self.values[:, number - 1] = np.rint(sign * angles[..., n] / 1e-5).astype(np.int64)
            self.written.append(number)
        made = self.values[:, [c[1] - 1 for c in chans]] * 1e-5
        return rot.compose(axes, made * np.array([c[2] for c in chans]))


def _own_channels(graph: JointGraph, name: str) -> list[tuple[int, int, float]]:
    """(axis index, BAP number, sign) of the joint's own rotation BAPs, outermost first."""
    own = [b for b in BAPS if b.joint == name and b.kind == "rotation"]
    chans = []
    for b in own:
        axis = int(np.argmax(np.abs(b.axis)))
        chans.append((axis, b.number, float(np.sign(b.axis[axis]))))
    chans.sort(key=lambda c: graph.order.index("xyz"[c[0]]))
    if len({c[0] for c in chans}) != len(chans):
        raise SnhcError(f"joint {name}: two BAPs on one axis; cannot decompose")
    return chans
