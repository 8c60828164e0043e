"""A live animation source: a thread-safe "newest frame" mailbox between a producer and the engine.

A producer thread (the head tracker, a network stream) calls `push(frame_number, values, mask)`
as fast as it likes; the engine reads whatever is newest when it renders. Neither side ever
waits for the other: the producer merges each frame into the held state under a producer-only
lock and then publishes one immutable snapshot by a single reference assignment (atomic in
Python), and the reader only reads that reference. Frames the engine never saw because a newer
one arrived first are counted in `superseded`.

BAP semantics are kept: values whose mask bit is 0 hold their previous value (MPEG-4 players
do the same), so a producer that only sends head BAPs leaves the rest of the body alone.

Subclasses (e.g. `snhc.tracker.live.TrackerSource`) start their producer in `start()`, stop it
in `close()` and may take a neutral pose in `recalibrate()` (the `AnimationSource` hooks).
"""

from __future__ import annotations

import threading
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from snhc.engine.sources.base import AnimationSource, Times

if TYPE_CHECKING:
    from snhc.engine.pose import JointGraph, Pose

NUM_BAPS = 296  # mirrors content.bap.NUM_BAPS; kept local so a producer needs no content import


@dataclass(frozen=True)
class LiveFrame:
    """One published snapshot: the held values after the newest push."""

    serial: int  # how many pushes went into it (1 for the first)
    frame_number: int  # the producer's frame number of the newest push
    values: np.ndarray  # (296,) int64, BAP file units, read-only
    mask: np.ndarray  # (296,) bool: BAPs set at least once so far, read-only


class LiveSource(AnimationSource):
    """Base class of live sources: push frames from any thread, read the newest without waiting."""

    duration: float | None = None

    def __init__(self, fps: float = 30.0, name: str = "live") -> None:
        self.fps = float(fps)
        self.name = name
        self._lock = threading.Lock()  # serialises producers only; the reader never takes it
        self._held = np.zeros(NUM_BAPS, dtype=np.int64)
        self._seen = np.zeros(NUM_BAPS, dtype=bool)
        self._newest: LiveFrame | None = None
        self._last_read = 0
        self.superseded = 0  # pushes overwritten before the engine read them

    # -- producer side -------------------------------------------------------------------
    def push(self, frame_number: int, values: np.ndarray, mask: np.ndarray) -> None:
        """Publish one BAP frame: values (296,) in BAP file units, mask (296,) bool."""
        values = np.asarray(values)
        mask = np.asarray(mask, dtype=bool)
        if values.shape != (NUM_BAPS,) or mask.shape != (NUM_BAPS,):
            raise ValueError(f"push wants (296,) values and mask, got {values.shape}, {mask.shape}")
        with self._lock:
            self._held[mask] = np.rint(values[mask]).astype(np.int64)
            self._seen |= mask
            serial = 1 if self._newest is None else self._newest.serial + 1
            held, seen = self._held.copy(), self._seen.copy()
            held.flags.writeable = seen.flags.writeable = False
            self._newest = LiveFrame(serial, int(frame_number), held, seen)

    # -- engine side ---------------------------------------------------------------------
    def newest(self) -> LiveFrame | None:
        """The newest snapshot, or None before the first push. Never blocks."""
        frame = self._newest  # one atomic read
        if frame is not None and frame.serial != self._last_read:
            self.superseded += max(0, frame.serial - self._last_read - 1)
            self._last_read = frame.serial
        return frame

    def bind(self, graph: JointGraph) -> LiveSampler:
        return LiveSampler(self, graph)


class LiveSampler:
    """Turns the newest live frame into a Pose; recomputes only when a new frame arrived."""

    def __init__(self, source: LiveSource, graph: JointGraph) -> None:
        from snhc.content.bap import UNIT_SI  # deferred: a producer thread never needs it

        self.source = source
        self.graph = graph
        self._unit = np.asarray(UNIT_SI, dtype=np.float64)
        self._serial = -1
        self._pose: Pose | None = None

    def sample(self, t: Times | float, loop: bool = False) -> Pose:
        """The newest pose, one row for every time: `t` and `loop` are ignored, a live stream
        has only a present."""
        from snhc.engine.pose import pose_from_values

        frame = self.source.newest()
        serial = 0 if frame is None else frame.serial
        if self._pose is None or serial != self._serial:
            values = np.zeros(NUM_BAPS) if frame is None else frame.values * self._unit
            self._pose = pose_from_values(self.graph, values[None, :])
            self._serial = serial
        return self._pose

    @property
    def turning(self) -> np.ndarray:
        """(J,) bool: every joint a BAP can turn (a stream may send any)."""
        return self.graph.turnable

    def report(self) -> str:
        """A stream may send any BAP: the whole table's fate on this body."""
        return self.graph.report()
