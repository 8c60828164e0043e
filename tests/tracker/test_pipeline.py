"""Tracker state on real video: the neutral (re)calibration."""

import math

import numpy as np
import pytest

from snhc.tracker.capture import VideoSource
from snhc.tracker.pipeline import Tracker


def _process(tracker: Tracker, frames: list) -> list:
    return [o for k in range(0, len(frames), 32) for o in tracker.process(frames[k:k + 32])]


@pytest.mark.slow
def test_recalibration_takes_the_next_still_frames_as_neutral(wallflower_clip):
    # reference 487-636, John seated from about 700; the same frames go to a second tracker
    frames = list(VideoSource(wallflower_clip(487, 765)))
    split = 712 - 487
    tracker, plain = Tracker(), Tracker()
    before = _process(tracker, frames[:split])
    assert any(o.calibrated for o in before) and tracker.roll_zero == 0.0
    tracker.recalibrate(roll=True)
    after = _process(tracker, frames[split:])
    reference = {o.frame: o for o in _process(plain, frames)}
    assert not after[0].calibrated
    first = next(i for i, o in enumerate(after) if o.calibrated)
    assert first >= 9  # ten still frames with the person make the new neutral
    assert tracker.roll_zero != 0.0
    # from then on the neutral roll is subtracted from the same measurement
    for o in after[first + 1:]:
        assert o.roll == pytest.approx(reference[o.frame].roll - tracker.roll_zero, abs=1e-12)
    assert tracker.default_ratio != plain.default_ratio
    assert abs(np.median([math.degrees(o.roll) for o in after[first + 1:]])) < 3.0
