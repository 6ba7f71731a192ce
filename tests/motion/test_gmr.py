import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.stats import multivariate_normal

from rehabgp.errors import ConfigError, DataError
from rehabgp.motion import (GaussianMixture, GaussianMixtureRegression, IdealMotion, cross_validated_components,
                            fit_ideal_motion, gmr)


def random_spd(rng: np.random.Generator, d: int) -> np.ndarray:
    A = rng.standard_normal((d, d))
    return A @ A.T + 0.1 * np.eye(d)


def closed_form_conditional(mu, S, x_in, in_dims, out_dims):
    """Textbook conditional of a multivariate normal, with explicit inverses."""
    S_ii = S[np.ix_(in_dims, in_dims)]
    S_oi = S[np.ix_(out_dims, in_dims)]
    S_oo = S[np.ix_(out_dims, out_dims)]
    gain = S_oi @ np.linalg.inv(S_ii)
    mean = mu[out_dims] + (x_in - mu[in_dims]) @ gain.T
    return mean, S_oo - gain @ S_oi.T


def test_single_component_equals_the_gaussian_conditional():
    rng = np.random.default_rng(0)
    mu, S = rng.standard_normal(4), random_spd(rng, 4)
    gmm = GaussianMixture.from_params([1.0], mu[None], S[None])
    x_in = rng.standard_normal((7, 2))
    mean, cov = gmr(gmm, x_in, in_dims=[0, 2], out_dims=[1, 3])
    exp_mean, exp_cov = closed_form_conditional(mu, S, x_in, [0, 2], [1, 3])
    np.testing.assert_allclose(mean, exp_mean, rtol=0, atol=1e-10)
    # one component: the covariance does not depend on the input
    np.testing.assert_allclose(cov, np.broadcast_to(exp_cov, (7, 2, 2)), rtol=0, atol=1e-10)


def test_single_fitted_component_equals_the_conditional_of_its_moments():
    rng = np.random.default_rng(1)
    X = rng.multivariate_normal([0.5, 1.0, -2.0], random_spd(rng, 3), size=400)
    gmm = GaussianMixture(1, reg_covar=0.0).fit(X)
    np.testing.assert_allclose(gmm.means_[0], X.mean(axis=0), atol=1e-12)
    np.testing.assert_allclose(gmm.covariances_[0], np.cov(X.T, bias=True), atol=1e-12)
    t = np.linspace(0, 1, 5)
    mean, cov = gmr(gmm, t)
    exp_mean, exp_cov = closed_form_conditional(X.mean(axis=0), np.cov(X.T, bias=True), t[:, None], [0], [1, 2])
    np.testing.assert_allclose(mean, exp_mean, atol=1e-10)
    np.testing.assert_allclose(cov[2], exp_cov, atol=1e-10)


def test_recovers_a_noisy_smooth_curve():
    rng = np.random.default_rng(2)
    t = rng.uniform(0, 1, 800)
    y = np.sin(2 * np.pi * t) + 0.05 * rng.standard_normal(t.shape)
    gmm = GaussianMixture(8, init="time").fit(np.column_stack([t, y]))
    grid = np.linspace(0.02, 0.98, 100)
    mean, cov = gmr(gmm, grid)
    rmse = np.sqrt(np.mean((mean[:, 0] - np.sin(2 * np.pi * grid)) ** 2))
    assert rmse < 0.03
    # and the conditional spread is about the noise level
    assert 0.03 < np.median(np.sqrt(cov[:, 0, 0])) < 0.1


def test_mixture_matches_a_direct_computation():
    rng = np.random.default_rng(9)
    k, in_dims, out_dims = 3, [1, 3], [0, 2]
    w = np.array([0.2, 0.5, 0.3])
    mus = rng.standard_normal((k, 4))
    covs = np.array([random_spd(rng, 4) * s for s in (0.3, 1.0, 3.0)])
    gmm = GaussianMixture.from_params(w, mus, covs)
    x_in = rng.standard_normal((5, 2))
    mean, cov = gmr(gmm, x_in, in_dims, out_dims)
    for t in range(5):
        h = np.array([w[j] * multivariate_normal(mus[j, in_dims], covs[j][np.ix_(in_dims, in_dims)]).pdf(x_in[t])
                      for j in range(k)])
        h /= h.sum()
        parts = [closed_form_conditional(mus[j], covs[j], x_in[t], in_dims, out_dims) for j in range(k)]
        m = sum(h[j] * parts[j][0] for j in range(k))
        c = sum(h[j] * (parts[j][1] + np.outer(parts[j][0], parts[j][0])) for j in range(k)) - np.outer(m, m)
        np.testing.assert_allclose(mean[t], m, atol=1e-10)
        np.testing.assert_allclose(cov[t], c, atol=1e-10)


