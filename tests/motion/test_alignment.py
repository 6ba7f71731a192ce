import time

import numpy as np
import pytest

from rehabgp.errors import ConfigError, DataError
from rehabgp.motion import align_demonstrations, dtw, dtw_align, resample


def brute_force_dtw(a: np.ndarray, b: np.ndarray, window: int | None = None) -> float:
    """Minimum over every warping path, by plain recursion (exponential; tiny inputs only)."""
    n, m = len(a), len(b)
    w = None if window is None else max(window, abs(n - m))

    def best(i: int, j: int) -> float:
        if w is not None and abs(i - j) > w:
            return np.inf
        here = float(np.linalg.norm(a[i] - b[j]))
        if i == 0 and j == 0:
            return here
        prev = []
        if i > 0:
            prev.append(best(i - 1, j))
        if j > 0:
            prev.append(best(i, j - 1))
        if i > 0 and j > 0:
            prev.append(best(i - 1, j - 1))
        return here + min(prev)

    return best(n - 1, m - 1)


def check_path(path: np.ndarray, n: int, m: int) -> None:
    assert tuple(path[0]) == (0, 0) and tuple(path[-1]) == (n - 1, m - 1)
    steps = np.diff(path, axis=0)
    assert np.all((steps >= 0) & (steps <= 1)) and np.all(steps.sum(axis=1) >= 1)


def test_resample_keeps_endpoints_and_length():
    rng = np.random.default_rng(0)
    traj = rng.standard_normal((37, 3))
    for n in (2, 10, 37, 100):
        out = resample(traj, n)
        assert out.shape == (n, 3)
        np.testing.assert_array_equal(out[0], traj[0])
        np.testing.assert_array_equal(out[-1], traj[-1])
    np.testing.assert_allclose(resample(traj, 37), traj, atol=1e-12)


def test_resample_is_linear_interpolation():
    t = np.linspace(0.0, 1.0, 11)
    ramp = np.column_stack([3.0 * t + 1.0, -t])
    out = resample(ramp, 26)
    u = np.linspace(0.0, 1.0, 26)
    np.testing.assert_allclose(out, np.column_stack([3.0 * u + 1.0, -u]), atol=1e-12)
    np.testing.assert_allclose(resample([0.0, 2.0], 5), [0.0, 0.5, 1.0, 1.5, 2.0])  # 1-D stays 1-D


@pytest.mark.parametrize("seed", range(6))
def test_dtw_matches_brute_force(seed):
    rng = np.random.default_rng(seed)
    n, m, q = rng.integers(1, 6), rng.integers(1, 6), rng.integers(1, 3)
    a, b = rng.standard_normal((n, q)), rng.standard_normal((m, q))
    for window in (None, 0, 1):
        cost, path = dtw(a, b, window=window)
        assert cost == pytest.approx(brute_force_dtw(a, b, window), rel=1e-12, abs=1e-12)
        check_path(path, n, m)
        # the path's own cost is the DTW cost
        assert np.linalg.norm(a[path[:, 0]] - b[path[:, 1]], axis=1).sum() == pytest.approx(cost, rel=1e-12)


def test_dtw_recovers_a_known_warp():
    u = np.linspace(0.0, 1.0, 40)
    a = np.column_stack([u, np.sin(3.0 * u)])  # distinct frames
    rng = np.random.default_rng(1)
    # b repeats frames of a: a non-decreasing, onto map from b's frames to a's
    repeats = rng.integers(1, 4, size=40)
    warp = np.repeat(np.arange(40), repeats)
    b = a[warp]
    cost, path = dtw(a, b)
    assert cost == 0.0
    np.testing.assert_array_equal(path, np.column_stack([warp, np.arange(len(warp))]))
    np.testing.assert_allclose(dtw_align(a, b), a, rtol=0, atol=1e-15)  # means of equal frames


def test_dtw_align_averages_frames_matched_to_one_reference_frame():
    ref = np.array([[0.0], [10.0]])
    traj = np.array([[0.0], [9.0], [10.0], [11.0]])
    np.testing.assert_allclose(dtw_align(ref, traj), [[0.0], [10.0]])


