"""The latency log: each live frame's stage times, recorded once, from the producer's stamps
to the engine's marks."""

from __future__ import annotations

import numpy as np
import pytest

from snhc.content.load import load_body
from snhc.engine.engine import Engine
from snhc.engine.latency import LatencyLog
from snhc.engine.mixer import layered
from snhc.engine.sources import open_source
from snhc.engine.sources.live import LiveSource
from snhc.tools.commands.track import IDLE_BAP


def _push(source: LiveSource, turn: int, **stamps: float) -> None:
    values, mask = np.zeros(296, dtype=np.int64), np.zeros(296, dtype=bool)
    values[48], mask[48] = turn, True
    source.push(0, values, mask, stamps)


def test_stamps_marks_and_spans():
    log = LatencyLog()
    log.record(1, "capture", 10.0)
    log.record(1, "swapped", 10.05)
    log.record(1, "swapped", 10.09)  # a pose shown twice: the first time counts
    log.record(2, "capture", 11.0)
    np.testing.assert_allclose(log.spans("capture", "swapped"), [50.0])
    with pytest.raises(ValueError, match="unknown stage 'seen'"):
        log.record(3, "seen")


@pytest.mark.parametrize("layers", [False, True])
def test_a_live_frame_is_stamped_at_the_mailbox_and_marked_for_what_showed_it(layers):
    """Pushed with the producer's stamps, then drawn by the engine (a plain live sampler, or
    the head layer of a mixer over the idle): each stage once, in order."""
    source = LiveSource(fps=30.0, channels=np.isin(np.arange(296), [47, 48, 49]))
    source.latency = LatencyLog()
    engine = Engine()
    engine.add_character(load_body(None), layered(open_source(IDLE_BAP), source) if layers
                         else source)
    import time

    now = time.perf_counter()
    _push(source, 1000, capture=now - 0.02, measured=now - 0.01)
    engine.update(0.1)
    engine.mark("drawn")
    engine.mark("swapped")
    engine.update(0.2)
    engine.mark("drawn")  # the same pose drawn again: not a new stage time
    stamps = source.latency.frames()[1]
    assert list(stamps) == ["capture", "measured", "mailbox", "drawn", "swapped"]
    times = list(stamps.values())
    assert times == sorted(times)
    assert source.latency.spans("capture", "swapped")[0] >= 20.0