def test_two_components_total_covariance_by_hand():
    # a point exactly halfway between two components of equal weight and shape
    means = np.array([[0.0, -1.0], [2.0, 1.0]])
    covs = np.array([np.diag([1.0, 0.5]), np.diag([1.0, 0.5])])
    gmm = GaussianMixture.from_params([0.5, 0.5], means, covs)
    mean, cov = gmr(gmm, np.array([1.0]))
    # h = (1/2, 1/2), component means -1 and 1: mean 0, cov 0.5 + (1 + 1)/2
    np.testing.assert_allclose(mean, [[0.0]], atol=1e-12)
    np.testing.assert_allclose(cov, [[[1.5]]], atol=1e-12)


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    k=st.integers(1, 4),
    d_in=st.integers(1, 2),
    d_out=st.integers(1, 3),
    spread=st.sampled_from([1e-3, 1.0, 1e3]),
)
def test_gmr_covariances_are_symmetric_psd(seed, k, d_in, d_out, spread):
    rng = np.random.default_rng(seed)
    d = d_in + d_out
    gmm = GaussianMixture.from_params(
        rng.uniform(0.05, 1.0, k), rng.standard_normal((k, d)), np.array([random_spd(rng, d) for _ in range(k)])
    )
    dims = rng.permutation(d)
    inputs = spread * rng.standard_normal((6, d_in))  # includes points far from every component
    mean, cov = gmr(gmm, inputs, in_dims=dims[:d_in], out_dims=dims[d_in:])
    assert mean.shape == (6, d_out) and cov.shape == (6, d_out, d_out)
    assert np.all(np.isfinite(mean)) and np.all(np.isfinite(cov))
    np.testing.assert_array_equal(cov, np.swapaxes(cov, 1, 2))
    eig = np.linalg.eigvalsh(cov)
    assert np.all(eig >= -1e-10 * np.maximum(1.0, np.abs(eig).max(axis=1, keepdims=True)))


def test_default_out_dims_are_the_other_columns():
    rng = np.random.default_rng(3)
    gmm = GaussianMixture.from_params([1.0], rng.standard_normal((1, 3)), random_spd(rng, 3)[None])
    reg = GaussianMixtureRegression(gmm, in_dims=[1])
    assert reg.out_dims == [0, 2]
    m1, c1 = reg(np.array([0.3]))
    m2, c2 = gmr(gmm, [[0.3]], in_dims=[1], out_dims=[0, 2])
    np.testing.assert_array_equal(m1, m2)
    np.testing.assert_array_equal(c1, c2)


def test_bad_dims_and_inputs_raise():
    rng = np.random.default_rng(4)
    gmm = GaussianMixture.from_params([1.0], rng.standard_normal((1, 3)), random_spd(rng, 3)[None])
    for in_dims, out_dims in (([0], [0, 1]), ([3], [1]), ([0, 1, 2], None), ([], [1])):
        with pytest.raises(ConfigError):
            GaussianMixtureRegression(gmm, in_dims, out_dims)
    with pytest.raises(DataError):
        gmr(gmm, [[0.0, 1.0]])
    with pytest.raises(DataError):
        gmr(gmm, [np.nan])


def curve(t: np.ndarray) -> np.ndarray:
    return np.column_stack([np.sin(2 * np.pi * t), np.cos(2 * np.pi * t), t])


def demonstrations(lengths, noise, seed, warp=False):
    rng = np.random.default_rng(seed)
    out = []
    for length in lengths:
        u = np.linspace(0, 1, length)
        if warp:  # a random monotone time warp, fixing the endpoints
            a = rng.uniform(-0.8, 0.8)
            u = u + a * u * (1 - u)
        out.append(curve(u) + noise * rng.standard_normal((length, 3)))
    return out


def test_ideal_motion_recovers_the_demonstrated_curve():
    demos = demonstrations([70, 90, 110], noise=0.03, seed=5)
    ideal = fit_ideal_motion(demos, n_components=8)
    assert isinstance(ideal, IdealMotion)
    assert ideal.times.shape == (90,)  # the median length
    assert ideal.mean.shape == (90, 3) and ideal.cov.shape == (90, 3, 3)
    np.testing.assert_allclose(ideal.times[[0, -1]], [0.0, 1.0])
    inner = slice(3, -3)  # GMR flattens the curve slightly at the open ends
    rmse = np.sqrt(np.mean((ideal.mean[inner] - curve(ideal.times[inner])) ** 2))
    assert rmse < 0.04
    assert all(d.shape == (90, 3) for d in ideal.demonstrations)
    m, c = ideal.at(ideal.times[::10])
    np.testing.assert_allclose(m, ideal.mean[::10])
    np.testing.assert_allclose(c, ideal.cov[::10])


def test_ideal_motion_options():
    demos = demonstrations([40, 60], noise=0.02, seed=6)
    ideal = fit_ideal_motion(demos, n_components="bic", candidates=range(2, 5), n_out=25, init="kmeans")
    assert ideal.mean.shape == (25, 3)
    assert 2 <= ideal.gmm.n_components_ <= 4
    none = fit_ideal_motion(demos, n_components=4, alignment="none")
    assert [d.shape[0] for d in none.demonstrations] == [40, 60]


