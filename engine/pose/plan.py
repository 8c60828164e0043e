"""Which joints a batch of characters computes, in what order, and how the others follow.

A joint whose local rotation is the identity at every frame (no BAP of the clip turns it, no
rest offset) has L = I, so its world transform is its parent's, exactly: W_j = W_p · I. A
`PosePlan` therefore computes only the *turning* joints and the roots (which carry the root
translation and the placement), each under its nearest computed ancestor, and copies the rest.
Applause turns 34 of the avatar's 89 joints: 35 computed rows in 8 levels instead of 27.

The computed joints are stored in level order (rows 0..M-1: roots first, then each level
after the one above it), so a level is a contiguous run of rows and its parents lie in
earlier rows. Where a level's parents are themselves one contiguous run in order (a chain:
the spine, an arm), the parents are a slice, read without copying.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from snhc.engine.pose.graph import JointGraph


@dataclass(frozen=True)
class Level:
    """Rows start..stop of one depth level and the rows of their parents."""

    start: int
    stop: int
    parents: slice | np.ndarray  # a slice where the parent rows are one run in order


class PosePlan:
    """The computed joints of one graph for a set of turning joints (see the module doc).

    joints (M,): graph indices of the computed joints, row order (roots first).
    levels: the non-root levels in order; roots: rows 0..roots-1.
    rows (J,): for every graph joint, the row whose transform it has (its own, or its nearest
        computed ancestor's).
    centers (3, M, 1): the computed joints' centres, components first.
    """

    def __init__(self, graph: JointGraph, turning: np.ndarray) -> None:
        count = len(graph.names)
        turning = np.asarray(turning, dtype=bool)
        if turning.shape != (count,):
            raise ValueError(f"turning has shape {turning.shape}, graph {count} joints")
        computed = turning.copy()
        computed[graph.roots] = True
        # anchor: the nearest computed joint at or above each joint; depth: in the computed tree
        anchor = np.arange(count)
        depth = np.zeros(count, dtype=np.intp)
        for level in graph.levels[1:]:
            up = anchor[graph.parents[level]]
            anchor[level] = np.where(computed[level], level, up)
            depth[level] = depth[up] + computed[level]
        joints = np.flatnonzero(computed)
        # level order; within a level by the parent's row, so that chains line up as slices
        row_of = np.full(count, -1)
        ordered: list[np.ndarray] = []
        for d in range(int(depth[joints].max()) + 1):
            here = joints[depth[joints] == d]
            if d > 0:
                parent_rows = row_of[anchor[graph.parents[here]]]
                here = here[np.argsort(parent_rows, kind="stable")]
            row_of[here] = np.arange(len(here)) + sum(len(o) for o in ordered)
            ordered.append(here)
        self.graph_size = count
        self.joints = np.concatenate(ordered)
        self.roots = len(ordered[0])
        self.rows = row_of[anchor]
        self.centers = np.ascontiguousarray(graph.centers[self.joints].T)[:, :, None]
        levels, start = [], self.roots
        for here in ordered[1:]:
            stop = start + len(here)
            parents = row_of[anchor[graph.parents[here]]]
            run = bool(np.all(np.diff(parents) == 1))
            levels.append(Level(start, stop, slice(int(parents[0]), int(parents[-1]) + 1)
                                if run else parents))
            start = stop
        self.levels = tuple(levels)

    @property
    def size(self) -> int:
        """M, the number of computed joints."""
        return len(self.joints)
