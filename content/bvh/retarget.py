"""Retarget a BVH motion onto a body's H-Anim skeleton as BAPs (docs/interchange.md, "BVH in").

Per frame, down the body's tree (all frames at once, one joint at a time):

1. Each body joint that a BVH joint maps to (`names`) gets a target world rotation: the BVH
   joint's world rotation times a rest correction C, the smallest rotation taking the body's
   rest bone (its centre to the next mapped joint's) onto the BVH's rest bone. That takes the
   rest poses into account (T-pose arms against H-Anim's arms down) and keeps the BVH's twist.
   A last swing makes the bone point exactly where the BVH bone points in that frame. The root
   is a frame, not a bone: it takes the BVH root's rotation as it is (both stand upright facing
   +Z once the file's facing is aligned), so the pelvis does not tilt by the two skeletons'
   different spine offsets. A joint with no mapped child keeps its mapped parent's C.
2. The local rotation (parent's solved world⁻¹ · target) is decomposed into the joint's own BAPs
   in the player's rotation order (`JointGraph.order`, R = Rz·Rx·Ry): three channels by Euler
   angles; two (elbow, knee, ankle, clavicles) so that the bone still points exactly where the
   target points (`rotations.two_axis`); one by its angle. A hinge (elbow, knee: flexion and
   twisting only) can bend in one plane, so the joint above it first turns about its own bone to
   put the next bone's direction in that plane.
3. Unmapped body joints stay at rest: the bone between two mapped joints is rigid.

The root translation is metres on the body: BVH units x (body leg length / BVH leg length),
horizontal motion from the first frame's place, vertical above the lowest point the motion
reaches (the floor); a file with H-Anim names (snhc's own export) keeps the root's place as it
is. Intermediate joints, fingers and toes the file does not map are reported.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from snhc.content.bap import BAPS, NUM_BAPS, BapClip
from snhc.content.bvh import rotations as rot
from snhc.content.bvh.names import NECK, SPINE, map_names
from snhc.content.bvh.reader import Bvh, read_bvh
from snhc.content.errors import ConfigError, SnhcError
from snhc.content.model import Body
from snhc.engine.pose import quat
from snhc.engine.pose.graph import JointGraph
from snhc.engine.pose.skeleton import CHAIN_OF, CHAINS, ROOT

_CERVICAL = CHAINS["spine"][0][-8:-1]  # vc7 ... vc1
_TORSO = CHAINS["spine"][0][:-8]  # vl5 ... vt1
_TRANSLATION = (181, 182, 183)
# joints taken as frames: both skeletons rest upright facing +Z, and the face must look where
# the file's head looks
_FRAMES = ("HumanoidRoot", "sacroiliac", "skullbase")


@dataclass
class Retargeted:
    """The result: the clip, and what was mapped (BVH name -> body joint) and left out."""

    clip: BapClip
    family: str
    mapped: dict[str, str]
    left_out: list[str] = field(default_factory=list)

    def report(self) -> str:
        pairs = ", ".join(f"{b}->{h}" for b, h in self.mapped.items())
        text = f"{self.family} names: {len(self.mapped)} joints mapped ({pairs})"
        if self.left_out:
            text += f"; left out {len(self.left_out)}: {', '.join(self.left_out)}"
        return text


def import_bvh(path: str | Path, body: Body | str | Path | None = None,
               fps: float | None = None) -> BapClip:
    """A .bvh file retargeted onto `body` (default: the built-in avatar) as a BapClip at the
    file's frame rate, or resampled to `fps` (slerp). The mapping report is in clip.warnings."""
    if not isinstance(body, Body):
        from snhc.content.load import load_body

        body, _ = load_body(body)
    result = retarget(read_bvh(path), body, fps)
    result.clip.warnings.append(result.report())
    return result.clip