def test_dtw_window_zero_forces_the_diagonal():
    rng = np.random.default_rng(2)
    a, b = rng.standard_normal((20, 2)), rng.standard_normal((20, 2))
    cost, path = dtw(a, b, window=0)
    np.testing.assert_array_equal(path, np.column_stack([np.arange(20), np.arange(20)]))
    assert cost == pytest.approx(np.linalg.norm(a - b, axis=1).sum())
    assert dtw(a, b)[0] <= cost


def test_dtw_is_fast_on_1000_by_1000():
    rng = np.random.default_rng(3)
    a, b = rng.standard_normal((1000, 3)), rng.standard_normal((1000, 3))
    start = time.perf_counter()
    cost, path = dtw(a, b)
    assert time.perf_counter() - start < 3.0
    check_path(path, 1000, 1000)


def test_align_demonstrations_resample():
    rng = np.random.default_rng(4)
    trajs = [rng.standard_normal((t, 2)) for t in (30, 50, 41)]
    out = align_demonstrations(trajs)
    assert [o.shape for o in out] == [(41, 2)] * 3  # median length
    out = align_demonstrations(trajs, n=12)
    assert [o.shape for o in out] == [(12, 2)] * 3
    for o, t in zip(out, trajs):
        np.testing.assert_array_equal(o[[0, -1]], t[[0, -1]])


def test_align_demonstrations_dtw_undoes_time_warps():
    u = np.linspace(0.0, 1.0, 200)
    shape = lambda s: np.column_stack([np.sin(2 * np.pi * s), s**2])  # noqa: E731
    trajs = [shape(u), shape(u**1.5), shape(np.sqrt(u))]
    for reference in ("medoid", "first", 0):
        out = align_demonstrations(trajs, method="dtw", n=100, reference=reference)
        assert [o.shape for o in out] == [(100, 2)] * 3
        # aligned on the unwarped reference, they lie much closer to it than resampled
        resampled = align_demonstrations(trajs, n=100)
        gap = max(np.abs(o - out[0]).max() for o in out)
        assert gap < 0.5 * max(np.abs(o - resampled[0]).max() for o in resampled)


def test_dtw_mean_lines_up_the_stages_at_the_mean_timing():
    """Warps that cancel on average: the re-timed demonstrations coincide and follow the unwarped shape,
    where plain DTW takes the reference's (warped) timing and resampling blurs the fast stage."""
    u = np.linspace(0.0, 1.0, 300)
    shape = lambda s: np.column_stack([np.tanh(12 * (s - 0.5)), s])  # noqa: E731  (a fast transition)
    warp = 0.12 * np.sin(np.pi * u) / np.pi
    trajs = [shape(u + warp), shape(u - warp), shape(u)]
    truth = shape(np.linspace(0.0, 1.0, 100))[:, :1]
    errors = {}
    for method in ("resample", "dtw", "dtw_mean"):
        out = align_demonstrations(trajs, method=method, n=100, reference=0)
        assert [o.shape for o in out] == [(100, 2)] * 3
        errors[method] = np.abs(np.mean(out, axis=0)[:, :1] - truth).max()
    out = align_demonstrations(trajs, method="dtw_mean", n=100, reference=0)
    assert max(np.abs(o[:, 0] - out[0][:, 0]).max() for o in out) < 0.1  # the stages line up
    assert errors["dtw_mean"] < 0.1 * errors["resample"] and errors["dtw"] > 0.2


def test_bad_input_raises():
    with pytest.raises(DataError):
        align_demonstrations([])
    with pytest.raises(DataError):
        align_demonstrations([np.zeros((5, 2)), np.zeros((5, 3))])
    with pytest.raises(DataError):
        align_demonstrations([np.zeros((0, 2))])
    with pytest.raises(DataError):
        dtw(np.zeros((4, 2)), np.zeros((4, 3)))
    with pytest.raises(DataError):
        dtw(np.array([[np.nan]]), np.zeros((2, 1)))
    with pytest.raises(DataError):
        resample(np.zeros((3, 2, 2)), 5)
    with pytest.raises(ConfigError):
        align_demonstrations([np.zeros((5, 2))], method="spline")
    with pytest.raises(ConfigError):
        align_demonstrations([np.zeros((5, 2))], method="dtw", reference=3)
    with pytest.raises(ConfigError):
        resample(np.zeros((3, 2)), 0)
