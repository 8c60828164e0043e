"""When each live frame passed each stage, from the camera to the screen and the network.

Off unless asked for (`LiveSource.latency = LatencyLog()`, as `benchmarks/bench_live.py` and
its test do): a live frame is known by the serial the mailbox gives it, and the stages are

    capture   the frame came from the camera (or the video standing in for it)
    measured  the tracker has its head pose
    mailbox   the pose is published in the newest-frame mailbox
    piped     the pose is in the window's mailbox, when the tracker runs in a process of its
              own (tracker/process.py: the pose crosses a pipe)
    drawn     the window's engine has drawn a frame showing it (GL commands issued)
    swapped   that frame is on screen (the buffer swap returned)
    vmc       the VMC packet holding it was sent

The producer stamps the first two and the mailbox the third (`LiveSource.push(stamps=)`); the
engine marks the others (`Engine.mark`) for the frame each reader last used. The first time a
frame passes a stage counts: a pose shown in three draws was on screen at the first.
"""

from __future__ import annotations

import threading
import time
from collections import OrderedDict

import numpy as np

STAGES = ("capture", "measured", "mailbox", "piped", "drawn", "swapped", "vmc")


class LatencyLog:
    """Stage times (`time.perf_counter` seconds) per live frame, the last `keep` frames."""

    def __init__(self, keep: int = 100_000) -> None:
        self.keep = keep
        self._frames: OrderedDict[int, dict[str, float]] = OrderedDict()
        self._lock = threading.Lock()  # producer, window and VMC threads all record

    def record(self, serial: int, stage: str, at: float | None = None) -> None:
        if stage not in STAGES:
            raise ValueError(f"unknown stage {stage!r} (one of {', '.join(STAGES)})")
        when = time.perf_counter() if at is None else float(at)
        with self._lock:
            stamps = self._frames.get(serial)
            if stamps is None:
                stamps = self._frames[serial] = {}
                if len(self._frames) > self.keep:
                    self._frames.popitem(last=False)
            stamps.setdefault(stage, when)

    def frames(self) -> dict[int, dict[str, float]]:
        """serial -> {stage: time} (a copy)."""
        with self._lock:
            return {k: dict(v) for k, v in self._frames.items()}

    def spans(self, start: str, stop: str) -> np.ndarray:
        """Milliseconds from `start` to `stop` of every frame that passed both."""
        return np.array([1e3 * (s[stop] - s[start]) for s in self.frames().values()
                         if start in s and stop in s])
