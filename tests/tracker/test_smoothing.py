import numpy as np

from snhc.tracker.smoothing import OneEuroFilter


def test_still_signal_jitter_is_reduced():
    rng = np.random.default_rng(0)
    f = OneEuroFilter()
    t = np.arange(300) / 30
    x = 0.2 + rng.normal(0, 0.01, size=300)
    y = np.array([f(ti, xi) for ti, xi in zip(t, x, strict=True)]).ravel()
    assert np.std(y[50:]) < 0.4 * np.std(x[50:])
    assert abs(np.mean(y[50:]) - 0.2) < 0.005


def test_fast_motion_lags_little():
    f = OneEuroFilter()
    t = np.arange(60) / 30
    x = np.where(t < 1.0, 0.0, 0.5)  # a sudden half-radian turn
    y = np.array([f(ti, xi) for ti, xi in zip(t, x, strict=True)]).ravel()
    assert y[30 + 6] > 0.4  # within 0.2 s


def test_vector_channels_and_reset():
    f = OneEuroFilter()
    assert np.allclose(f(0.0, [1.0, -1.0]), [1.0, -1.0])  # first sample passes
    f(0.1, [2.0, -2.0])
    f.reset()
    assert np.allclose(f(0.2, [5.0, 5.0]), [5.0, 5.0])
