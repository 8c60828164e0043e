"""The One-Euro filter (Casiez, Roussel, Vogel, CHI 2012) against jitter in the head angles.

A low-pass filter whose cut-off rises with the signal's speed: still heads get heavy
smoothing (no jitter), fast turns little (no lag). Timestamps are the source's real ones, so
dropped or uneven frames are handled. Works on a vector of channels at once.
"""

from __future__ import annotations

import math

import numpy as np

DEFAULT_MIN_CUTOFF = 1.0  # Hz: smoothing of a still head
DEFAULT_BETA = 0.3  # how fast the cut-off rises with speed (per rad/s)
DERIVATIVE_CUTOFF = 1.0  # Hz


def _alpha(cutoff: np.ndarray | float, dt: float) -> np.ndarray | float:
    tau = 1.0 / (2 * math.pi * cutoff)
    return 1.0 / (1.0 + tau / dt)


class OneEuroFilter:
    """Filter samples x(t) (scalars or equal-shaped arrays); `reset()` forgets the past."""

    def __init__(self, min_cutoff: float = DEFAULT_MIN_CUTOFF, beta: float = DEFAULT_BETA,
                 d_cutoff: float = DERIVATIVE_CUTOFF) -> None:
        self.min_cutoff, self.beta, self.d_cutoff = min_cutoff, beta, d_cutoff
        self.reset()

    def reset(self) -> None:
        self._t: float | None = None
        self._x: np.ndarray | None = None
        self._dx: np.ndarray | None = None

    def __call__(self, t: float, x) -> np.ndarray:
        x = np.asarray(x, dtype=np.float64)
        if self._t is None or self._x is None or self._dx is None or t <= self._t:
            if self._x is None:  # first sample (or time stood still): pass through
                self._t, self._x, self._dx = t, x.copy(), np.zeros_like(x)
            return self._x.copy()
        dt = t - self._t
        dx = (x - self._x) / dt
        self._dx = self._dx + _alpha(self.d_cutoff, dt) * (dx - self._dx)
        cutoff = self.min_cutoff + self.beta * np.abs(self._dx)
        self._x = self._x + _alpha(cutoff, dt) * (x - self._x)
        self._t = t
        return self._x.copy()
