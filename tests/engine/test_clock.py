"""The playback clock under a fake wall clock: pause, seek, speed, step, loop, drops, drift."""

from __future__ import annotations

import random

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from snhc.engine.clock import SPEED_MAX, Clock, ManualTime


def make(fps=30.0, frames=59, **kw) -> tuple[Clock, ManualTime]:
    wall = ManualTime(100.0)
    return Clock(fps, frames, now=wall, **kw), wall


def test_plays_in_real_time_at_the_file_rate():
    clock, wall = make()
    assert clock.tick().frame == 0
    wall.advance(0.5)
    tick = clock.tick()
    assert tick.time == pytest.approx(0.5)
    assert tick.frame == 15 and tick.alpha == pytest.approx(0.0, abs=1e-9)


def test_alpha_interpolates_between_bap_frames_at_display_rate():
    clock, wall = make(fps=10.0, frames=100)
    clock.tick()
    wall.advance(0.125)  # 1.25 BAP frames
    tick = clock.tick()
    assert tick.frame == 1 and tick.alpha == pytest.approx(0.25)


def test_pause_freezes_and_resume_continues_from_the_same_time():
    clock, wall = make()
    wall.advance(1.0)
    clock.pause()
    wall.advance(5.0)
    assert clock.time == pytest.approx(1.0)
    assert clock.tick().advanced == 0
    clock.resume()
    wall.advance(0.25)
    assert clock.time == pytest.approx(1.25)


def test_toggle_pause():
    clock, wall = make()
    clock.toggle_pause()
    assert clock.paused
    clock.toggle_pause()
    assert not clock.paused


def test_seek_keeps_playing_from_the_new_time():
    clock, wall = make()
    clock.seek(1.5)
    wall.advance(0.1)
    assert clock.time == pytest.approx(1.6)
    clock.seek(-3)
    assert clock.time == 0.0


def test_speed_change_scales_time_from_that_moment_on():
    clock, wall = make()
    wall.advance(0.5)
    clock.set_speed(2.0)
    wall.advance(0.5)
    assert clock.time == pytest.approx(1.5)
    clock.slower()
    clock.slower()
    wall.advance(0.4)
    assert clock.speed == 0.5
    assert clock.time == pytest.approx(1.7)
    for _ in range(10):
        clock.faster()
    assert clock.speed == SPEED_MAX
    with pytest.raises(ValueError):
        clock.set_speed(0)


def test_step_pauses_and_lands_exactly_on_frames():
    clock, wall = make()
    wall.advance(0.51)  # frame 15, a bit past it
    clock.step(1)
    assert clock.paused and clock.frame == 16
    assert clock.time == pytest.approx(16 / 30)
    clock.step(-1)
    clock.step(-1)
    assert clock.frame == 14
    clock.seek_frame(0)
    clock.step(-1)  # no loop: stays on the first frame
    assert clock.frame == 0
    clock.seek_frame(58)
    clock.step(1)
    assert clock.frame == 58


def test_step_wraps_when_looping():
    clock, _ = make(loop=True)
    clock.step(-1)
    assert clock.frame == 58
    clock.step(1)
    assert clock.frame == 0


def test_without_loop_it_holds_the_last_frame_and_finishes():
    clock, wall = make(frames=30)  # one second
    clock.tick()
    wall.advance(5.0)
    tick = clock.tick()
    assert tick.frame == 29 and tick.time == pytest.approx(29 / 30)
    assert clock.finished and clock.paused
    clock.resume()  # resuming a finished clip starts it again
    assert clock.time == 0.0 and not clock.finished


def test_loop_wraps_without_losing_the_phase():
    clock, wall = make(frames=30, loop=True)
    wall.advance(2.25)  # two passes and a quarter
    assert clock.time == pytest.approx(0.25)
    assert not clock.finished


def test_turning_loop_on_at_the_end_keeps_playing():
    clock, wall = make(frames=30)
    wall.advance(2.0)
    clock.tick()
    assert clock.finished
    clock.set_loop(True)
    wall.advance(1 / 30)
    assert not clock.paused and clock.frame == 0


