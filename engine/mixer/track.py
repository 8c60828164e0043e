"""What an action plays: BAP values over time, and the channels it sets.

A BAP file's mask is a per-channel "is set" flag: a clip *sets* the channels it masks in some
frame (`BapClip.masks`), and leaves every other channel to the layers below it. A live stream
sets the channels it has pushed so far. Values come out in SI units (radians; metres for BAPs
181-183), for the columns the mixer asks for.

Between two frames a clip's values are interpolated linearly, per channel (the plain clip path,
`ClipBinding`, slerps each joint's rotation instead: the two agree at the frames and differ by
a fraction of a degree between frames at these rates).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import TYPE_CHECKING

import numpy as np

from snhc.content.bap import NUM_BAPS, UNIT_SI
from snhc.content.errors import SourceError
from snhc.engine.pose.binding import frames_at
from snhc.engine.sources.bapfile import BapFileSource
from snhc.engine.sources.base import AnimationSource
from snhc.engine.sources.live import LiveSource

if TYPE_CHECKING:
    from snhc.content.bap import BapClip

_UNIT = np.asarray(UNIT_SI, dtype=np.float64)


class Track(ABC):
    """BAP values over time from one source."""

    source: AnimationSource
    name: str
    fps: float
    duration: float | None  # seconds; None for a live stream
    channels: np.ndarray  # (296,) bool: every channel it may ever set or move

    @property
    @abstractmethod
    def sets(self) -> np.ndarray:
        """(296,) bool: the channels it sets now (a live stream's grow as it pushes)."""

    @property
    @abstractmethod
    def active(self) -> np.ndarray:
        """(296,) bool: the channels that can ever be non-zero (what can turn a joint)."""

    @abstractmethod
    def values(self, times: np.ndarray, loop: bool, columns: np.ndarray) -> np.ndarray:
        """(n, k) SI values of the channels `columns` (k,) (0-based indices) at clip times
        `times` (n,); (1, k) for a stream that has only a present (it broadcasts)."""


class ClipTrack(Track):
    """A clip (a .bap, or a .bvh retargeted onto a body) as values over time."""

    def __init__(self, source: BapFileSource) -> None:
        self.source = source
        self.clip: BapClip = source.clip
        self.name = source.name
        self.fps = float(self.clip.fps)
        self.frames = int(self.clip.num_frames)
        if self.frames == 0 or not self.fps > 0:
            raise SourceError(f"{self.name}: a clip with no frames or no frame rate cannot play")
        self.duration: float | None = self.frames / self.fps
        self._sets = np.asarray(self.clip.masks.any(axis=0))
        self._active = np.asarray(self.clip.values.any(axis=0))
        self.channels = self._sets | self._active
        self._key: bytes | None = None
        self._kept: np.ndarray | None = None

    @property
    def sets(self) -> np.ndarray:
        return self._sets

    @property
    def active(self) -> np.ndarray:
        return self._active

    TABLE = 1 << 22  # numbers (32 MB) of a clip's SI table kept for the columns asked for

    def values(self, times: np.ndarray, loop: bool, columns: np.ndarray) -> np.ndarray:
        i0, i1, alpha = frames_at(times, self.fps, self.frames, loop)
        table = self._table(columns)
        if table is None:  # a long clip: its frames gathered per call
            v0 = self.clip.values[i0[:, None], columns[None, :]] * _UNIT[columns]
            v1 = self.clip.values[i1[:, None], columns[None, :]] * _UNIT[columns]
        else:  # whole rows of the kept table: contiguous gathers
            v0, v1 = table[i0], table[i1]
        v1 -= v0
        v1 *= alpha[:, None]
        v1 += v0
        return v1

    def _table(self, columns: np.ndarray) -> np.ndarray | None:
        """The clip's values of `columns` in SI units, every frame, (F, k) float64: made once
        for the columns a mixer asks for (it asks for the same ones every frame), None for a
        clip longer than TABLE numbers."""
        key = columns.tobytes()
        if key != self._key:
            self._key, self._kept = key, None
            if self.frames * len(columns) <= self.TABLE:
                self._kept = self.clip.values[:, columns] * _UNIT[columns]
        return self._kept


class LiveTrack(Track):
    """A live stream (`LiveSource`): its newest pushed frame, whatever the time."""

    def __init__(self, source: LiveSource) -> None:
        self.source = source
        self.live = source
        self.name = source.name
        self.fps = float(source.fps)
        self.duration = None
        channels = source.channels
        self._active = (np.ones(NUM_BAPS, dtype=bool) if channels is None
                        else np.asarray(channels, dtype=bool))
        self.channels = self._active
        self._none = np.zeros(NUM_BAPS, dtype=bool)
        self.shown = 0  # the serial of the frame its values last came from (`mark`)

    @property
    def sets(self) -> np.ndarray:
        frame = self.live.newest()
        return self._none if frame is None else frame.mask

    @property
    def active(self) -> np.ndarray:
        return self._active

    def values(self, times: np.ndarray, loop: bool, columns: np.ndarray) -> np.ndarray:
        frame = self.live.newest()
        if frame is None:
            return np.zeros((1, len(columns)))
        self.shown = frame.serial
        return (frame.values[columns] * _UNIT[columns])[None, :]


def track_of(source: AnimationSource) -> Track:
    """The track a source plays as: a clip source's clip, a live source's stream."""
    if isinstance(source, BapFileSource):
        return ClipTrack(source)
    if isinstance(source, LiveSource):
        return LiveTrack(source)
    raise SourceError(f"{source.name}: a {type(source).__name__} cannot play in a layer (layers "
                      "take .bap and .bvh clips and live BAP streams)")
