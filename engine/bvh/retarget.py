"""Retarget a BVH motion onto a body's H-Anim skeleton as BAPs (docs/interchange.md, "BVH in").

`retarget` reads the names (`names`), aligns the file's facing with the body frame (a file
with H-Anim names: fitted onto the body's own joint centres), assigns BVH joints to the body's
joints (torso joints by relative height), runs the file's FK (at its rate or resampled) a block
of frames at a time, lets `solver` turn each frame into BAPs so that every mapped bone points
where the file's bone points, and adds the root translation: BVH units x (body leg length /
BVH leg length), horizontal motion from the first frame's place, vertical above the lowest
point the motion reaches (the floor); a file with H-Anim names (snhc's own export) keeps the
root's place as it is. BVH joints with no H-Anim meaning, or whose joint the body lacks, are
reported as left out.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from snhc.content.bap import BAPS, NUM_BAPS, BapClip, sequence_name
from snhc.content.diagnostics import Diagnostic
from snhc.content.errors import ConfigError, SnhcError
from snhc.content.load import LoadedBody, load_body
from snhc.content.model import Body
from snhc.engine.bvh import rotations as rot
from snhc.engine.bvh.names import NECK, SPINE, NameMap, map_names
from snhc.engine.bvh.reader import Bvh, read_bvh
from snhc.engine.bvh.solver import CERVICAL, TORSO, Solver
from snhc.engine.pose import quat
from snhc.engine.pose.graph import JointGraph
from snhc.engine.pose.skeleton import ROOT

_TRANSLATION = (181, 182, 183)
CHUNK = 2048  # frames solved at once at most: bounds memory on long takes, paces the progress
BLOCK_BYTES = 192 << 20  # the working memory of one block (`block_frames`)
# float64s a frame of a block holds per joint (measured: cmu_walk on the avatar peaks at about
# this much over the clip and the file)
_PER_BVH_JOINT = 9 * 4 + 3 * 4
_PER_BODY_JOINT = 9 * 8
MAX_FRAMES = 250_000  # frames an import makes (the clip holds 2.7 KB a frame)
MAX_JOINT_FRAMES = 10_000_000  # frames x file joints an import solves: its time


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

    def note(self) -> Diagnostic:
        """The report as the clip's "bvh/mapping" note."""
        return Diagnostic("bvh/mapping", self.report(), self.clip.source, severity="note")


def import_bvh(path: str | Path, body: Body | str | Path | None = None,
               fps: float | None = None,
               progress: Callable[[int], None] | None = None) -> BapClip:
    """A .bvh file retargeted onto `body` (default: the built-in avatar; a spec is loaded with
    `load_body`) as a BapClip at the file's frame rate, or resampled to `fps` (slerp).
    clip.diagnostics holds the file's warnings, the body's when it was loaded here, and last
    the "bvh/mapping" note (what was mapped, what left out); `progress(n)` is called after
    each block of n frames."""
    loaded = body if isinstance(body, Body) else load_body(body)
    result = retarget(read_bvh(path), loaded, fps, progress=progress)
    if isinstance(loaded, LoadedBody) and loaded is not body:  # loaded here: say what it said
        result.clip.diagnostics[:0] = loaded.diagnostics
    result.clip.diagnostics.append(result.note())
    return result.clip


def retarget(bvh: Bvh, body: Body, fps: float | None = None,
             progress: Callable[[int], None] | None = None, *,
             families: dict[str, dict[str, str]] | None = None,
             floor: float | None = None) -> Retargeted:
    """Retarget a parsed BVH onto a body (see the module docstring), a block of frames at a
    time (`block_frames`): memory stays bounded however long the take or large the skeleton.
    `families` limits the naming families tried (a VRM Animation's names are VRM's); `floor`
    is the file's floor height where the format defines one (VRM's y = 0), instead of the
    lowest point the motion reaches."""
    graph = JointGraph.from_body(body)
    rate, sampling = _timing(bvh, fps)
    frames = bvh.num_frames if sampling is None else len(sampling)
    names = map_names(bvh.names, families)
    align = _facing(bvh, names, graph)  # the file's frame -> the body frame
    rest = bvh.rest_positions() @ align.T
    assign, left_out = _assign(names.roles, rest, graph, bvh.names)
    if not assign:
        raise SnhcError(f"{bvh.source}: no joint name is one snhc knows "
                        f"(CMU/Daz, Biovision, Mixamo or H-Anim); nothing to import")
    root_b = assign.get(int(graph.roots[0]), 0)
    values = np.zeros((frames, NUM_BAPS), dtype=np.int64)
    path = np.empty((frames, 3))  # the root's, body frame, file units
    lowest = np.inf
    written: list[int] = []
    step = block_frames(len(bvh.joints), len(graph.names))
    for start in range(0, frames, step):
        part = slice(start, min(start + step, frames))
        local, trans = _block(bvh, part, sampling)
        world_rot, world_pos = bvh.forward_kinematics(local, trans)
        del local, trans
        if not np.array_equal(align, np.eye(3)):
            world_rot, world_pos = rot.turned(align, world_rot), world_pos @ align.T
        solver = Solver(graph, assign, world_rot, world_pos, rest)
        values[part] = solver.solve()
        written = solver.written
        path[part] = world_pos[:, root_b]
        lowest = min(lowest, _lowest(bvh, world_rot, world_pos, align)) if floor is None \
            else floor
        if progress is not None:
            progress(part.stop - part.start)
    values[:, np.array(_TRANSLATION) - 1] = _translation(
        body, graph, assign, path, lowest, rest, names.family == "H-Anim")
    mask = np.zeros(NUM_BAPS, dtype=bool)
    mask[np.array(written + list(_TRANSLATION), dtype=np.intp) - 1] = True
    clip = BapClip("3.1", sequence_name(Path(bvh.source).stem), rate, values,
                   np.broadcast_to(mask, (frames, NUM_BAPS)).copy(), np.arange(frames),
                   186, source=bvh.source, diagnostics=list(bvh.diagnostics))
    mapped = {bvh.names[b]: graph.names[j] for j, b in sorted(assign.items(), key=lambda x: x[1])}
    return Retargeted(clip, names.family, mapped, names.left_out + left_out)


