import numpy as np
import pytest
import torch

from snhc.tracker.background import BackgroundModel, foreground


def test_running_sums_give_population_mean_and_std(wallflower):
    import cv2

    cap = cv2.VideoCapture(str(wallflower))
    frames = np.stack([cap.read()[1] for _ in range(40)])
    model = BackgroundModel(120, 160)
    model.add(torch.from_numpy(frames[:25]))
    model.add(torch.from_numpy(frames[25]))  # single frames too
    model.add(torch.from_numpy(frames[26:]))
    assert model.n == 40
    ref = frames.astype(np.float64)
    assert np.allclose(model.mean.numpy(), ref.mean(0))
    assert np.allclose(model.std.numpy(), ref.std(0), atol=1e-6)  # Eq. 2 with the 1/N
    # real sensor noise of the empty room (PROVENANCE: per-pixel std about 1.5-2.3)
    assert 1.0 < float(np.median(model.std.numpy())) < 3.0


def test_uint8_thresholds_are_exactly_eq3():
    rng = np.random.default_rng(1)
    frames = rng.normal(120, 6, size=(30, 12, 16, 3)).clip(0, 255).astype(np.uint8)
    frames[:, 0, 0] = 200  # a perfectly still pixel: the floor keeps it quiet
    model = BackgroundModel(12, 16)
    model.add(torch.from_numpy(frames))
    alpha, floor = 2.5, 2.0
    lo, hi = model.thresholds(alpha, floor)
    test = rng.integers(0, 256, size=(50, 12, 16, 3), dtype=np.uint8)
    test[:, 0, 0] = [201, 199, 204]  # within 2.5 x floor of 200
    got = foreground(torch.from_numpy(test), lo, hi).numpy()
    mean, std = model.mean.numpy(), np.maximum(model.std.numpy(), floor)
    want = (np.abs(test - mean) > alpha * std).any(-1)
    assert np.array_equal(got, want)
    assert not got[:, 0, 0].any()


def test_thresholds_need_reference_frames():
    with pytest.raises(ValueError, match="no reference"):
        BackgroundModel(4, 4).thresholds()


def _ramped(path, start, stop, ramp_from, per_frame):
    """Real frames start..stop-1 with a known illumination ramp: every channel brighter by
    `per_frame` grey levels a frame from frame `ramp_from` on (+24 levels over 480 frames)."""
    from snhc.tracker.capture import Frame, VideoSource

    source = VideoSource(path)
    source.skip(start)
    out = []
    for f in source.read_batch(stop - start):
        lift = per_frame * max(0, f.index - ramp_from)
        image = np.clip(f.image + lift, 0, 255).astype(np.uint8)
        out.append(Frame(f.index, f.t, image))
    return out


def _track(frames, adapt):
    from snhc.tracker.pipeline import Tracker, TrackerConfig

    tracker = Tracker(TrackerConfig(adapt=adapt), keep_masks=True)
    return [obs for i in range(0, len(frames), 32) for obs in tracker.process(frames[i:i + 32])]


@pytest.mark.slow
def test_a_slow_change_of_light_does_not_flood_the_mask(wallflower):
    """The empty room brightening by 0.05 levels a frame after the reference phase: a fixed
    background floods (the whole frame becomes the 'person'); the adapting one stays clean."""
    frames = _ramped(wallflower, 0, 637, 150, 0.05)
    fixed, adapted = _track(frames, adapt=0.0), _track(frames, adapt=0.01)
    assert np.mean([o.fg.mean() for o in fixed[-50:]]) > 0.9
    assert sum(o.found for o in fixed) > 300
    assert np.mean([o.fg.mean() for o in adapted[-50:]]) < 0.005
    assert not any(o.found for o in adapted)


@pytest.mark.slow
def test_the_person_stays_found_and_the_same_under_the_ramp(wallflower):
    """John (from 637) under the same ramp: found in the same frames as without it, with the
    same amount of foreground: the person is not absorbed, the light is."""
    plain = _track(_ramped(wallflower, 487, 901, 637, 0.0), adapt=0.01)
    ramped = _track(_ramped(wallflower, 487, 901, 637, 0.05), adapt=0.01)
    assert [o.found for o in ramped] == [o.found for o in plain]
    share = [np.mean([o.fg.mean() for o in obs[-50:]]) for obs in (plain, ramped)]
    assert abs(share[1] - share[0]) < 0.02
