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


def _head(source, turn: int) -> None:
    import numpy as np

    values, mask = np.zeros(296, dtype=np.int64), np.zeros(296, dtype=bool)
    values[48], mask[48] = turn, True
    source.push(0, values, mask)


def test_live_timer_comes_with_each_push_and_keeps_the_body_moving_without_one():
    """A frame as soon as a pose is in the mailbox (pushed from another thread), or after
    1.5 periods without one; its end when the stream ends."""
    import threading

    from snhc.engine.loop import LiveTimer
    from snhc.engine.sources.live import LiveSource

    class Stream(LiveSource):
        done = False

        @property
        def ended(self) -> bool:
            return self.done

    source = Stream(fps=20.0)  # a period of 50 ms
    timer = LiveTimer(source)
    timer.start()
    first = timer.next_frame()  # nothing pushed: after 1.5 periods, the body clip moves on
    assert first is not None and first.index == 0 and first.time >= 0.075
    waiting = threading.Timer(0.01, _head, (source, 500))
    waiting.start()
    second = timer.next_frame()
    waiting.join()
    assert second is not None and source.newest().serial == 1  # came with the push
    assert timer._serial == 1
    source.done = True
    assert timer.next_frame() is None and timer.reason == "the input ended"


def test_the_display_timer_of_a_live_scene_draws_each_new_pose_once():
    import threading

    from snhc.content.load import load_body
    from snhc.engine.engine import Engine
    from snhc.engine.loop import DisplayTimer
    from snhc.engine.player import Player
    from snhc.engine.sources.live import LiveSource

    source = LiveSource(fps=20.0)
    engine = Engine()
    engine.add_character(load_body(None), source)
    assert engine.live_source() is source
    timer = DisplayTimer(Player(engine, engine.make_clock(), "live"), 60.0,
                         live=engine.live_source())
    timer.start()
    pushes = threading.Timer(0.02, _head, (source, 700))
    pushes.start()
    assert timer.next_frame() is not None  # drawn for the pose pushed 20 ms in
    pushes.join()
    assert timer._serial == 1
    assert timer.next_frame() is not None and timer._serial == 1  # none new: 75 ms later
