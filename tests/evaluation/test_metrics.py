import numpy as np
import pytest

from rehabgp.errors import DataError
from rehabgp.evaluation import (motion_spread, normalised_rmse, resample_to, rmse, sample_rmse_stats,
                                time_normalised_mean)
from rehabgp.motion import resample


def test_rmse_over_every_frame_and_motor():
    truth = np.zeros((4, 2))
    pred = np.array([[1.0, 0.0], [0.0, 0.0], [0.0, 3.0], [0.0, 0.0]])
    assert rmse(pred, truth) == pytest.approx(np.sqrt(10.0 / 8.0))


def test_normalised_rmse_divides_by_the_mean_motor_spread():
    t = np.linspace(0.0, 1.0, 50)
    truth = np.column_stack([10.0 * t, 40.0 * np.sin(2 * np.pi * t)])
    spread = np.mean([truth[:, 0].std(), truth[:, 1].std()])
    assert motion_spread(truth) == pytest.approx(spread)
    pred = truth + 2.0
    assert normalised_rmse(pred, truth) == pytest.approx(2.0 / spread)


def test_shape_mismatch_and_still_truth_are_errors():
    with pytest.raises(DataError, match="differ in shape"):
        rmse(np.zeros((3, 2)), np.zeros((4, 2)))
    with pytest.raises(DataError, match="does not move"):
        normalised_rmse(np.zeros((3, 2)), np.ones((3, 2)))


@pytest.mark.parametrize("n", [1, 7, 40, 101])
def test_resample_to_is_the_motion_time_normalisation(n):
    rng = np.random.default_rng(0)
    frames = np.cumsum(rng.standard_normal((33, 3)), axis=0)
    out = resample_to(frames, n)
    assert out.shape == (n, 3)
    grid = np.linspace(0.0, 32.0, n)  # positions in frame units
    expected = np.stack([np.interp(grid, np.arange(33.0), frames[:, d]) for d in range(3)], axis=1)
    np.testing.assert_allclose(out, expected, atol=1e-12)
    np.testing.assert_allclose(out, resample(frames, n))
    np.testing.assert_allclose(out[0], frames[0])
    if n > 1:
        np.testing.assert_allclose(out[-1], frames[-1])
    # a linear ramp stays linear whatever the length
    ramp = np.linspace(0.0, 1.0, 33)[:, None]
    np.testing.assert_allclose(resample_to(ramp, n), np.linspace(0.0, 1.0, n)[:, None], atol=1e-12)


def test_time_normalised_mean_averages_sequences_of_unequal_length():
    # two ramps over the same span, recorded with 11 and 31 frames: their normalised mean is the ramp
    slow, fast = np.linspace(0.0, 2.0, 31)[:, None], np.linspace(0.0, 4.0, 11)[:, None]
    np.testing.assert_allclose(time_normalised_mean([slow, fast], 5), np.linspace(0.0, 3.0, 5)[:, None], atol=1e-12)


def test_resample_to_wants_frames():
    with pytest.raises(DataError, match=r"\(T, D\)"):
        resample_to(np.zeros((5, 4, 3)), 3)
    with pytest.raises(DataError, match=r"\(T, D\)"):
        resample_to(np.zeros(5), 3)


def test_sample_rmse_stats_over_samples():
    truth = np.zeros((5, 2))
    samples = np.stack([np.full((5, 2), 1.0), np.full((5, 2), 3.0)])
    mean, std = sample_rmse_stats(samples, truth)
    assert mean == pytest.approx(2.0)
    assert std == pytest.approx(1.0)
