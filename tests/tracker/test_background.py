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