def block_frames(bvh_joints: int, body_joints: int) -> int:
    """Frames solved at once: CHUNK, fewer where a frame's working arrays (the file's local
    and world rotations and positions, the solver's per body joint) would pass BLOCK_BYTES."""
    per_frame = 8 * (bvh_joints * _PER_BVH_JOINT + body_joints * _PER_BODY_JOINT)
    return max(1, min(CHUNK, BLOCK_BYTES // per_frame))


# -- timing ------------------------------------------------------------------------------------
def _timing(bvh: Bvh, fps: float | None) -> tuple[float, np.ndarray | None]:
    """The clip's rate, and where each of its frames falls in the file's (fractional frame
    positions), or None for the file's own frames."""
    if fps is None:
        _check_size(bvh, bvh.num_frames)
        return bvh.fps, None
    if not (np.isfinite(fps) and 0 < fps <= 1000):
        raise ConfigError(f"frame rate {fps} is not in 0..1000")
    duration = (bvh.num_frames - 1) / bvh.fps
    count = _check_size(bvh, int(np.floor(duration * fps + 1e-9)) + 1)
    return float(fps), np.arange(count) / fps * bvh.fps


def _check_size(bvh: Bvh, frames: int) -> int:
    """`frames`, if an import of that many frames stays within the bounds; else one line."""
    if frames > MAX_FRAMES:
        raise SnhcError(f"{bvh.source}: the import makes {frames:,} frames, more than "
                        f"{MAX_FRAMES:,} (MAX_FRAMES); resample to a lower frame rate or split "
                        "the take")
    if frames * len(bvh.joints) > MAX_JOINT_FRAMES:
        raise SnhcError(f"{bvh.source}: {frames:,} frames of {len(bvh.joints):,} joints are "
                        f"more than {MAX_JOINT_FRAMES:,} joint-frames (MAX_JOINT_FRAMES); "
                        "resample to a lower frame rate or split the take")
    return frames


def _block(bvh: Bvh, part: slice, sampling: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
    """Local rotations and translations of the frames `part`: the file's own, or slerped and
    lerped at the sampling positions from the file frames either side of each."""
    if sampling is None:
        frames = np.arange(part.start, part.stop)
        return bvh.local_rotations(frames), bvh.local_translations(frames)
    position = sampling[part]
    i0 = np.minimum(np.floor(position).astype(np.intp), max(bvh.num_frames - 2, 0))
    i1 = np.minimum(i0 + 1, bvh.num_frames - 1)
    used, where = np.unique(np.concatenate([i0, i1]), return_inverse=True)
    w0, w1 = where[:len(i0)], where[len(i0):]
    alpha = (position - i0)[:, None]
    q = quat.from_matrix(bvh.local_rotations(used))
    local = quat.to_matrix(quat.slerp(q[w0], q[w1], alpha))
    trans = bvh.local_translations(used)
    trans = (1 - alpha[..., None]) * trans[w0] + alpha[..., None] * trans[w1]
    return local, trans


# -- which BVH joint drives which body joint ----------------------------------------------------
def _facing(bvh: Bvh, names: NameMap, graph: JointGraph) -> np.ndarray:
    """The rotation (a multiple of 90° about the axes) taking the file's rest frame to the
    body frame. A file with H-Anim names (snhc's own export, or one that went through another
    tool) is the body's own skeleton: its rest joints, fitted onto the body's joint centres of
    the same names. Any other: up = root to neck/head, left = right to left hip or shoulder."""
    rest = bvh.rest_positions()
    if names.family == "H-Anim":
        fitted = _fitted(rest, names.roles, graph)
        if fitted is not None:
            return _snapped(fitted)
    by_role = {r: b for b, r in names.roles.items()}
    top = by_role.get("skullbase", by_role.get(NECK))
    up = rest[top] - rest[0] if top is not None else np.array([0.0, 1.0, 0.0])
    left = np.array([1.0, 0.0, 0.0])
    for joint in ("hip", "shoulder", "knee", "elbow"):
        if f"l_{joint}" in by_role and f"r_{joint}" in by_role:
            left = rest[by_role[f"l_{joint}"]] - rest[by_role[f"r_{joint}"]]
            break
    up = rot.unit(up)
    left = rot.unit(left - up * (left @ up))
    return _snapped(np.stack([left, up, np.cross(left, up)]))  # the file's left, up, forward


def _fitted(rest: np.ndarray, roles: dict[int, str], graph: JointGraph) -> np.ndarray | None:
    """The rotation that best turns the file's rest joints onto the body's centres of the same
    H-Anim names (Kabsch, about their centroids), or None if they do not fix one (fewer than
    three joints in general position). Not up from root to skull base: SphereMan, joe, nana
    and surprise have their skull base centre at the origin, under their feet."""
    pairs = [(b, graph.index(role)) for b, role in roles.items() if role in graph.names]
    if len(pairs) < 3:
        return None
    src = rest[[b for b, _ in pairs]]
    dst = graph.centers[[j for _, j in pairs]]
    u, sizes, vt = np.linalg.svd((src - src.mean(axis=0)).T @ (dst - dst.mean(axis=0)))
    if sizes[1] < 1e-9 * max(sizes[0], 1e-300):  # all on one line: no turn about it is fixed
        return None
    turn = vt.T @ np.diag([1.0, 1.0, np.sign(np.linalg.det(vt.T @ u.T))]) @ u.T
    return turn


def _snapped(turn: np.ndarray) -> np.ndarray:
    """`turn` (rows: the file's axes in body X, Y, Z) to the nearest multiple of 90° about
    the axes, if it is one (else as it is)."""
    snapped = np.zeros((3, 3))
    for row in range(3):
        k = int(np.argmax(np.abs(turn[row])))
        snapped[row, k] = np.sign(turn[row, k])
    if abs(np.linalg.det(snapped) - 1.0) > 1e-9 or np.abs(snapped.sum(axis=0)).max() > 1:
        return turn
    return snapped  # rows map the file's axes onto body X (left), Y (up), Z (forward)


def _assign(roles: dict[int, str], rest: np.ndarray, graph: JointGraph,
            names: list[str]) -> tuple[dict[int, int], list[str]]:
    """Body joint index -> BVH joint index; BVH names whose H-Anim joint the body lacks."""
    present = {n: i for i, n in enumerate(graph.names)}
    assign: dict[int, int] = {}
    left_out: list[str] = []
    neck = next((present[n] for n in CERVICAL if n in present), None)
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
    candidates = [graph.index(n) for n in TORSO if n in graph.names]
    by_joint = {graph.names[j]: b for j, b in assign.items()}
    root_b = by_joint.get(ROOT, 0)
    top_name = next((n for n in (*CERVICAL, "skullbase") if n in by_joint), None)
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


def _lowest(bvh: Bvh, world_rot: np.ndarray, world_pos: np.ndarray, align: np.ndarray) -> float:
    """The lowest height the motion reaches: joints and End Sites (the toes, under the feet)."""
    lowest = float(world_pos[..., 1].min())
    ends = [b for b, joint in enumerate(bvh.joints) if joint.end is not None]
    if ends:
        offsets = np.array([bvh.joints[b].end for b in ends]) @ align.T
        tips = world_pos[:, ends, 1] + np.einsum("fnj,nj->fn", world_rot[:, ends, 1], offsets)
        lowest = min(lowest, float(tips.min()))
    return lowest


def _translation(body: Body, graph: JointGraph, assign: dict[int, int], path: np.ndarray,
                 lowest: float, rest: np.ndarray, absolute: bool) -> np.ndarray:
    """(F, 3) BAPs 181-183 in mm: the root's path scaled by the leg-length ratio, the lowest
    point of the motion on the body's floor. `absolute` (a file in the body's own frame, as
    `snhc export` writes them): the root's place as it is."""
    root_j = int(graph.roots[0])
    root_b = assign.get(root_j, 0)
    ankles = [j for j in assign if graph.names[j] in ("l_ankle", "r_ankle")]
    body_leg = graph.centers[root_j, 1] - np.mean([graph.centers[j, 1] for j in ankles]) \
        if ankles else np.ptp(graph.centers[:, 1])
    bvh_leg = rest[root_b, 1] - np.mean([rest[assign[j], 1] for j in ankles]) \
        if ankles else np.ptp(rest[:, 1])
    scale = body_leg / bvh_leg if bvh_leg > 0 else 1.0  # BVH units -> model units
    path = path * scale
    if absolute:
        t = path - graph.centers[root_j]
    else:
        floor = min((float(s.positions[:, 1].min()) for s in body.segments if len(s.positions)),
                    default=float(graph.centers[:, 1].min()))
        t = path - path[0]
        t[:, 1] = path[:, 1] - scale * lowest - (graph.centers[root_j, 1] - floor)
    mm = t * graph.metres_per_unit * 1e3
    axes = np.array([BAPS[n - 1].axis for n in _TRANSLATION])  # rows: +Y, +X, +Z
    return np.rint(mm @ axes.T).astype(np.int64)
