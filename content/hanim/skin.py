"""The X3D / HAnim 2001 seamless skin: `skinCoord` and `skin` on the Humanoid,
`skinCoordIndex` and `skinCoordWeight` on the joints → skinned segments."""

from __future__ import annotations

import numpy as np

from snhc.content.errors import ParseError
from snhc.content.hanim.nodes import get
from snhc.content.hanim.segments import to_segment
from snhc.content.hanim.walk import SegmentRec, Walker
from snhc.content.model import Segment
from snhc.content.vrml.scene import Node

MAX_INFLUENCES = 4
MAX_SKIN_CELLS = 100_000_000  # skin points x joints (BoxMan: 224 x 17)
_SKIN_BLOCK = 1 << 22  # table cells per block of rows


def skin_weights(walker: Walker, coord: Node, num_points: int) -> tuple[np.ndarray, ...]:
    """Per skin point, the MAX_INFLUENCES strongest (joint, weight) pairs, normalised."""
    njoints = max(len(walker.joints), 1)
    if num_points * njoints > MAX_SKIN_CELLS:
        raise ParseError(f"skin of {num_points:,} points and {njoints:,} joints is too large "
                         f"(over {MAX_SKIN_CELLS:,} point-joint pairs)", *coord.loc)
    points, joints, values = [np.zeros(0, np.int64)], [np.zeros(0, np.int64)], [np.zeros(0)]
    for j, rec in enumerate(walker.joints):
        index = np.asarray(get(rec.node, "skinCoordIndex", []), np.int64).reshape(-1)
        weight = np.asarray(get(rec.node, "skinCoordWeight", []), float).reshape(-1)
        if len(index) == 0:
            continue
        if len(weight) == 1:
            weight = np.full(len(index), weight[0])
        elif len(weight) != len(index):
            walker.warn("hanim/skin-weights", f"joint {rec.name}: skinCoordWeight length mismatch")
            weight = np.resize(weight, len(index)) if len(weight) else np.ones(len(index))
        ok = (index >= 0) & (index < num_points)
        points.append(index[ok])
        joints.append(np.full(int(ok.sum()), j))
        values.append(weight[ok])
    point, joint, value = np.concatenate(points), np.concatenate(joints), np.concatenate(values)
    order = np.argsort(point, kind="stable")
    point, joint, value = point[order], joint[order], value[order]
    k = min(MAX_INFLUENCES, njoints)
    top, w = np.zeros((num_points, k), np.int64), np.zeros((num_points, k))
    # The (point x joint) table in blocks of rows: memory stays bounded for a large skin.
    rows = max(1, _SKIN_BLOCK // njoints)
    for lo in range(0, num_points, rows):
        hi = min(num_points, lo + rows)
        a, b = np.searchsorted(point, [lo, hi])
        block = np.zeros((hi - lo, njoints))
        np.add.at(block, (point[a:b] - lo, joint[a:b]), value[a:b])
        top[lo:hi] = np.argsort(-block, axis=1, kind="stable")[:, :k]
        w[lo:hi] = np.take_along_axis(block, top[lo:hi], axis=1)
    total = w.sum(axis=1, keepdims=True)
    unbound = total[:, 0] <= 0
    if unbound.any():
        walker.warn("hanim/skin-unbound",
                    f"{int(unbound.sum())} skin point(s) have no joint; bound to root")
        top[unbound] = 0
        w[unbound] = 0
        w[unbound, 0] = 1.0
        total[unbound] = 1.0
    w = w / total
    pad = MAX_INFLUENCES - k
    return np.pad(top, ((0, 0), (0, pad))), np.pad(w, ((0, 0), (0, pad)))


def skin_segments(walker: Walker, humanoid: Node, m: np.ndarray) -> list[Segment]:
    """The humanoid's skin shapes as skinned segments (none when it has no skin)."""
    coord = get(humanoid, "skinCoord", None)
    skin = get(humanoid, "skin", []) or []
    if coord is None or not skin:
        return []
    points = get(coord, "point", None)
    if points is None or len(points) == 0:
        return []
    rec = SegmentRec("skin", 0)
    before = len(walker.segments)
    for node in skin:
        walker.visit(node, m, 0, rec)
    del walker.segments[before:]
    joints_of, weights_of = skin_weights(walker, coord, len(points))
    out = []
    for k, piece in enumerate(rec.pieces):
        mesh = piece.mesh
        if piece.skin_coord is not coord:
            walker.warn("hanim/skin-rigid",
                        "a skin shape does not use skinCoord; bound rigidly to root")
            out.append(to_segment(f"skin{k}", 0, piece.material, mesh))
            continue
        sj, sw = joints_of[mesh.source], weights_of[mesh.source]
        dominant = int(np.bincount(sj[:, 0], minlength=1).argmax())
        out.append(to_segment(f"skin{k}", dominant, piece.material, mesh, sj, sw))
    return out
