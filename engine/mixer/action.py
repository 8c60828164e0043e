"""An action: one track played on a layer, from a start time, with a weight and fades.

As three.js's AnimationAction: `weight` scales the track's say over the layers below;
`fade_in`, `fade_out` and `crossfade_to` ramp it linearly over a time span. Times are the
mixer's (the character's clip time), so an action is a pure function of time: a crowd of
characters at different times shares one, and frame k of a render is the same on every run.

    walk = layer.play(walk_source, loop=True)
    wave = layer.play(wave_source)
    walk.crossfade_to(wave, 0.5, at=2.0)   # from 2.0 s to 2.5 s walk fades out, wave in
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from snhc.content.arguments import finite_number
from snhc.content.errors import ConfigError

if TYPE_CHECKING:
    from snhc.engine.mixer.track import Track


def _ramp(t: np.ndarray, at: float, duration: float) -> np.ndarray:
    """0 before `at`, 1 from `at + duration` on, linear between (a step when duration is 0)."""
    if duration <= 0.0:
        return (t >= at).astype(np.float64)
    return np.clip((t - at) / duration, 0.0, 1.0)


class Action:
    """`track` played from mixer time `start` (its clip time is t - start), looping or held at
    its ends; `weight` (>= 0) and the fades give its weight at each time; before `start` it
    has none."""

    def __init__(self, track: Track, *, start: float = 0.0, loop: bool = False,
                 weight: float = 1.0) -> None:
        self.track = track
        self.start = finite_number(start, "start")
        self.loop = loop
        self.weight = finite_number(weight, "weight", least=0.0)
        self.fade_in_span: tuple[float, float] | None = None  # (at, duration)
        self.fade_out_span: tuple[float, float] | None = None

    # -- scheduling ------------------------------------------------------------------------
    def fade_in(self, duration: float, at: float | None = None) -> Action:
        """Ramp the weight up from 0 over `duration` seconds from `at` (default: the start)."""
        at = self.start if at is None else finite_number(at, "at")
        self.fade_in_span = (at, finite_number(duration, "duration", least=0.0))
        return self

    def fade_out(self, duration: float, at: float | None = None) -> Action:
        """Ramp the weight down to 0 over `duration` seconds from `at` (default: so that it
        reaches 0 as a clip that does not loop ends)."""
        duration = finite_number(duration, "duration", least=0.0)
        self.fade_out_span = (self._before_end(duration, at), duration)
        return self

    def crossfade_to(self, other: Action, duration: float, at: float | None = None) -> Action:
        """Fade this action out and `other` in over the same `duration` seconds from `at`
        (default: so that this clip's end is the fade's end); `other` starts playing at `at`.
        Returns `other`."""
        duration = finite_number(duration, "duration", least=0.0)
        at = self._before_end(duration, at)
        self.fade_out(duration, at)
        other.start = at
        other.fade_in(duration, at)
        return other

    def _before_end(self, duration: float, at: float | None) -> float:
        if at is not None:
            return finite_number(at, "at")
        if self.loop or self.track.duration is None:
            raise ConfigError(f"{self.track.name}: a looping or live action has no end; say when "
                             "(at=)")
        return self.start + self.track.duration - duration

    # -- reading -------------------------------------------------------------------------
    @property
    def end(self) -> float | None:
        """Mixer time from which it has no more effect or motion: its fade-out's end, else a
        clip's end (it holds its last frame after that); None for a live track."""
        if self.fade_out_span is not None:
            return self.fade_out_span[0] + self.fade_out_span[1]
        if self.track.duration is None:
            return None
        return self.start + self.track.duration

    def weight_at(self, t: np.ndarray) -> np.ndarray:
        """(n,) its weight at mixer times t (n,)."""
        w = np.where(t >= self.start, self.weight, 0.0)
        if self.fade_in_span is not None:
            w = w * _ramp(t, *self.fade_in_span)
        if self.fade_out_span is not None:
            w = w * (1.0 - _ramp(t, *self.fade_out_span))
        return w

    def clip_times(self, t: np.ndarray) -> np.ndarray:
        """(n,) the track's own time at mixer times t (held at 0 before the start)."""
        return np.maximum(t - self.start, 0.0)

    def __repr__(self) -> str:
        fades = "".join(f" {k} {s[0]:g}+{s[1]:g}" for k, s in
                        (("in", self.fade_in_span), ("out", self.fade_out_span)) if s)
        end = self.end
        return (f"Action({self.track.name} from {self.start:g}"
                f"{' looping' if self.loop else ''} weight {self.weight:g}{fades}"
                f"{'' if end is None or math.isinf(end) else f' until {end:g}'})")
