"""Actions: weights, fades and crossfades over the mixer's time."""

from __future__ import annotations

import numpy as np
import pytest

from snhc.content.errors import ConfigError
from snhc.engine.mixer import Action, track_of


def test_weight_is_zero_before_the_start_and_ramps_over_fades(clip):
    action = Action(track_of(clip("applause")), start=1.0, weight=0.8).fade_in(0.5)
    t = np.array([0.0, 0.99, 1.0, 1.25, 1.5, 9.0])
    np.testing.assert_allclose(action.weight_at(t), [0, 0, 0, 0.4, 0.8, 0.8])
    action.fade_out(0.25, at=2.0)
    np.testing.assert_allclose(action.weight_at(np.array([2.0, 2.125, 2.25, 3.0])),
                               [0.8, 0.4, 0, 0])
    assert action.end == 2.25
    np.testing.assert_allclose(action.clip_times(np.array([0.5, 1.5])), [0.0, 0.5])


def test_a_crossfade_ends_as_the_clip_does_and_the_weights_sum_to_one(clip):
    a = Action(track_of(clip("applause")))  # 59 frames at 30 fps: 1.967 s
    b = a.crossfade_to(Action(track_of(clip("sad"))), 0.5)
    assert b.start == pytest.approx(59 / 30 - 0.5) and a.end == pytest.approx(59 / 30)
    t = np.linspace(0, 4, 401)
    wa, wb = a.weight_at(t), b.weight_at(t)
    during = (t >= b.start) & (t <= a.end)
    np.testing.assert_allclose((wa + wb)[during], 1.0)
    assert (wa[t < b.start] == 1).all() and (wb[t < b.start] == 0).all()
    assert (wb[t > a.end] == 1).all() and (wa[t > a.end] == 0).all()


def test_a_fade_with_no_end_to_align_to_must_say_when(clip, head):
    with pytest.raises(ConfigError, match="no end"):
        Action(track_of(clip("applause")), loop=True).fade_out(0.5)
    with pytest.raises(ConfigError, match="no end"):
        Action(track_of(head)).crossfade_to(Action(track_of(clip("sad"))), 0.5)
    with pytest.raises(ConfigError, match="weight -1 is not a finite number at least 0"):
        Action(track_of(head), weight=-1)
    with pytest.raises(ConfigError, match="duration nan"):
        Action(track_of(head)).fade_in(float("nan"))
