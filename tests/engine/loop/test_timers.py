"""The loop's timers on a fake wall clock: which frames, which times, and when they are due."""

from __future__ import annotations

from snhc.engine.clock import ManualTime
from snhc.engine.loop import FrameTimer, Pacer, RealTime


class FakeSleep:
    """Sleeping advances the fake wall clock; every nap is noted."""

    def __init__(self, wall: ManualTime) -> None:
        self.wall, self.naps = wall, []

    def __call__(self, seconds: float) -> None:
        self.naps.append(round(seconds, 9))
        self.wall.advance(seconds)


def test_frame_timer_gives_each_scene_frame_at_exactly_k_over_fps():
    timer = FrameTimer(range(639 - 639, 3), 25.0)
    frames = [timer.next_frame() for _ in range(4)]
    assert [(f.index, f.time) for f in frames[:3]] == [(0, 0.0), (1, 0.04), (2, 0.08)]
    assert frames[3] is None and timer.reason == "end"


def test_real_time_sends_frame_k_at_k_over_fps_and_catches_up_after_a_stall():
    wall = ManualTime(100.0)
    sleep = FakeSleep(wall)
    timer = RealTime(10.0, 6, pacer=Pacer(10.0, catch_up=True, now=wall, sleep=sleep))
    due = []
    for k in range(6):
        frame = timer.next_frame()
        assert frame is not None and (frame.index, frame.time) == (k, k / 10)
        due.append(round(wall() - 100.0, 9))
        if k == 1:
            wall.advance(0.35)  # a 350 ms stall after frame 1: frames 2, 3 and 4 are late
    assert timer.next_frame() is None  # a clip of 6 frames
    assert due == [0.0, 0.1, 0.45, 0.45, 0.45, 0.5]  # late ones at once, then on schedule


def test_a_looping_or_live_stream_has_no_end():
    wall = ManualTime()
    timer = RealTime(30.0, None, pacer=Pacer(30.0, catch_up=True, now=wall,
                                             sleep=FakeSleep(wall)))
    frames = [timer.next_frame() for _ in range(100)]
    assert all(f is not None for f in frames) and frames[-1].time == 99 / 30
    looped = RealTime(30.0, 5, loop=True, pacer=Pacer(30.0, catch_up=True, now=wall,
                                                       sleep=FakeSleep(wall)))
    assert all(looped.next_frame() is not None for _ in range(12))


def test_a_display_is_held_to_its_rate_but_never_rushed_after_a_slow_frame():
    wall = ManualTime()
    sleep = FakeSleep(wall)
    pacer = Pacer(50.0, catch_up=False, now=wall, sleep=sleep)
    starts = []
    for k in range(5):
        pacer.wait()
        starts.append(round(wall(), 9))
        wall.advance(0.05 if k == 1 else 0.005)  # frame 1 takes 50 ms, the others 5 ms
    # 20 ms apart; after the slow frame the next starts at once and the schedule begins anew
    assert starts == [0.0, 0.02, 0.07, 0.09, 0.11]
