"""From BAP values to poses: `pose_from_values` for live frames, `ClipBinding` for a whole clip.

Timing of a clip: frame k (0-based position in the file) is shown at t = k / fps, from the
header's frame rate; the file's frame numbers do not pace playback (VREng does the same). A clip
of F frames lasts F / fps. Between frames, rotations are slerped (shortest arc) and the root
translation is lerped. Without looping, time holds at frame 0 before 0 and at the last frame
after it; looping wraps with period F / fps, interpolating from the last frame back to frame 0
during the final frame period.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from snhc.content.bap import BAPS, NUM_BAPS
from snhc.content.errors import SnhcError
from snhc.engine.pose import quat
from snhc.engine.pose.graph import IDENTITY_SLOT, JointGraph

if TYPE_CHECKING:
    from snhc.content.bap import BapClip

_AXES = np.array([b.axis for b in BAPS])  # (296, 3) signed unit axes (zero for extensions)


@dataclass
class Pose:
    """Local joint rotations and the root translation of N characters."""

    rotations: np.ndarray  # (N, J, 4) unit quaternions (w, x, y, z), about each joint centre
    translation: np.ndarray  # (N, 3) root translation, model units, body frame

    @property
    def count(self) -> int:
        return len(self.rotations)


def rest_pose(graph: JointGraph, count: int = 1) -> Pose:
    """All rotations identity, no translation: forward kinematics gives identity matrices."""
    rotations = np.broadcast_to(quat.IDENTITY, (count, len(graph.names), 4)).copy()
    return Pose(rotations, np.zeros((count, 3)))


def _active_slots(slots: np.ndarray, active: np.ndarray) -> np.ndarray:
    """The drive table without the BAPs that are zero everywhere (identity factors): a joint's
    remaining BAPs move to the front in their order, and the table shrinks to the widest row."""
    live = np.append(active, False)[slots]  # IDENTITY_SLOT is never live
    if live.all():
        return slots
    order = np.argsort(~live, axis=1, kind="stable")
    packed = np.take_along_axis(np.where(live, slots, IDENTITY_SLOT), order, axis=1)
    return packed[:, : max(1, int(live.sum(axis=1).max()))]


def pose_from_values(graph: JointGraph, si_values: np.ndarray) -> Pose:
    """(N, 296) or (296,) BAP values in SI units (radians; metres for 181-183) -> Pose."""
    si = np.asarray(si_values, dtype=np.float64)
    if si.shape[-1:] != (NUM_BAPS,) or si.ndim > 2:
        raise ValueError(f"pose_from_values wants (N, {NUM_BAPS}) or ({NUM_BAPS},), got {si.shape}")
    si = si.reshape(-1, NUM_BAPS)
    per_bap = quat.from_axis_angle(_AXES, si)  # (N, 296, 4)
    identity = np.broadcast_to(quat.IDENTITY, (len(si), 1, 4))
    table = np.concatenate([per_bap, identity], axis=1)  # index IDENTITY_SLOT = identity
    slots = _active_slots(graph.slots, np.any(si != 0.0, axis=0))
    rotations = quat.ordered_product(table[:, slots])  # (N, J, S, 4) -> (N, J, 4)
    translation = si[:, graph.translation_index] @ graph.translation_axes
    return Pose(rotations, translation)


class ClipBinding:
    """A clip bound to one body's graph: per-frame local rotations, sampled at any time."""

    def __init__(self, clip: BapClip, graph: JointGraph) -> None:
        where = clip.source or clip.name or "clip"
        if clip.num_frames == 0:
            raise SnhcError(f"{where}: the animation has no frames")
        if not clip.fps > 0:
            raise SnhcError(f"{where}: frame rate {clip.fps} is not positive")
        self.clip = clip
        self.graph = graph
        self.fps = float(clip.fps)
        frames = pose_from_values(graph, clip.si_values())
        self.rotations = frames.rotations  # (F, J, 4)
        self.translation = frames.translation  # (F, 3)
        self.num_frames = len(self.rotations)
        self.duration = self.num_frames / self.fps

    def frame_pose(self, k: int) -> Pose:
        """The pose of frame k exactly (no interpolation)."""
        return Pose(self.rotations[k : k + 1].copy(), self.translation[k : k + 1].copy())

    def _frames_at(self, t: np.ndarray, loop: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Frame pair (i0, i1) and blend weight for each time."""
        last = self.num_frames - 1
        position = t * self.fps
        if loop:
            position = np.mod(position, self.num_frames)
            i0 = np.floor(position).astype(np.intp)
            i1 = np.where(i0 >= last, 0, i0 + 1)  # the final period blends back to frame 0
        else:
            position = np.clip(position, 0.0, last)
            i0 = np.minimum(np.floor(position).astype(np.intp), max(last - 1, 0))
            i1 = np.minimum(i0 + 1, last)
        return i0, i1, position - i0

    def sample(self, t: float | np.ndarray, loop: bool = False) -> Pose:
        """Pose at time t seconds; an array of N times gives N characters (one per time)."""
        times = np.atleast_1d(np.asarray(t, dtype=np.float64))
        i0, i1, alpha = self._frames_at(times, loop)
        rotations = quat.slerp(self.rotations[i0], self.rotations[i1], alpha[:, None])
        a = alpha[:, None]
        translation = (1.0 - a) * self.translation[i0] + a * self.translation[i1]
        return Pose(rotations, translation)

    def moved_joints(self) -> list[str]:
        """Joints whose local rotation leaves the identity at some frame, or the translated root."""
        turned = np.abs(self.rotations[..., 0]).min(axis=0) < 1.0 - 1e-12  # |w| < 1: rotated
        names = [n for n, m in zip(self.graph.names, turned, strict=True) if m]
        if np.any(self.translation):
            names += [self.graph.names[int(r)] for r in self.graph.roots if
                      self.graph.names[int(r)] not in names]
        return names

    def report(self) -> str:
        """The graph's report limited to the BAPs this clip ever sets to non-zero."""
        used = [int(n) for n in np.flatnonzero(self.clip.values.any(axis=0)) + 1]
        return self.graph.report(used=used)
