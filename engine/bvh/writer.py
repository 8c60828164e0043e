"""`write_bvh(clip, body, out)`: a clip as a BVH file on the body's own skeleton.

The hierarchy is the body's joint tree with H-Anim names; each OFFSET is the joint centre minus
its parent's, in metres (model units × `Body.metres_per_unit`); H-Anim rest frames are parallel
to the body frame, so the rest pose is the BVH's zero pose, +Y up, facing +Z. Every joint has
three rotation channels listed in the player's rotation order (`JointGraph.order`, "zxy":
`Zrotation Xrotation Yrotation`, R = Rz·Rx·Ry, as BVH composes its channels), so a joint driven
by its own BAPs (at most one per axis) gets each BAP's angle back exactly: value × 1e-5 rad in
degrees, negated where the BAP's axis is negative. A joint that also carries folded BAPs (a
body that lacks the joints they belong to, docs/pose.md) has its composed local rotation split
into the same three angles, kept continuous over the frames. The root also has
`Xposition Yposition Zposition`: its centre plus the BAP translation (181-183), with ROOT OFFSET
0 0 0 so readers that add the offset and readers that ignore it agree. Frame Time = 1 / fps.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from pathlib import Path
from typing import IO

import numpy as np

from snhc.content.bap import BAPS, UNIT_SI, BapClip
from snhc.content.errors import OutputError, SnhcError
from snhc.content.model import Body
from snhc.engine.bvh import rotations as rot
from snhc.engine.pose import JointGraph, pose_from_values
from snhc.engine.pose.graph import IDENTITY_SLOT
from snhc.engine.pose.quat import to_matrix

CHUNK = 1024  # frames per block: bounds memory on long clips and paces the progress bar


def write_bvh(clip: BapClip, body: Body, out: str | Path,
              progress: Callable[[int], None] | None = None) -> Path:
    """Write the clip on the body to `out` (.bvh: another suffix is refused before the work);
    `progress(n)` after each block of frames."""
    if Path(out).suffix.lower() != ".bvh":
        raise OutputError(f"{out}: a BVH file ends with .bvh (glTF is export_gltf's)")
    where = clip.source or clip.name or "clip"
    if clip.num_frames == 0:
        raise SnhcError(f"{where}: the animation has no frames")
    if not clip.fps > 0:
        raise SnhcError(f"{where}: frame rate {clip.fps} is not positive")
    graph = JointGraph.from_body(body)
    if len(graph.roots) != 1:
        names = ", ".join(graph.names[int(r)] for r in graph.roots)
        raise SnhcError(f"body {body.name!r} has {len(graph.roots)} root joints ({names}); "
                        "a BVH file has one")
    path = Path(out)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        with path.open("w", encoding="ascii", newline="\n") as stream:
            stream.write(hierarchy(body, graph))
            stream.write(f"MOTION\nFrames: {clip.num_frames}\n"
                         f"Frame Time: {1.0 / clip.fps:.8f}\n")
            for block in motion(clip, graph, body.metres_per_unit):
                _write_rows(stream, block)
                if progress is not None:
                    progress(len(block))
    except OSError as exc:
        raise OutputError(f"{path}: cannot write: {exc.strerror or exc}") from None
    return path


def channel_names(order: str) -> list[str]:
    """'zxy' -> ['Zrotation', 'Xrotation', 'Yrotation']."""
    return [f"{axis.upper()}rotation" for axis in order]


def hierarchy(body: Body, graph: JointGraph) -> str:
    """The HIERARCHY section: joints depth-first in body order, End Sites on the leaves."""
    scale = body.metres_per_unit
    centers = graph.centers
    rotations = " ".join(channel_names(graph.order))
    children: dict[int, list[int]] = {}
    for j, parent in enumerate(graph.parents):
        children.setdefault(int(parent), []).append(j)
    lines = ["HIERARCHY"]

    def joint(j: int, depth: int) -> None:
        pad = "  " * depth
        parent = int(graph.parents[j])
        if parent < 0:
            lines.append(f"{pad}ROOT {graph.names[j]}")
            offset = np.zeros(3)
            channels = f"CHANNELS 6 Xposition Yposition Zposition {rotations}"
        else:
            lines.append(f"{pad}JOINT {graph.names[j]}")
            offset = (centers[j] - centers[parent]) * scale
            channels = f"CHANNELS 3 {rotations}"
        lines.extend([f"{pad}{{", f"{pad}  OFFSET {_vec(offset)}", f"{pad}  {channels}"])
        for child in children.get(j, []):
            joint(child, depth + 1)
        if j not in children:
            lines.extend([f"{pad}  End Site", f"{pad}  {{",
                          f"{pad}    OFFSET {_vec(end_site(body, j) * scale)}", f"{pad}  }}"])
        lines.append(f"{pad}}}")

    joint(int(graph.roots[0]), 0)
    return "\n".join(lines) + "\n"


def end_site(body: Body, j: int) -> np.ndarray:
    """Where a leaf's bone ends (model units, from its centre): the centroid of the rigid geometry
    on that joint, else the parent bone carried on by half its length, else 10 cm up."""
    center = body.joints[j].center
    points = [s.positions for s in body.segments if s.joint == j and s.skin_joints is None
              and len(s.positions)]
    if points:
        tip = np.concatenate(points).astype(np.float64).mean(axis=0) - center
        if np.linalg.norm(tip) > 1e-9:
            return tip
    parent = body.joints[j].parent
    if parent >= 0:
        bone = center - body.joints[parent].center
        if np.linalg.norm(bone) > 1e-9:
            return bone * 0.5
    return np.array([0.0, 0.1 / body.metres_per_unit, 0.0])


def _vec(v: np.ndarray) -> str:
    return " ".join(f"{float(x):.6f}" for x in v)


def motion(clip: BapClip, graph: JointGraph, scale: float) -> Iterator[np.ndarray]:
    """Blocks of MOTION rows (n, 3 + 3J): root position (metres), then each joint's angles in
    degrees, joints in HIERARCHY order."""
    order = depth_first(graph)
    direct = direct_angles(clip, graph)
    composed = [j for j in range(len(graph.names)) if j not in direct]  # split into angles
    previous: np.ndarray | None = None
    root = int(graph.roots[0])
    for start in range(0, clip.num_frames, CHUNK):
        si = clip.values[start:start + CHUNK] * UNIT_SI
        angles = np.zeros((len(si), len(graph.names), 3))
        if composed:
            rotations = pose_from_values(graph, si).rotations[:, composed]
            split = np.degrees(euler(rotations, graph.order))  # (n, len(composed), 3)
            if previous is not None:  # unwrap across the block boundary too
                split = np.unwrap(np.concatenate([previous[None], split]), axis=0,
                                  period=360.0)[1:]
            else:
                split = np.unwrap(split, axis=0, period=360.0)
            previous = split[-1]
            angles[:, composed] = split
        padded = np.pad(si, ((0, 0), (0, 1)))  # column IDENTITY_SLOT: an axis no BAP sets
        for j, (columns, signs) in direct.items():
            angles[:, j] = np.degrees(padded[:, columns] * signs)
        translation = si[:, graph.translation_index] @ graph.translation_axes  # model units
        position = (graph.centers[root] + translation) * scale
        yield np.concatenate([position, angles[:, order].reshape(len(si), -1)], axis=1)


def depth_first(graph: JointGraph) -> list[int]:
    """Joint indices in the order the HIERARCHY lists them."""
    children: dict[int, list[int]] = {}
    for j, parent in enumerate(graph.parents):
        children.setdefault(int(parent), []).append(j)
    out: list[int] = []
    stack = [int(graph.roots[0])]
    while stack:
        j = stack.pop()
        out.append(j)
        stack.extend(reversed(children.get(j, [])))
    return out


def direct_angles(clip: BapClip, graph: JointGraph) -> dict[int, tuple[np.ndarray, np.ndarray]]:
    """Joints whose rotation is exactly Euler angles of single BAPs: the BAPs the clip moves on
    them lie on distinct axes, composed in the channel order. {joint: (bap index per channel,
    sign per channel)}, index IDENTITY_SLOT (an all-zero column) for an axis no BAP sets."""
    moving = np.append(clip.values.any(axis=0), False)
    out: dict[int, tuple[np.ndarray, np.ndarray]] = {}
    for j, row in enumerate(graph.slots):
        used = [int(b) for b in row if moving[b]]
        axes = [int(np.argmax(np.abs(BAPS[b].axis))) for b in used]
        positions = [graph.order.index("xyz"[a]) for a in axes]
        if positions != sorted(set(positions)):
            continue  # two BAPs on one axis, or out of order: split the composed rotation
        columns = np.full(3, IDENTITY_SLOT)
        signs = np.ones(3)
        for b, a, p in zip(used, axes, positions, strict=True):
            columns[p], signs[p] = b, np.sign(BAPS[b].axis[a])
        out[j] = (columns, signs)
    return out


def euler(rotations: np.ndarray, order: str) -> np.ndarray:
    """(..., 4) w-first quaternions -> (..., 3) radians (a, b, c) with R = Ra(a)·Rb(b)·Rc(c) for
    the axes of `order`; b is in [-90°, 90°]."""
    return rot.euler(to_matrix(rotations), order)


def _write_rows(stream: IO[str], rows: np.ndarray) -> None:
    """One line per frame: a single %-format over the whole block (np.savetxt formats row by
    row in Python, 2.5x slower on 89 joints)."""
    line = " ".join(["%.6f"] * rows.shape[1]) + "\n"
    stream.write((line * len(rows)) % tuple(rows.ravel().tolist()))