def retarget(bvh: Bvh, body: Body, fps: float | None = None) -> Retargeted:
    """Retarget a parsed BVH onto a body (see the module docstring)."""
    graph = JointGraph.from_body(body)
    local, trans, rate = _motion(bvh, fps)
    world_rot, world_pos = bvh.forward_kinematics(local, trans)
    names = map_names(bvh.names)
    align = _facing(bvh, names.roles)
    world_rot = align @ world_rot @ align.T  # the file's frame -> the body frame
    world_pos = world_pos @ align.T
    rest = bvh.rest_positions() @ align.T
    assign, left_out = _assign(names.roles, rest, graph, bvh.names)
    if not assign:
        raise SnhcError(f"{bvh.source}: no joint name is one snhc knows "
                        f"(CMU/Daz, Biovision, Mixamo or H-Anim); nothing to import")
    solver = _Solver(graph, assign, world_rot, world_pos, rest)
    values = solver.solve()
    values[:, np.array(_TRANSLATION) - 1] = _translation(
        bvh, body, graph, assign, world_rot, world_pos, rest, align, names.family == "H-Anim")
    written = np.zeros(NUM_BAPS, dtype=bool)
    written[np.array(solver.written, dtype=np.intp) - 1] = True
    written[np.array(_TRANSLATION) - 1] = True
    frames = len(values)
    clip = BapClip("3.1", Path(bvh.source).stem or "bvh", rate, values,
                   np.broadcast_to(written, (frames, NUM_BAPS)).copy(), np.arange(frames),
                   186, source=bvh.source, warnings=list(bvh.warnings))
    mapped = {bvh.names[b]: graph.names[j] for j, b in sorted(assign.items(), key=lambda x: x[1])}
    return Retargeted(clip, names.family, mapped, names.left_out + left_out)


# -- timing ------------------------------------------------------------------------------------
def _motion(bvh: Bvh, fps: float | None) -> tuple[np.ndarray, np.ndarray, float]:
    """Local rotations and translations at the file's rate or resampled to fps (slerp, lerp)."""
    local, trans = bvh.local_rotations(), bvh.local_translations()
    if fps is None:
        return local, trans, bvh.fps
    if not (np.isfinite(fps) and 0 < fps <= 1000):
        raise ConfigError(f"frame rate {fps} is not in 0..1000")
    duration = (bvh.num_frames - 1) / bvh.fps
    position = np.arange(int(np.floor(duration * fps + 1e-9)) + 1) / fps * bvh.fps
    i0 = np.minimum(np.floor(position).astype(np.intp), max(bvh.num_frames - 2, 0))
    i1 = np.minimum(i0 + 1, bvh.num_frames - 1)
    alpha = (position - i0)[:, None]
    q = rot.to_quaternion(local)
    local = quat.to_matrix(quat.slerp(q[i0], q[i1], alpha))
    trans = (1 - alpha[..., None]) * trans[i0] + alpha[..., None] * trans[i1]
    return local, trans, float(fps)


# -- which BVH joint drives which body joint ----------------------------------------------------
def _facing(bvh: Bvh, roles: dict[int, str]) -> np.ndarray:
    """The rotation (a multiple of 90° about the axes) taking the file's rest frame to the
    body frame: up = root to neck/head, left = right to left hip or shoulder."""
    rest = bvh.rest_positions()
    by_role = {r: b for b, r in roles.items()}
    top = by_role.get("skullbase", by_role.get(NECK))
    up = rest[top] - rest[0] if top is not None else np.array([0.0, 1.0, 0.0])
    left = np.array([1.0, 0.0, 0.0])
    for joint in ("hip", "shoulder", "knee", "elbow"):
        if f"l_{joint}" in by_role and f"r_{joint}" in by_role:
            left = rest[by_role[f"l_{joint}"]] - rest[by_role[f"r_{joint}"]]
            break
    up = rot.unit(up)
    left = rot.unit(left - up * (left @ up))
    src = np.stack([left, up, np.cross(left, up)])  # rows: the file's left, up, forward
    snapped = np.zeros((3, 3))
    for row in range(3):
        snapped[row, np.argmax(np.abs(src[row]))] = np.sign(src[row][np.argmax(np.abs(src[row]))])
    if abs(np.linalg.det(snapped) - 1.0) > 1e-9 or np.abs(snapped.sum(axis=0)).max() > 1:
        snapped = src
    return snapped  # rows map the file's axes onto body X (left), Y (up), Z (forward)


def _assign(roles: dict[int, str], rest: np.ndarray, graph: JointGraph,
            names: list[str]) -> tuple[dict[int, int], list[str]]:
    """Body joint index -> BVH joint index; BVH names whose H-Anim joint the body lacks."""
    present = {n: i for i, n in enumerate(graph.names)}
    assign: dict[int, int] = {}
    left_out: list[str] = []
    neck = next((present[n] for n in _CERVICAL if n in present), None)
    spine = sorted(b for b, r in roles.items() if r == SPINE)
    for b, role in sorted(roles.items()):
        if role == SPINE:
            continue
        target = neck if role == NECK else present.get(role)
        if target is None or target in assign:
            left_out.append(names[b])
        else:
            assign[target] = b
    left_out += _assign_spine(spine, assign, rest, graph, names)
    return assign, left_out


