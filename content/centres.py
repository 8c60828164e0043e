"""Joint centres that cannot be right: far from the parent joint and from all the geometry
the joint moves (finger joint centres put near the head, 0.65 m from the wrist: bending a
finger then swings it about a point by the head).

`misplaced(body)` names such joints; `fit_centres(body, joints)` moves each one to the point of
its geometry nearest its parent (the proximal end of a finger segment, say). Parents are
fitted before their children. A joint that moves no geometry is never reported: where it
sits shows nowhere.
"""

from __future__ import annotations

import numpy as np

from snhc.content.diagnostics import Diagnostic
from snhc.content.model import Body

FAR_FROM_PARENT = 0.25  # of the body height: longer than any bone but the leg's
FAR_FROM_GEOMETRY = 0.10  # of the body height: a joint sits at the end of what it moves


def _moved_points(body: Body) -> list[np.ndarray]:
    """Per joint, the vertices it and its descendants move (a skinned vertex goes with its
    heaviest joint)."""
    n = len(body.joints)
    own: list[list[np.ndarray]] = [[] for _ in range(n)]
    for s in body.segments:
        if not len(s.positions):
            continue
        if s.skin_joints is None or s.skin_weights is None:
            own[s.joint].append(s.positions)
            continue
        heaviest = s.skin_joints[np.arange(len(s.positions)), s.skin_weights.argmax(axis=1)]
        for k in np.unique(heaviest):
            if k < n:
                own[int(k)].append(s.positions[heaviest == k])
    for i in range(n - 1, 0, -1):  # a parent comes before its children: gather upwards
        parent = body.joints[i].parent
        if parent >= 0:
            own[parent] += own[i]
    return [np.concatenate(p).astype(np.float64) if p else np.zeros((0, 3)) for p in own]


def misplaced(body: Body) -> list[tuple[int, str]]:
    """(joint index, why) for each joint centre far from its parent and from its geometry."""
    lo, hi = body.bounds()
    height = float(hi[1] - lo[1])
    if not height > 0:
        return []
    moved = _moved_points(body)
    out = []
    for i, joint in enumerate(body.joints):
        if joint.parent < 0:
            continue
        to_parent = float(np.linalg.norm(joint.center - body.joints[joint.parent].center))
        if to_parent <= FAR_FROM_PARENT * height:
            continue
        points = moved[i]
        if not len(points):  # it moves nothing: where it sits shows nowhere
            continue
        gap = float(np.linalg.norm(points - joint.center, axis=1).min())
        if gap > FAR_FROM_GEOMETRY * height:
            out.append((i, f"{to_parent:.3g} units from its parent and {gap:.3g} from the "
                        "geometry it moves"))
    return out


def centre_warnings(found: list[tuple[int, str]], body: Body,
                    fitted: bool) -> list[Diagnostic]:
    """One warning per misplaced joint."""
    then = "moved next to its geometry (--fit-centres)" if fitted else \
        "it will swing its limb about that point (--fit-centres moves it)"
    return [Diagnostic("content/joint-centre", f"joint {body.joints[i].name!r}: centre {why}: "
                                               f"{then}") for i, why in found]


def fit_centres(body: Body, joints: list[int]) -> None:
    """Move each joint of `joints` to its geometry's point nearest its parent (in place)."""
    moved = _moved_points(body)
    for i in sorted(joints):  # parents first: a child is fitted against its fitted parent
        joint = body.joints[i]
        parent = body.joints[joint.parent].center
        points = moved[i]
        if len(points):
            joint.center = points[np.linalg.norm(points - parent, axis=1).argmin()].copy()
