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
   put the next bone's direction in that plane, as far as it must and the hinge's own twist
   from the file allows (`hinge_turn`: a least-cost turn, one closed search per frame, so a
   nearly straight leg does not take a large turn for a small gain).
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
        """Turn j about its own bone so that its child's bone is in the child's bending plane,
        the child's own twist kept where that costs j little turn (`hinge_turn`)."""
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
        e1, e2 = np.eye(3)[outer], np.eye(3)[inner]
        grandchild = self.child[k]
        assert grandchild is not None
        goal_k = self.world_rot[:, self.assign[k]] @ rot.between(hk, rot.unit(
            self.rest[self.assign[grandchild]] - self.rest[self.assign[k]]))
        # the child's target along e1 in j's frame, as j turns by psi about h:
        # c + a cos psi + b sin psi
        u = np.einsum("fji,fj->fi", goal, self.target_direction(k))
        along = u @ h
        sweep = (u @ e1 - h[outer] * along, np.cross(h, u) @ e1, h[outer] * along)
        # what the child's own twist t gives along e1: A cos t + B sin t; j's turn about its
        # bone turns the child's twist about its axis alike (the two axes are within a few
        # degrees: sign s), from the twist it has now
        twist = rot.twist_angle(np.swapaxes(goal, -1, -2) @ goal_k, e2)
        wanted = (float(hk @ e1), float(np.cross(e2, hk) @ e1), twist, float(np.sign(h @ e2)))
        reach = np.sqrt(max(1.0 - float(hk[inner]) ** 2, 0.0))
        psi = hinge_turn(sweep, wanted, reach)
        return goal @ rot.axis_angle(np.broadcast_to(h, (self.frames, 3)), -psi)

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


TURN_COST = 1.0  # a radian of turn of the joint above a hinge costs as much as one of its twist
_COARSE = np.radians(np.arange(-180.0, 181.0, 2.0))  # the search for the best turn
_FINE = np.linspace(-1.0, 1.0, 41)  # its refinements, in steps of the last grid


def hinge_turn(sweep: tuple[np.ndarray, np.ndarray, np.ndarray],
               wanted: tuple[float, float, np.ndarray, float], reach: float) -> np.ndarray:
    """(F,) the turn psi of the joint above a hinge about its own bone (docs/interchange.md,
    "Retargeting", step 2). With x(psi) = c + a cos psi + b sin psi the hinge's next bone along
    the hinge's flexion axis, which the hinge reaches only within +-reach, and
    w(psi) = A cos(t + s psi) + B sin(t + s psi) what the hinge's own twist t from the file
    puts there, psi minimises

        TURN_COST psi² + ((x - w) / reach)² + 10⁴ (max(0, |x| - reach) / reach)²

    the turn against the hinge's twist leaving the file's, a reachable direction first. Where
    the two bones are nearly in line, matching the twist exactly would take a large turn for a
    small gain (cmu_walk's first frame: 98° where the next frame takes 17°): the small turn
    wins. Where the file's pose is the body's own (`.bap -> .bvh -> .bap`), psi = 0 costs 0."""
    a, b, c = (np.asarray(v)[:, None] for v in sweep)
    big_a, big_b, twist, s = wanted
    twist = np.asarray(twist)[:, None]
    # x - w = c + p cos psi + q sin psi (the angle sums expanded), x = c + a cos + b sin
    p = a - (big_a * np.cos(twist) + big_b * np.sin(twist))
    q = b - s * (big_b * np.cos(twist) - big_a * np.sin(twist))
    scale = 1.0 / max(reach, 1e-6) ** 2

    def cost(psi: np.ndarray) -> np.ndarray:
        cos, sin = np.cos(psi), np.sin(psi)
        beyond = np.maximum(np.abs(c + a * cos + b * sin) - reach, 0.0)
        return TURN_COST * psi**2 + scale * ((c + p * cos + q * sin) ** 2 + 1e4 * beyond**2)

    frames = np.arange(len(twist))
    best = _COARSE[np.argmin(cost(_COARSE[None, :]), axis=1)]
    step = _COARSE[1] - _COARSE[0]
    for _ in range(4):  # 2° -> 0.1° -> 0.005° -> 0.00025° -> 1.25e-5°
        grid = best[:, None] + step * _FINE
        best = grid[frames, np.argmin(cost(grid), axis=1)]
        step *= _FINE[1] - _FINE[0]
    return best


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
