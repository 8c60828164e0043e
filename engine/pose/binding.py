"""From BAP values to poses: `pose_from_values` for live frames, `ClipBinding` for a whole clip.

Timing of a clip: frame k (0-based position in the file) is shown at t = k / fps, from the
header's frame rate; the file's frame numbers do not pace playback (VREng does the same). A clip
of F frames lasts F / fps. Between frames, rotations are slerped (shortest arc) and the root
translation is lerped. Without looping, time holds at frame 0 before 0 and at the last frame
after it; looping wraps with period F / fps, interpolating from the last frame back to frame 0
during the final frame period.
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from snhc.content.bap import BAPS, NUM_BAPS, UNIT_SI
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
    factors = graph.rest_factors
    if factors is not None:  # D_parent⁻¹ · R · D_j (graph.py: rest offsets)
        rotations = quat.multiply(quat.multiply(factors[0], rotations), factors[1])
    translation = si[:, graph.translation_index] @ graph.translation_axes
    return Pose(rotations, translation)


def frames_at(t: np.ndarray, fps: float, frames: int,
              loop: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For each time (N,) of a clip of `frames` frames at `fps`: the frame pair (i0, i1) it
    lies between and the blend weight alpha in [0, 1] (the module docstring's rules: held at
    the ends, or wrapped with the final period blending back to frame 0)."""
    last = frames - 1
    position = np.asarray(t, dtype=np.float64) * fps
    if loop:
        position = np.mod(position, frames)
        i0 = np.floor(position).astype(np.intp)
        i1 = np.where(i0 >= last, 0, i0 + 1)  # the final period blends back to frame 0
    else:
        position = np.clip(position, 0.0, last)
        i0 = np.minimum(np.floor(position).astype(np.intp), max(last - 1, 0))
        i1 = np.minimum(i0 + 1, last)
    return i0, i1, position - i0


class ClipBinding:
    """A clip bound to one body's graph: per-frame local rotations, sampled at any time.

    Frames are posed lazily, in chunks of `CHUNK` frames, when a sample first needs them; the
    most recent `CACHED_CHUNKS` chunks are kept. So binding a 300,000-frame clip and rendering
    two of its frames poses a few chunks, not the whole clip, and memory stays bounded however
    long the clip is. `rotations` / `translation` still give every frame at once (computed on
    request: for short clips and tests)."""

    CHUNK = 64
    CACHED_CHUNKS = 128

    def __init__(self, clip: BapClip, graph: JointGraph) -> None:
        where = clip.source or clip.name or "clip"
        if clip.num_frames == 0:
            raise SnhcError(f"{where}: the animation has no frames")
        if not clip.fps > 0:
            raise SnhcError(f"{where}: frame rate {clip.fps} is not positive")
        self.clip = clip
        self.graph = graph
        self.fps = float(clip.fps)
        self.num_frames = clip.num_frames
        self.duration = self.num_frames / self.fps
        self._chunks: OrderedDict[int, Pose] = OrderedDict()
        self._turning: np.ndarray | None = None

    def _pose_chunk(self, c: int) -> Pose:
        """Frames c*CHUNK .. (c+1)*CHUNK - 1 posed (cached, least recently used dropped)."""
        pose = self._chunks.get(c)
        if pose is None:
            rows = self.clip.values[c * self.CHUNK : (c + 1) * self.CHUNK]
            pose = pose_from_values(self.graph, rows * UNIT_SI)
            self._chunks[c] = pose
            if len(self._chunks) > self.CACHED_CHUNKS:
                self._chunks.popitem(last=False)
        else:
            self._chunks.move_to_end(c)
        return pose

    def frames(self, index: np.ndarray) -> Pose:
        """Poses of frames `index` (N,) (frame positions, exactly: no interpolation)."""
        rotations = np.empty((len(index), len(self.graph.names), 4))
        translation = np.empty((len(index), 3))
        chunk = index // self.CHUNK
        for c in np.unique(chunk):
            pose, rows = self._pose_chunk(int(c)), chunk == c
            rotations[rows] = pose.rotations[index[rows] - c * self.CHUNK]
            translation[rows] = pose.translation[index[rows] - c * self.CHUNK]
        return Pose(rotations, translation)

    @property
    def rotations(self) -> np.ndarray:
        """(F, J, 4) every frame's local rotations (the whole clip posed now)."""
        return self.frames(np.arange(self.num_frames)).rotations

    @property
    def translation(self) -> np.ndarray:
        """(F, 3) every frame's root translation."""
        return self.clip.values[:, self.graph.translation_index] * UNIT_SI[
            self.graph.translation_index] @ self.graph.translation_axes

    def frame_pose(self, k: int) -> Pose:
        """The pose of frame k exactly (no interpolation)."""
        return self.frames(np.array([k], dtype=np.intp))

    def frames_at(self, t: np.ndarray, loop: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Frame pair (i0, i1) and blend weight alpha in [0, 1] for each time (N,)."""
        return frames_at(t, self.fps, self.num_frames, loop)

    def sample(self, t: float | np.ndarray, loop: bool = False) -> Pose:
        """Pose at time t seconds; an array of N times gives N characters (one per time)."""
        times = np.atleast_1d(np.asarray(t, dtype=np.float64))
        i0, i1, alpha = self.frames_at(times, loop)
        p0, p1 = self.frames(i0), self.frames(i1)
        rotations = quat.slerp(p0.rotations, p1.rotations, alpha[:, None])
        a = alpha[:, None]
        translation = (1.0 - a) * p0.translation + a * p1.translation
        return Pose(rotations, translation)

    @property
    def turning(self) -> np.ndarray:
        """(J,) bool: the joints whose local rotation leaves the identity at some frame of the
        clip (those its BAPs turn, and any with a rest offset); the others stay exactly at the
        identity, which is what lets a `PosePlan` skip them."""
        if self._turning is None:
            self._turning = self.graph.turning(np.any(self.clip.values, axis=0))
        return self._turning

    def moved_joints(self) -> list[str]:
        """Joints whose local rotation leaves the identity at some frame, or the translated root."""
        turned = np.zeros(len(self.graph.names), dtype=bool)
        moved = False
        for start in range(0, self.num_frames, self.CHUNK):  # chunk by chunk, none kept
            pose = pose_from_values(self.graph, self.clip.values[start : start + self.CHUNK]
                                    * UNIT_SI)
            turned |= np.abs(pose.rotations[..., 0]).min(axis=0) < 1.0 - 1e-12  # |w| < 1
            moved = moved or bool(np.any(pose.translation))
        names = [n for n, m in zip(self.graph.names, turned, strict=True) if m]
        if moved:
            names += [self.graph.names[int(r)] for r in self.graph.roots if
                      self.graph.names[int(r)] not in names]
        return names

    def report(self) -> str:
        """The graph's report limited to the BAPs this clip ever sets to non-zero."""
        used = [int(n) for n in np.flatnonzero(self.clip.values.any(axis=0)) + 1]
        return self.graph.report(used=used)
