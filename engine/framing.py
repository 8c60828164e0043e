"""Where the characters reach over a clip: the points a camera keeps in view, lineup spacing.

A camera framed on the rest pose cuts off raised arms, so framing poses every character at
evenly spaced frames and keeps the corners of each joint's box in view. These are the pure
parts; `Engine.view_points` and `Engine.add_lineup` apply them to a scene.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from snhc.content.model import Body
    from snhc.engine.scene import Animation, Placement, Skeleton

VIEW_SAMPLES = 240  # frames of a clip at which `Engine.view_points` poses the characters
MIN_VIEW_SAMPLES = 12
LINEUP_GAP = 0.15  # of the figure's height, between neighbours' furthest reaches


def joint_box_corners(body: Body) -> tuple[np.ndarray, np.ndarray]:
    """(K, 4) homogeneous corners of the rest-pose box around each joint's vertices (8 per
    joint that has any; a skin vertex counts for its heaviest joint) and (K,) their joints."""
    joints, points = [], []
    for seg in body.segments:
        if len(seg.positions) == 0:
            continue
        if seg.skin_joints is None or seg.skin_weights is None:
            owner = np.full(len(seg.positions), seg.joint)
        else:
            heaviest = np.argmax(seg.skin_weights, axis=1)
            owner = np.asarray(seg.skin_joints)[np.arange(len(heaviest)), heaviest]
        joints.append(owner)
        points.append(np.asarray(seg.positions, dtype=np.float64))
    if not points:  # no geometry: the joint centres themselves
        centers = np.asarray([j.center for j in body.joints], dtype=np.float64)
        return np.c_[centers, np.ones(len(centers))], np.arange(len(centers))
    owner, pts = np.concatenate(joints), np.concatenate(points)
    corners, which = [], []
    for j in np.unique(owner):
        mine = pts[owner == j]
        corners.append(box_corners(np.stack([mine.min(axis=0), mine.max(axis=0)])))
        which += [int(j)] * 8
    return np.c_[np.concatenate(corners), np.ones(8 * len(corners))], np.array(which)


def box(points: np.ndarray) -> np.ndarray:
    """(2, 3): the smallest axis-aligned box around (K, 3) points."""
    return np.stack([points.min(axis=0), points.max(axis=0)])


def box_corners(bounds: np.ndarray) -> np.ndarray:
    """(8, 3) corners of a (2, 3) box."""
    lo, hi = bounds
    return np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                     for z in (lo[2], hi[2])])


def live_view_points(bounds: np.ndarray) -> np.ndarray:
    """(8, 3): a live source has no future to look at, so the rest box grown by a share of the
    figure's height (more above, where raised hands go)."""
    height = float(bounds[1, 1] - bounds[0, 1])
    return box_corners(bounds + np.array([[-0.1, -0.02, -0.1], [0.1, 0.18, 0.1]]) * height)


HEAD = "skullbase"  # the H-Anim joint whose subtree is the head


def head_view_points(body: Body) -> np.ndarray:
    """(8, 3) corners of a head-and-shoulders box in the body frame: the head's vertices (the
    skull base's joints), the shoulders, and down to a third of a head below them, grown so that a
    turned, tilted or nodding head stays in view. A body without a head joint: the top fifth
    of its rest box."""
    names = [j.name for j in body.joints]
    if HEAD not in names:
        lo, hi = body.bounds()
        return box_corners(np.stack([np.r_[lo[0], hi[1] - 0.2 * (hi[1] - lo[1]), lo[2]], hi]))
    head, grown = {names.index(HEAD)}, True
    while grown:  # the subtree (a body's joints need not follow their parents)
        more = {i for i, j in enumerate(body.joints) if j.parent in head} - head
        head |= more
        grown = bool(more)
    corners, owner = joint_box_corners(body)
    points = corners[np.isin(owner, sorted(head)), :3]
    if len(points) == 0:
        points = np.array([body.joints[i].center for i in head], dtype=np.float64)
    lo, hi = points.min(axis=0), points.max(axis=0)
    size = float(hi[1] - lo[1]) or 0.1 * float(np.ptp(body.bounds()[:, 1]))
    shoulders = [body.joints[names.index(n)].center for n in ("l_shoulder", "r_shoulder")
                 if n in names]
    if shoulders:
        at = np.asarray(shoulders, dtype=np.float64)
        lo = np.minimum(lo, at.min(axis=0) - [0.15 * size, 0.3 * size, 0.0])
        hi = np.maximum(hi, at.max(axis=0) + [0.15 * size, 0.0, 0.0])
    grow = np.array([0.2, 0.1, 0.3]) * size  # room for the head's turns and nods
    return box_corners(np.stack([lo - grow, hi + grow]))


def view_times(frames: int, fps: float, samples: int = VIEW_SAMPLES) -> np.ndarray:
    """Up to `samples` evenly spaced frame times over `frames` frames (all of them if fewer)."""
    return np.linspace(0.0, (frames - 1) / fps, min(frames, samples))


def posed_corners(corners: tuple[np.ndarray, np.ndarray], skel: Skeleton, anim: Animation,
                  place: Placement, times: np.ndarray) -> np.ndarray:
    """(K, 3) scene-frame joint-box corners (`joint_box_corners`) of one character, posed at
    each of the scene `times`."""
    from snhc.engine.pose import forward_kinematics, skinning_matrices

    points, joints = corners
    pose = anim.sampler.sample(np.maximum(times - anim.start, 0.0), loop=anim.loop)
    palettes = skinning_matrices(skel.graph, forward_kinematics(skel.graph, pose))
    posed = np.einsum("skij,kj->ski", palettes[:, joints], points).reshape(-1, 4)
    return (posed @ place.as_matrix().T)[:, :3]


def lineup_spacing(extents: list[tuple[float, float]], body: Body) -> float:
    """Distance along x between neighbours whose x reach over the clip is `extents` (left,
    right), so that no two ever reach into each other, and never closer than 1.5 widths."""
    lo, hi = body.bounds()
    gap = LINEUP_GAP * float(hi[1] - lo[1])
    # neighbours i, i+1 clear each other when x_{i+1} - x_i >= right reach of i - left of i+1
    reach = max(extents[i][1] - extents[i + 1][0] for i in range(len(extents) - 1))
    return max(reach + gap, 1.5 * float(hi[0] - lo[0]))