def test_dtw_alignment_helps_on_time_warped_demonstrations():
    demos = demonstrations([80, 80, 80, 80, 80], noise=0.01, seed=8, warp=True)
    errors = {}
    for alignment in ("resample", "dtw", "dtw_mean"):
        ideal = fit_ideal_motion(demos, n_components=8, alignment=alignment)
        # compare shapes, not timing: distance from each ideal frame to the true curve
        dense = curve(np.linspace(0, 1, 2000))
        dist = np.linalg.norm(ideal.mean[:, None, :] - dense[None], axis=2).min(axis=1)
        errors[alignment] = np.sqrt(np.mean(dist**2))
    assert errors["dtw"] < errors["resample"] and errors["dtw_mean"] < errors["resample"]


def test_ideal_motion_bad_input_raises():
    with pytest.raises(DataError):
        fit_ideal_motion([])
    with pytest.raises(DataError):
        fit_ideal_motion([np.zeros((10, 2)), np.zeros((10, 3))])
    with pytest.raises(DataError):
        fit_ideal_motion([np.zeros((10, 2)), np.zeros((1, 2))])
    with pytest.raises(ConfigError):
        fit_ideal_motion([np.zeros((10, 2))], alignment="spline")


def test_cross_validated_score_of_one_component_is_the_left_out_linear_regression_error():
    # one Gaussian's GMR is the least-squares line of x on t: the score is computable by hand
    demos = demonstrations([30, 40, 50], noise=0.05, seed=11)
    best, scores = cross_validated_components(demos, candidates=[1], reg_covar=0.0)
    assert best == 1 and set(scores) == {1}
    spread = np.vstack(demos).std(axis=0)
    errors = []
    for i, held_out in enumerate(demos):
        t = np.concatenate([np.linspace(0, 1, d.shape[0]) for j, d in enumerate(demos) if j != i])
        x = np.vstack([d for j, d in enumerate(demos) if j != i])
        design = np.column_stack([np.ones_like(t), t])
        coef, *_ = np.linalg.lstsq(design, x, rcond=None)
        t_out = np.linspace(0, 1, held_out.shape[0])
        pred = np.column_stack([np.ones_like(t_out), t_out]) @ coef
        errors.append((((pred - held_out) / spread) ** 2).mean())
    np.testing.assert_allclose(scores[1], np.mean(errors), rtol=1e-8)


def test_cross_validation_chooses_the_count_of_lowest_left_out_error():
    demos = demonstrations([80, 90, 100], noise=0.03, seed=12)
    best, scores = cross_validated_components(demos, candidates=range(1, 11))
    assert best == min(scores, key=scores.get)
    # the curve bends: a line predicts a left-out demonstration far worse than several components
    assert scores[1] > 3 * scores[best] and best >= 3
    # the demonstrations as they are (fit_ideal_motion cross-validates what it fits: the aligned ones)
    ideal = fit_ideal_motion(demos, n_components="cv", candidates=range(1, 11), alignment="none")
    assert ideal.gmm.n_components_ <= best and ideal.cv_scores == scores
    assert fit_ideal_motion(demos, n_components="bic", candidates=range(1, 11)).cv_scores is None


def test_cross_validation_needs_two_demonstrations():
    one = demonstrations([40], noise=0.02, seed=13)
    with pytest.raises(DataError, match="two demonstrations"):
        cross_validated_components(one)
    ideal = fit_ideal_motion(one, n_components="cv", candidates=range(2, 5))  # falls back to BIC
    assert ideal.cv_scores is None and ideal.gmm.bic_scores_ is not None
    with pytest.raises(ConfigError, match="n_components"):
        fit_ideal_motion(one, n_components="aic")


def test_cross_validation_skips_counts_a_fold_cannot_fit():
    demos = [np.linspace(0, 1, 4)[:, None] + 0.01 * k for k in range(2)]
    best, scores = cross_validated_components(demos, candidates=[1, 2, 4, 9])
    assert set(scores) == {1, 2, 4} and best in scores
    with pytest.raises(DataError, match="no candidate"):
        cross_validated_components(demos, candidates=[9])


def test_long_demonstrations_are_cross_validated_on_evenly_spaced_frames():
    demos = demonstrations([900, 1000, 1100], noise=0.03, seed=12)
    best, scores = cross_validated_components(demos, candidates=range(1, 9), max_frames=150)
    # the same frames picked by hand give the same scores: the cap is a subsample, nothing else
    picked = [d[np.linspace(0, len(d) - 1, 150).round().astype(int)] for d in demos]
    by_hand = cross_validated_components(picked, candidates=range(1, 9), max_frames=None)[1]
    assert scores.keys() == by_hand.keys()
    assert best >= 3 and scores[1] > 3 * scores[best]
    # demonstrations no longer than the cap are untouched
    short = demonstrations([80, 90, 100], noise=0.03, seed=12)
    assert cross_validated_components(short, candidates=range(1, 6), max_frames=100) == \
        cross_validated_components(short, candidates=range(1, 6), max_frames=None)
