"""The loop's timers: which frames come, when, and the scene time each shows.

- `FrameTimer(frames, fps)`: the scene frames k of a range at exactly k / fps, as fast as
  they are drawn (the deterministic mode): the file backend, `snhc render`.
- `RealTime(fps, frames, loop=)`: frame k shows k / fps and is due k / fps after the start
  (late frames follow at once: the clip keeps its length); a clip's `frames`, or no end for a
  live source or a loop: the no-surface backend, `snhc stream`.
- `LiveTimer(source)`: a live stream's frames as they are pushed (one period apart at most):
  the no-surface backend, `snhc track --vmc`.
- `DisplayTimer(player, rate)`: the player's clock, ticked once per displayed frame, at most
  `rate` frames a second: the window, `snhc play`.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import TYPE_CHECKING

from snhc.engine.loop.base import Frame, Timer

if TYPE_CHECKING:
    from snhc.engine.player import Player
    from snhc.engine.sources.live import LiveSource


class Pacer:
    """Frame k is due at start + k / rate; `wait()` sleeps until the next one is. `catch_up`:
    frames that come late follow each other at once until the schedule is met again (a stream
    keeps the clip's length); otherwise a late frame starts the schedule again from now (a
    display never rushes)."""

    def __init__(self, rate: float, *, catch_up: bool,
                 now: Callable[[], float] = time.perf_counter,
                 sleep: Callable[[float], None] = time.sleep) -> None:
        self.period = 1.0 / rate
        self.catch_up = catch_up
        self._now, self._sleep = now, sleep
        self._start: float | None = None
        self._k = 0

    def wait(self) -> None:
        now = self._now()
        if self._start is None:
            self._start = now
        due = self._start + self._k * self.period
        if due - now > 0.001:
            self._sleep(due - now)
        elif not self.catch_up and now > due:
            self._start, self._k = now, 0  # late: the schedule starts again from here
        self._k += 1


class FrameTimer(Timer):
    """The deterministic mode: scene frame k of `frames` at exactly k / fps, unpaced."""

    def __init__(self, frames: range, fps: float) -> None:
        self.frames, self.fps = frames, float(fps)
        self._next = iter(frames)

    def next_frame(self) -> Frame | None:
        k = next(self._next, None)
        return None if k is None else Frame(k, k / self.fps)


class RealTime(Timer):
    """Frames at a source's own rate in real time: frame k shows k / fps and is due k / fps
    seconds after the start. `frames` ends the run after that many (None: never; `loop` too,
    the characters then loop their clips)."""

    def __init__(self, fps: float, frames: int | None = None, *, loop: bool = False,
                 pacer: Pacer | None = None) -> None:
        self.fps = float(fps)
        self.frames = None if loop else frames
        self.pacer = pacer or Pacer(self.fps, catch_up=True)
        self._k = 0

    def next_frame(self) -> Frame | None:
        if self.frames is not None and self._k >= self.frames:
            return None
        self.pacer.wait()
        k, self._k = self._k, self._k + 1
        return Frame(k, k / self.fps)


class LiveTimer(Timer):
    """A live stream's frames as it pushes them: a frame comes as soon as a newer one is in
    the mailbox (its pose goes out without waiting for a tick), or 1.5 periods after the last
    when none came (a clip playing under the stream keeps moving; a pose a little late does
    not make two frames); scene time is wall time since the start. Ends when the stream
    does. The no-surface backend's, for `snhc track --vmc`: VMC at the camera's rate, each
    tracked frame sent as soon as it is measured."""

    reason = "the input ended"

    def __init__(self, source: LiveSource, fps: float | None = None,
                 now: Callable[[], float] = time.perf_counter) -> None:
        self.source = source
        self.period = 1.0 / float(fps or source.fps)
        self._now = now
        self._start = self._last = 0.0
        self._serial = 0
        self._k = 0

    def start(self) -> None:
        self._start = self._last = self._now()

    def next_frame(self) -> Frame | None:
        wait = max(0.0, self._last + 1.5 * self.period - self._now())  # jitter: no extra frame
        frame = self.source.wait_newer(self._serial, wait)
        if frame is not None:
            self._serial = frame.serial
        elif self.source.ended:
            return None
        self._last = self._now()
        k, self._k = self._k, self._k + 1
        return Frame(k, self._last - self._start)


class DisplayTimer(Timer):
    """The player's clock, ticked once per displayed frame and at most `rate` times a second
    (a window without vsync, as under Xvfb, is held back too); ends when the player stops
    (Esc: its `quit_reason`). With a `live` stream the frame is drawn as soon as a new pose is
    in its mailbox (or 1.5 of its periods after the last, the body clip moving on): the
    window never draws a pose it has drawn already, nor waits a tick to show a new one."""

    def __init__(self, player: Player, rate: float = 60.0, *,
                 pacer: Pacer | None = None, live: LiveSource | None = None) -> None:
        self.player = player
        self.pacer = pacer or Pacer(rate, catch_up=False)
        self.live = live
        self._serial = 0
        self._n = 0

    def start(self) -> None:
        self.player.clock.restart()  # start-up time is not animation time

    def next_frame(self) -> Frame | None:
        if not self.player.running:
            self.reason = self.player.quit_reason
            return None
        if self.live is None:
            self.pacer.wait()
        else:
            frame = self.live.wait_newer(self._serial, 1.5 / self.live.fps)
            if frame is not None:
                self._serial = frame.serial
        n, self._n = self._n, self._n + 1
        return Frame(n, self.player.tick())
