"""A live head for the mixer's tests: a stream of BAPs 48-50 (skullbase roll, torsion, tilt)."""

from __future__ import annotations

import numpy as np

from snhc.engine.sources.live import LiveSource

HEAD = np.isin(np.arange(296), [47, 48, 49])


def push_head(source: LiveSource, roll: int, turn: int, nod: int, frame: int = 0) -> None:
    values = np.zeros(296, dtype=np.int64)
    values[47:50] = roll, turn, nod
    source.push(frame, values, HEAD)