def test_restart():
    clock, wall = make()
    wall.advance(1.0)
    clock.restart()
    assert clock.time == 0.0


def test_dropped_and_late_frames_are_counted():
    clock, wall = make(fps=30.0, frames=300, display_fps=60.0)
    clock.tick()
    for _ in range(10):  # smooth 60 Hz display: nothing dropped, nothing late
        wall.advance(1 / 60)
        assert clock.tick().dropped == 0
    wall.advance(0.2)  # a 200 ms stall: 6 BAP frames pass, 5 never shown
    stall = clock.tick()
    assert stall.advanced == 6 and stall.dropped == 5 and stall.late
    assert clock.dropped == 5 and clock.late == 1


def test_a_paused_gap_is_neither_dropped_nor_late():
    clock, wall = make(display_fps=60.0)
    clock.tick()
    clock.pause()
    wall.advance(3.0)
    tick = clock.tick()
    assert tick.dropped == 0 and not tick.late
    clock.resume()
    wall.advance(1 / 60)
    assert clock.tick().dropped == 0 and clock.late == 0


def test_frames_past_the_end_are_not_counted_as_dropped():
    clock, wall = make(frames=30)
    clock.tick()
    wall.advance(10.0)
    tick = clock.tick()
    assert tick.advanced == 29 and tick.dropped == 28


def test_no_drift_over_many_irregular_ticks():
    clock, wall = make(fps=25.0, frames=None)
    rng = random.Random(7)
    elapsed = 0.0
    for _ in range(20000):
        dt = rng.uniform(0.001, 0.05)
        wall.advance(dt)
        elapsed += dt
        clock.tick()
    assert clock.time == pytest.approx(elapsed, abs=1e-9)


def test_deterministic_seek_frame_hits_every_frame_exactly():
    clock, _ = make(fps=30.0, frames=1000)
    clock.pause()
    for k in range(1000):
        clock.seek_frame(k)
        tick = clock.tick()
        assert tick.frame == k and tick.alpha == pytest.approx(0.0, abs=1e-6)


def test_live_clock_has_no_end():
    clock, wall = make(frames=None)
    wall.advance(1e4)
    assert clock.duration is None and clock.time == pytest.approx(1e4)


OPS = st.one_of(
    st.tuples(st.just("advance"), st.floats(0.0, 0.5)),
    st.tuples(st.just("pause"), st.none()),
    st.tuples(st.just("resume"), st.none()),
    st.tuples(st.just("seek"), st.floats(-1.0, 3.0)),
    st.tuples(st.just("speed"), st.sampled_from([0.25, 0.5, 1.0, 2.0, 4.0])),
    st.tuples(st.just("step"), st.sampled_from([-1, 1])),
    st.tuples(st.just("tick"), st.none()),
)


@settings(max_examples=150, deadline=None)
@given(ops=st.lists(OPS, max_size=40), loop=st.booleans())
def test_any_sequence_of_controls_keeps_the_clock_consistent(ops, loop):
    clock, wall = make(fps=30.0, frames=45, loop=loop)
    for op, arg in ops:
        before, playing = clock.time, not clock.paused
        if op == "advance":
            wall.advance(arg)
            expected = before + arg * clock.speed
            if playing and not loop and expected < 44 / 30:
                assert clock.time == pytest.approx(expected, abs=1e-9)  # no drift, no jump
            if playing and loop:  # the same phase on the 1.5 s loop
                gap = (clock.time - expected) % 1.5
                assert min(gap, 1.5 - gap) < 1e-9
            if not playing:
                assert clock.time == before
        elif op == "pause":
            clock.pause()
        elif op == "resume":
            clock.resume()
        elif op == "seek":
            clock.seek(arg)
        elif op == "speed":
            clock.set_speed(arg)
        elif op == "step":
            clock.step(arg)
            assert clock.paused
            assert clock.time == pytest.approx(clock.frame / 30)
        else:
            tick = clock.tick()
            assert tick.dropped <= max(tick.advanced - 1, 0)
            assert 0.0 <= tick.alpha <= 1.0
        assert 0 <= clock.frame <= 44
        assert 0.0 <= clock.time < 1.5
        assert clock.paused or not clock.finished
