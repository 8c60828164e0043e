"""The live mailbox: newest frame wins, masks hold values, the reader never waits."""

from __future__ import annotations

import threading

import numpy as np
import pytest

from snhc.engine.sources.live import NUM_BAPS, LiveSource


def frame(**bap_values: int) -> tuple[np.ndarray, np.ndarray]:
    """values and mask with BAP numbers given as b<N>=value."""
    values = np.zeros(NUM_BAPS, dtype=np.int64)
    mask = np.zeros(NUM_BAPS, dtype=bool)
    for key, v in bap_values.items():
        n = int(key[1:])
        values[n - 1] = v
        mask[n - 1] = True
    return values, mask


def test_nothing_before_first_push():
    assert LiveSource().newest() is None


def test_unmasked_baps_hold_their_previous_value():
    src = LiveSource()
    src.push(0, *frame(b48=1000, b49=2000))  # head BAPs
    src.push(1, *frame(b49=-500))
    newest = src.newest()
    assert newest.frame_number == 1
    assert newest.values[47] == 1000 and newest.values[48] == -500
    assert newest.mask[47] and newest.mask[48] and newest.mask.sum() == 2


def test_snapshot_is_immutable_and_independent_of_later_pushes():
    src = LiveSource()
    src.push(0, *frame(b1=5))
    first = src.newest()
    src.push(1, *frame(b1=7))
    assert first.values[0] == 5
    with pytest.raises(ValueError):
        first.values[0] = 1


def test_frames_overwritten_before_a_read_are_counted():
    src = LiveSource()
    for k in range(5):
        src.push(k, *frame(b1=k))
    assert src.newest().frame_number == 4
    assert src.superseded == 4
    src.newest()  # reading the same frame again drops nothing
    assert src.superseded == 4


def test_wrong_shape_is_refused():
    with pytest.raises(ValueError, match="296"):
        LiveSource().push(0, np.zeros(186), np.zeros(186, dtype=bool))


def test_reader_does_not_wait_for_a_busy_producer():
    src = LiveSource()
    src.push(0, *frame(b1=1))
    got = []
    reader = threading.Thread(target=lambda: got.append(src.newest()))
    with src._lock:  # a producer stuck inside push: a reader that waited would wait for good
        reader.start()
        reader.join(timeout=60)  # a limit against a hang, not a time budget
        assert not reader.is_alive()
    assert got[0].frame_number == 0


def test_concurrent_producer_and_reader_see_consistent_frames():
    src = LiveSource()
    n = 2000

    def produce():
        for k in range(n):
            # every pushed frame has b1 == b2 == k: a torn read would break that
            src.push(k, *frame(b1=k, b2=k))

    thread = threading.Thread(target=produce)
    thread.start()
    seen = []
    while thread.is_alive() or not seen:
        f = src.newest()
        if f is not None:
            assert f.values[0] == f.values[1] == f.frame_number
            seen.append(f.frame_number)
    thread.join()
    assert src.newest().frame_number == n - 1
    assert seen == sorted(seen)


def test_sampler_turns_the_newest_frame_into_a_pose(hanim_graph):
    src = LiveSource(fps=25.0)
    sampler = src.bind(hanim_graph)
    rest = sampler.sample(0.0)
    assert np.allclose(rest.rotations[..., 0], 1.0)  # nothing pushed yet: the rest pose
    assert sampler.sample(1.0) is rest  # no new frame: the same pose, not recomputed
    src.push(0, *frame(b50=17453))  # skullbase_tilt, 10°
    pose = sampler.sample(2.0)
    w = pose.rotations[0, hanim_graph.index("skullbase"), 0]
    assert w == pytest.approx(np.cos(np.radians(10.0) / 2), abs=1e-4)
    assert src.duration is None
