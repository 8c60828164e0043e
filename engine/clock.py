"""The playback clock: BAP frames on a fixed timestep, displayed at any rate, never drifting.

Animation time is not summed from frame deltas (sums drift); it is a closed form of wall
time since the last anchor: `t = t_anchor + (now - wall_anchor) * speed`. Every control
(pause, resume, seek, speed, step) re-anchors, so animation time and wall time can never
drift apart, however irregular the display is.

The fixed timestep is the BAP frame period `1/fps`: a `Tick` names the BAP frame `frame` that
is current and `alpha`, the fraction of the way to the next one, which the sampler uses to
interpolate. BAP frames that pass between two ticks without being displayed are counted as
`dropped`; a tick that comes later than the frame budget is counted as `late`.

`now` is injectable: tests drive the clock with a `ManualTime`, and deterministic export
seeks frame k exactly with `seek_frame(k)`.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass

SPEED_MIN, SPEED_MAX = 1 / 8, 8.0
_EPS = 1e-6  # of a frame: k / fps * fps must land on frame k despite rounding


@dataclass(frozen=True)
class Tick:
    time: float  # animation time to sample, seconds
    frame: int  # index of the current BAP frame
    alpha: float  # 0..1: the way from `frame` to the next frame
    advanced: int  # BAP frames that passed since the previous tick (0 when paused)
    dropped: int  # of those, frames that were never displayed
    late: bool  # this tick came later than the frame budget


class ManualTime:
    """A fake wall clock for tests and offline rendering: call it for now, `advance` to move."""

    def __init__(self, start: float = 0.0) -> None:
        self.now = float(start)

    def __call__(self) -> float:
        return self.now

    def advance(self, seconds: float) -> None:
        self.now += seconds


class Clock:
    """Fixed-step playback clock for a clip of `frames` frames at `fps` (frames=None: live)."""

    # set by `_anchor`, on every control
    _anchor_time: float
    _anchor_wall: float
    _last_absolute: int
    _last_wall: float
    _last_frame: int

    def __init__(
        self,
        fps: float,
        frames: int | None = None,
        *,
        speed: float = 1.0,
        loop: bool = False,
        display_fps: float | None = None,
        now: Callable[[], float] = time.perf_counter,
    ) -> None:
        if fps <= 0:
            raise ValueError(f"fps must be positive, got {fps}")
        self.fps = float(fps)
        self.frames = frames
        self.loop = loop
        self.display_fps = display_fps
        self._now = now
        self._speed = _clamp_speed(speed)
        self._paused = False
        self.finished = False
        self.dropped = 0  # totals since creation
        self.late = 0
        self.ticks = 0
        self._anchor(0.0)

    # -- reading -------------------------------------------------------------------------
    @property
    def duration(self) -> float | None:
        """Length of one pass in seconds (frames / fps), None for a live clock."""
        return None if self.frames is None else self.frames / self.fps

    @property
    def speed(self) -> float:
        return self._speed

    @property
    def paused(self) -> bool:
        return self._paused

    @property
    def time(self) -> float:
        """Current animation time (end handling applied), without counting a tick."""
        return self._resolve(self._raw())

    @property
    def frame(self) -> int:
        return self._frame_of(self.time)

    def tick(self) -> Tick:
        """Call once per displayed frame: where the animation is now, and what was missed."""
        wall = self._now()
        was_paused = self._paused
        raw = self._raw(wall)
        absolute = math.floor(raw * self.fps + _EPS)
        t = self._resolve(raw)  # may reach the end and stop
        advanced = 0 if was_paused else max(0, absolute - self._last_absolute)
        if self.finished and not was_paused and self.frames is not None:  # up to the last one
            advanced = max(0, min(advanced, self.frames - 1 - self._last_frame))
        first = self.ticks == 0
        dropped = 0 if first else max(0, advanced - 1)
        late = not first and not was_paused and wall - self._last_wall > self._budget() * 1.5
        self._last_absolute, self._last_wall = absolute, wall
        frame = self._frame_of(t)
        self._last_frame = frame
        self.ticks += 1
        self.dropped += dropped
        self.late += int(late)
        return Tick(t, frame, self._alpha(t, frame), advanced, dropped, late)

    # -- controls ------------------------------------------------------------------------
    def pause(self) -> None:
        if not self._paused:
            self._anchor(self.time)
            self._paused = True

    def resume(self) -> None:
        if self._paused:
            start = 0.0 if self.finished else self.time
            self.finished = False
            self._paused = False
            self._anchor(start)

    def toggle_pause(self) -> None:
        if self._paused:
            self.resume()
        else:
            self.pause()

    def seek(self, t: float) -> None:
        """Jump to animation time t (wrapped when looping, clamped otherwise)."""
        self.finished = False
        self._anchor(self._resolve(float(t), at_end_pause=False))

    def seek_frame(self, k: int) -> None:
        """Jump exactly to BAP frame k (deterministic export uses this)."""
        self.seek(k / self.fps)

    def step(self, n: int = 1) -> None:
        """Pause and move n frames forward (or back, n < 0), landing exactly on a frame."""
        self.pause()
        k = self.frame + n
        if self.frames is not None:
            k = k % self.frames if self.loop else min(max(k, 0), self.frames - 1)
        self.seek_frame(max(k, 0))

    def restart(self) -> None:
        self.seek(0.0)

    def set_speed(self, speed: float) -> None:
        self._anchor(self.time)
        self._speed = _clamp_speed(speed)

    def faster(self) -> None:
        self.set_speed(self._speed * 2)

    def slower(self) -> None:
        self.set_speed(self._speed / 2)

    def set_loop(self, loop: bool) -> None:
        self._anchor(self.time)
        self.loop = loop
        if loop and self.finished:
            self.finished = False
            self._paused = False
            self._anchor(self.time)

    # -- internals -----------------------------------------------------------------------
    def _anchor(self, t: float) -> None:
        self._anchor_time = t
        self._anchor_wall = self._now()
        self._last_absolute = math.floor(t * self.fps + _EPS)
        self._last_wall = self._anchor_wall
        self._last_frame = self._frame_of(self._resolve(t, at_end_pause=False))

    def _raw(self, wall: float | None = None) -> float:
        if self._paused:
            return self._anchor_time
        wall = self._now() if wall is None else wall
        return self._anchor_time + (wall - self._anchor_wall) * self._speed

    def _resolve(self, raw: float, at_end_pause: bool = True) -> float:
        """Apply the clip's end: wrap when looping, else hold the last frame (and stop)."""
        if self.frames is None:
            return max(raw, 0.0)
        if self.loop:
            duration = self.frames / self.fps
            t = raw % duration
            return 0.0 if duration - t < _EPS / self.fps else t  # a hair before the wrap
        last = (self.frames - 1) / self.fps
        if raw >= last + _EPS / self.fps:
            if at_end_pause and not self._paused:
                self.finished = True
                self._paused = True
                self._anchor_time, self._anchor_wall = last, self._now()
            return last
        return max(raw, 0.0)

    def _frame_of(self, t: float) -> int:
        k = math.floor(t * self.fps + _EPS)
        if self.frames is not None:
            k = min(max(k, 0), self.frames - 1)
        return max(k, 0)

    def _alpha(self, t: float, frame: int) -> float:
        return min(max(t * self.fps - frame, 0.0), 1.0)

    def _budget(self) -> float:
        """Seconds one tick may take: a display period, or one BAP frame at this speed."""
        return 1 / self.display_fps if self.display_fps else 1 / (self.fps * self._speed)


def check_speed(speed: object) -> float:
    """A playback speed asked for (`snhc.play`, `snhc play --speed`): SPEED_MIN..SPEED_MAX,
    else a ConfigError (a TypeError for what is not a number)."""
    from snhc.content.arguments import positive_number
    from snhc.content.errors import ConfigError

    value = positive_number(speed, "speed")
    if not SPEED_MIN <= value <= SPEED_MAX:
        raise ConfigError(f"speed {value:g} is outside {SPEED_MIN:g}..{SPEED_MAX:g}")
    return value


def _clamp_speed(speed: float) -> float:
    if not math.isfinite(speed) or speed <= 0:
        raise ValueError(f"speed must be positive, got {speed}")
    return min(max(float(speed), SPEED_MIN), SPEED_MAX)