def _assign_spine(spine: list[int], assign: dict[int, int], rest: np.ndarray,
                  graph: JointGraph, names: list[str]) -> list[str]:
    """Torso BVH joints -> the body's torso joints at the nearest relative height between the
    root and the neck, in order, each used once. Returns the BVH names left without one."""
    candidates = [graph.index(n) for n in _TORSO if n in graph.names]
    by_joint = {graph.names[j]: b for j, b in assign.items()}
    root_b = by_joint.get(ROOT, 0)
    top_name = next((n for n in (*_CERVICAL, "skullbase") if n in by_joint), None)
    if not candidates or top_name is None or ROOT not in graph.names:
        return [names[b] for b in spine]
    top_b, top_j = by_joint[top_name], graph.index(top_name)
    root_j = graph.index(ROOT)

    def fraction(y: float, y0: float, y1: float) -> float:
        return (y - y0) / (y1 - y0) if y1 != y0 else 0.0

    body_h = [fraction(graph.centers[j, 1], graph.centers[root_j, 1], graph.centers[top_j, 1])
              for j in candidates]
    left_out = []
    start = 0
    for b in spine:
        h = fraction(rest[b, 1], rest[root_b, 1], rest[top_b, 1])
        if start >= len(candidates):
            left_out.append(names[b])
            continue
        k = start + int(np.argmin([abs(body_h[i] - h) for i in range(start, len(candidates))]))
        assign[candidates[k]] = b
        start = k + 1
    return left_out


def _translation(bvh: Bvh, body: Body, graph: JointGraph, assign: dict[int, int],
                 world_rot: np.ndarray, world_pos: np.ndarray, rest: np.ndarray,
                 align: np.ndarray, absolute: bool) -> np.ndarray:
    """(F, 3) BAPs 181-183 in mm: the root's path scaled by the leg-length ratio. `absolute`
    (a file in the body's own frame, as `snhc export` writes them): the root's place as it is."""
    root_j = int(graph.roots[0])
    root_b = assign.get(root_j, 0)
    ankles = [j for j in assign if graph.names[j] in ("l_ankle", "r_ankle")]
    body_leg = graph.centers[root_j, 1] - np.mean([graph.centers[j, 1] for j in ankles]) \
        if ankles else np.ptp(graph.centers[:, 1])
    bvh_leg = rest[root_b, 1] - np.mean([rest[assign[j], 1] for j in ankles]) \
        if ankles else np.ptp(rest[:, 1])
    scale = body_leg / bvh_leg if bvh_leg > 0 else 1.0  # BVH units -> model units
    path = world_pos[:, root_b] * scale
    if absolute:
        t = path - graph.centers[root_j]
    else:
        lowest = world_pos[..., 1].min()
        for b, joint in enumerate(bvh.joints):  # End Sites: the toes too; the floor is under
            if joint.end is not None:
                tip = world_pos[:, b] + world_rot[:, b] @ (align @ joint.end)
                lowest = min(lowest, tip[:, 1].min())
        floor = min((float(s.positions[:, 1].min()) for s in body.segments if len(s.positions)),
                    default=float(graph.centers[:, 1].min()))
        t = path - path[0]
        t[:, 1] = path[:, 1] - scale * lowest - (graph.centers[root_j, 1] - floor)
    mm = t * graph.metres_per_unit * 1e3
    axes = np.array([BAPS[n - 1].axis for n in _TRANSLATION])  # rows: +Y, +X, +Z
    return np.rint(mm @ axes.T).astype(np.int64)


# -- the solver ---------------------------------------------------------------------------------
class _Solver:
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
        torso = [j for j in self.assign if names[j] in _TORSO]
        top = [j for j in self.assign if names[j] in (*_CERVICAL, "skullbase")]
        if not torso or not top:
            return np.eye(3)
        low = min(torso, key=lambda j: _TORSO.index(names[j]))
        high = min(top, key=lambda j: (*_CERVICAL, "skullbase").index(names[j]))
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
        if parent is None or name in _FRAMES:
            self.correction[j] = np.eye(3)  # a frame, taken as it is
            return self.world_rot[:, b]
        if name in _TORSO:  # the torso turns as one: a bent bone would tilt the chest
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
        for _ in range(3):  # the child's own twist moves its reach a little: settle it
            twist = rot.twist_angle(np.swapaxes(goal, -1, -2) @ goal_k, np.eye(3)[inner])
            wanted = (rot.axis_angle(np.eye(3)[inner], twist) @ hk) @ e1
            u = np.einsum("fji,fj->fi", goal, t)  # child's target in j's frame
            along = u @ h
            a_ = u @ e1 - h[outer] * along
            b_ = np.cross(h, u) @ e1
            c_ = h[outer] * along
            radius = np.hypot(a_, b_)
            ratio = np.clip((wanted - c_) / np.maximum(radius, 1e-12), -1.0, 1.0)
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
