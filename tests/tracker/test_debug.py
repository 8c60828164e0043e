"""The debug video's status line says what the run's summary and the live status say."""

import math

from snhc.tracker.debug import label
from snhc.tracker.pipeline import Observation


def test_a_frame_without_the_face_says_why_the_head_is_held():
    # d6 with the face pushed past the top edge: every frame from 20 on read "100
    # calibrating no person" while the summary said "held 180 (lost 180)"
    lost = Observation(100, 3.3, False)
    lost.held_reason = "lost"
    assert label(100, lost, "calibrating") == "100 holding: lost"
    assert label(7, Observation(7, 0.2, False), "calibrating") == "7 no person"  # none found yet
    assert label(3, None, "reference") == "3 reference"


def test_a_measured_frame_gives_its_angles_and_any_held_measure():
    obs = Observation(45, 1.5, True)
    obs.roll, obs.turn, obs.calibrated = math.radians(-13.0), math.radians(19.9), True
    assert label(45, obs) == "45 roll -13.0 turn +19.9"
    obs.held_reason = "cut by the frame"
    assert label(45, obs) == "45 roll -13.0 turn +19.9 holding: cut by the frame"
    obs.calibrated = False
    assert label(45, obs, "calibrating").startswith("45 calibrating roll -13.0 turn +nan")
