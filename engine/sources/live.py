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
import time
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from snhc.engine.sources.base import AnimationSource, Times

if TYPE_CHECKING:
    from snhc.engine.latency import LatencyLog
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

    def __init__(self, fps: float = 30.0, name: str = "live",
                 channels: np.ndarray | None = None) -> None:
        self.fps = float(fps)
        self.name = name
        # (296,) bool: the BAPs this stream may ever set (a head tracker: 48-50); None: any.
        # What a pose plan computes and what a layer of a mixer can cover (engine/mixer).
        self.channels = None if channels is None else np.asarray(channels, dtype=bool).copy()
        self._lock = threading.Lock()  # serialises producers only; the reader never takes it
        self._held = np.zeros(NUM_BAPS, dtype=np.int64)
        self._seen = np.zeros(NUM_BAPS, dtype=bool)
        self._newest: LiveFrame | None = None
        self._last_read = 0
        self.superseded = 0  # pushes overwritten before any reader read them
        self._pushed = threading.Condition()  # `wait_newer` waits on it (a timer, never a draw)
        self.latency: LatencyLog | None = None  # stage times per frame, when asked for
        self.mailbox_stage = "mailbox"  # what a push is, in `latency` (engine/latency.py)

    # -- producer side -------------------------------------------------------------------
    def push(self, frame_number: int, values: np.ndarray, mask: np.ndarray,
             stamps: Mapping[str, float] | None = None) -> None:
        """Publish one BAP frame: values (296,) in BAP file units, mask (296,) bool. `stamps`
        (the producer's stage times: capture, measured) go to `latency` when it is on."""
        values = np.asarray(values)
        mask = np.asarray(mask, dtype=bool)
        if values.shape != (NUM_BAPS,) or mask.shape != (NUM_BAPS,):
            raise ValueError(f"push wants (296,) values and mask, got {values.shape}, {mask.shape}")
        if self.channels is not None and np.any(mask & ~self.channels):
            extra = np.flatnonzero(mask & ~self.channels) + 1
            raise ValueError(f"{self.name} pushed BAP {extra.tolist()} outside its channels")
        with self._lock:
            self._held[mask] = np.rint(values[mask]).astype(np.int64)
            self._seen |= mask
            serial = 1 if self._newest is None else self._newest.serial + 1
            held, seen = self._held.copy(), self._seen.copy()
            held.flags.writeable = seen.flags.writeable = False
            published = time.perf_counter()  # before any reader can see it
            self._newest = LiveFrame(serial, int(frame_number), held, seen)
        log = self.latency
        if log is not None:
            for stage, at in (stamps or {}).items():
                log.record(serial, stage, at)
            log.record(serial, self.mailbox_stage, published)
        with self._pushed:
            self._pushed.notify_all()

    def wait_newer(self, serial: int, timeout: float) -> LiveFrame | None:
        """Wait up to `timeout` seconds for a frame newer than `serial` (0: any); the newest
        then, or None. For a timer that runs at the stream's pace; the engine's reads never
        wait (`newest`)."""
        with self._pushed:
            self._pushed.wait_for(lambda: (self._newest is not None
                                           and self._newest.serial > serial) or self.ended,
                                  timeout)
        frame = self._newest
        return frame if frame is not None and frame.serial > serial else None

    @property
    def ended(self) -> bool:
        """True once the stream will push no more (a tracker whose input ended)."""
        return False

    def mark(self, serial: int, stage: str) -> None:
        """Record that frame `serial` passed `stage` (drawn, swapped, vmc), when `latency` is on."""
        log = self.latency
        if log is not None and serial > 0:
            log.record(serial, stage)

    # -- engine side ---------------------------------------------------------------------
    def newest(self) -> LiveFrame | None:
        """The newest snapshot, or None before the first push. Never blocks."""
        frame = self._newest  # one atomic read
        if frame is not None and frame.serial != self._last_read:
            self.superseded += max(0, frame.serial - self._last_read - 1)
            self._last_read = frame.serial
        return frame

    @property
    def pushed(self) -> int:
        """Frames pushed so far."""
        frame = self._newest
        return 0 if frame is None else frame.serial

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
        self.shown = 0

    def mark(self, stage: str) -> None:
        """The frame it last sampled passed `stage` (engine/latency.py)."""
        self.source.mark(self.shown, stage)

    def sample(self, t: Times | float, loop: bool = False) -> Pose:
        """The newest pose, one row for every time: `t` and `loop` are ignored, a live stream
        has only a present."""
        from snhc.engine.pose import pose_from_values

        frame = self.source.newest()
        serial = 0 if frame is None else frame.serial
        self.shown = serial  # the frame this reader last used (what `mark` stamps)
        if self._pose is None or serial != self._serial:
            values = np.zeros(NUM_BAPS) if frame is None else frame.values * self._unit
            self._pose = pose_from_values(self.graph, values[None, :])
            self._serial = serial
        return self._pose

    @property
    def turning(self) -> np.ndarray:
        """(J,) bool: the joints the stream's BAPs can turn (every one a BAP can turn, unless
        the source names its `channels`)."""
        channels = self.source.channels
        return self.graph.turnable if channels is None else self.graph.turning(channels)

    def report(self) -> str:
        """A stream may send any BAP: the whole table's fate on this body."""
        return self.graph.report()
