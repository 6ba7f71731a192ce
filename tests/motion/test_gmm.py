import numpy as np
import pytest
from scipy.stats import multivariate_normal

from rehabgp.errors import ConfigError, DataError
from rehabgp.motion import GaussianMixture

TRUE_WEIGHTS = np.array([0.5, 0.3, 0.2])
TRUE_MEANS = np.array([[0.0, 0.0], [4.0, 1.0], [8.0, -1.0]])
TRUE_COVS = np.array([
    [[0.30, 0.10], [0.10, 0.20]],
    [[0.20, -0.05], [-0.05, 0.40]],
    [[0.25, 0.00], [0.00, 0.10]],
])


def known_mixture(n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    counts = rng.multinomial(n, TRUE_WEIGHTS)
    parts = [rng.multivariate_normal(m, c, size=k) for m, c, k in zip(TRUE_MEANS, TRUE_COVS, counts)]
    return np.vstack(parts)


def random_clusters(seed: int) -> np.ndarray:
    """2 or 3 random (possibly overlapping) clusters in 2 or 3 dimensions."""
    rng = np.random.default_rng(seed)
    n_clusters, dim = rng.integers(2, 4), rng.integers(2, 4)
    return np.vstack([
        rng.normal(rng.uniform(-3, 3, dim), rng.uniform(0.3, 1.0), size=(rng.integers(30, 80), dim))
        for _ in range(n_clusters)
    ])


def match(est_means: np.ndarray) -> np.ndarray:
    """Index of the estimated component nearest to each true mean."""
    order = [int(np.argmin(np.linalg.norm(est_means - m, axis=1))) for m in TRUE_MEANS]
    assert sorted(order) == list(range(len(TRUE_MEANS)))
    return np.array(order)


@pytest.mark.parametrize("init", ["time", "kmeans"])
@pytest.mark.parametrize("seed", [0, 1, 2, 3])
@pytest.mark.parametrize("k", [2, 3, 5])
def test_em_log_likelihood_is_non_decreasing(init, seed, k):
    X = random_clusters(seed)
    gmm = GaussianMixture(k, init=init, seed=seed, tol=1e-9).fit(X)
    history = np.asarray(gmm.log_likelihood_history_)
    assert len(history) == gmm.n_iter_ + 1
    assert np.all(np.isfinite(history))
    assert np.all(np.diff(history) >= -1e-9 * abs(history[-1]))
    # the stored parameters are the ones of the last history entry
    assert gmm.log_likelihood(X) == pytest.approx(history[-1], rel=1e-12, abs=1e-9)


@pytest.mark.parametrize("init", ["time", "kmeans"])
def test_exact_em_never_has_a_step_rejected(init):
    # Without regularisation EM is exact and must never lower the likelihood, so on slowly
    # converging (overlapping) clusters every one of the iterations is accepted.
    rng = np.random.default_rng(7)
    X = np.vstack([rng.normal(c, 1.0, size=(150, 2)) for c in ([0, 0], [1.5, 0.5], [0.5, 2.0])])
    gmm = GaussianMixture(3, init=init, reg_covar=0.0, tol=0.0, max_iter=25).fit(X)
    history = np.asarray(gmm.log_likelihood_history_)
    assert len(history) == 26
    assert np.all(np.diff(history) > 0)


def test_history_entries_are_the_likelihoods_of_the_iterates():
    X = random_clusters(4)
    history = GaussianMixture(3, tol=0.0, max_iter=12).fit(X).log_likelihood_history_
    for m in (0, 3, 12):
        truncated = GaussianMixture(3, tol=0.0, max_iter=m).fit(X)
        assert truncated.log_likelihood(X) == pytest.approx(history[m], rel=1e-12)


@pytest.mark.parametrize("init", ["time", "kmeans"])
def test_converged_parameters_are_an_em_fixed_point(init):
    # At a stationary point of the likelihood, weights, means and covariances are the
    # responsibility-weighted moments of the data (computed here from predict_proba).
    X = random_clusters(5)
    gmm = GaussianMixture(3, init=init, reg_covar=0.0, tol=1e-13, max_iter=2000).fit(X)
    assert gmm.converged_
    r = gmm.predict_proba(X)
    nk = r.sum(axis=0)
    np.testing.assert_allclose(gmm.weights_, nk / len(X), atol=1e-6)
    means = r.T @ X / nk[:, None]
    np.testing.assert_allclose(gmm.means_, means, atol=1e-5)
    for k in range(3):
        diff = X - means[k]
        np.testing.assert_allclose(gmm.covariances_[k], (r[:, k, None] * diff).T @ diff / nk[k], atol=1e-5)


@pytest.mark.parametrize("init", ["time", "kmeans"])
def test_recovers_a_well_separated_mixture(init):
    X = known_mixture(1500, seed=11)
    gmm = GaussianMixture(3, init=init, seed=3).fit(X)
    assert gmm.converged_
    idx = match(gmm.means_)
    np.testing.assert_allclose(gmm.weights_[idx], TRUE_WEIGHTS, atol=0.04)
    np.testing.assert_allclose(gmm.means_[idx], TRUE_MEANS, atol=0.1)
    np.testing.assert_allclose(gmm.covariances_[idx], TRUE_COVS, atol=0.08)
    assert gmm.weights_.sum() == pytest.approx(1.0, abs=1e-12)


def test_bic_picks_the_true_component_count():
    X = known_mixture(600, seed=5)
    gmm = GaussianMixture("bic", init="kmeans", candidates=range(1, 6)).fit(X)
    assert gmm.n_components_ == 3
    assert set(gmm.bic_scores_) == {1, 2, 3, 4, 5}
    assert min(gmm.bic_scores_, key=gmm.bic_scores_.get) == 3
    assert gmm.bic(X) == pytest.approx(gmm.bic_scores_[3])


def test_bic_skips_candidates_above_the_point_count():
    X = known_mixture(4, seed=0)
    gmm = GaussianMixture("bic", candidates=range(2, 13)).fit(X)
    assert set(gmm.bic_scores_) == {2, 3, 4}


def test_densities_match_scipy():
    X = known_mixture(300, seed=2)
    gmm = GaussianMixture.from_params(TRUE_WEIGHTS, TRUE_MEANS, TRUE_COVS)
    expected = np.log(sum(
        w * multivariate_normal(m, c).pdf(X) for w, m, c in zip(TRUE_WEIGHTS, TRUE_MEANS, TRUE_COVS)
    ))
    np.testing.assert_allclose(gmm.score_samples(X), expected, rtol=1e-10)
    assert gmm.log_likelihood(X) == pytest.approx(expected.sum(), rel=1e-10)
    proba = gmm.predict_proba(X)
    assert proba.shape == (300, 3)
    np.testing.assert_allclose(proba.sum(axis=1), 1.0, atol=1e-12)
    n_params = 2 + 3 * 2 + 3 * 3
    assert gmm.bic(X) == pytest.approx(-2 * expected.sum() + n_params * np.log(300), rel=1e-10)


def test_far_away_points_get_finite_log_density():
    gmm = GaussianMixture.from_params(TRUE_WEIGHTS, TRUE_MEANS, TRUE_COVS)
    far = np.array([[1e4, -1e4], [-3e3, 5e3]])
    assert np.all(np.isfinite(gmm.score_samples(far)))
    proba = gmm.predict_proba(far)
    assert np.all(np.isfinite(proba))
    np.testing.assert_allclose(proba.sum(axis=1), 1.0)


def test_sample_follows_the_mixture():
    gmm = GaussianMixture.from_params(TRUE_WEIGHTS, TRUE_MEANS, TRUE_COVS)
    Y = gmm.sample(20000, rng=np.random.default_rng(0))
    assert Y.shape == (20000, 2)
    np.testing.assert_allclose(Y.mean(axis=0), TRUE_WEIGHTS @ TRUE_MEANS, atol=0.05)
    np.testing.assert_array_equal(gmm.sample(5, rng=1), gmm.sample(5, rng=1))


@pytest.mark.parametrize("init", ["time", "kmeans"])
def test_collapsing_components_give_no_nan(init):
    # 5 components for 3 distinct points: at least 2 components have nothing to explain
    X = np.repeat(np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]]), 10, axis=0)
    gmm = GaussianMixture(5, init=init).fit(X)
    assert 3 <= gmm.n_components_ <= 5
    for value in (gmm.weights_, gmm.means_, gmm.covariances_, gmm.log_likelihood_history_):
        assert np.all(np.isfinite(value))
    assert gmm.weights_.sum() == pytest.approx(1.0)
    assert np.all(np.isfinite(gmm.score_samples(X)))


def test_kmeans_empty_clusters_are_dropped():
    X = np.repeat(np.array([[0.0, 0.0], [5.0, 5.0]]), 20, axis=0)
    gmm = GaussianMixture(4, init="kmeans", seed=0).fit(X)
    assert gmm.n_components_ == 2
    np.testing.assert_allclose(np.sort(gmm.weights_), [0.5, 0.5])


def test_reg_covar_is_relative_to_the_column_variance():
    X = known_mixture(200, seed=1) * np.array([1.0, 1000.0])
    gmm = GaussianMixture(3, reg_covar=1e-4).fit(X)
    np.testing.assert_allclose(gmm.reg_covar_, 1e-4 * X.var(axis=0))
    X[:, 1] = 3.0  # a constant column gets reg_covar itself
    gmm = GaussianMixture(2, reg_covar=1e-4).fit(X)
    assert gmm.reg_covar_[1] == pytest.approx(1e-4)
    assert np.all(np.linalg.eigvalsh(gmm.covariances_) > 0)


def test_time_init_splits_by_column_zero():
    # three segments of a time-indexed curve, each its own component
    t = np.linspace(0, 1, 300)
    X = np.column_stack([t, np.where(t < 1 / 3, 0.0, np.where(t < 2 / 3, 5.0, 10.0))])
    gmm = GaussianMixture(3, init="time", max_iter=0).fit(X)
    np.testing.assert_allclose(gmm.means_[:, 1], [0.0, 5.0, 10.0], atol=1e-12)
    np.testing.assert_allclose(gmm.weights_, 1 / 3)


def test_bad_input_raises_data_error():
    good = known_mixture(50, seed=0)
    with pytest.raises(DataError):
        GaussianMixture(2).fit(good[:, 0])  # wrong ndim
    bad = good.copy()
    bad[3, 1] = np.nan
    with pytest.raises(DataError):
        GaussianMixture(2).fit(bad)
    with pytest.raises(DataError):
        GaussianMixture(5).fit(good[:4])
    with pytest.raises(DataError):
        GaussianMixture("bic", candidates=[6, 7]).fit(good[:5])
    gmm = GaussianMixture(2).fit(good)
    with pytest.raises(DataError):
        gmm.score_samples(np.zeros((3, 3)))
    with pytest.raises(DataError):
        GaussianMixture.from_params([1.0], [[0.0, 0.0]], [[[1.0, 2.0], [2.0, 1.0]]])  # not PD


def test_bad_options_raise_config_error():
    for kwargs in ({"n_components": 0}, {"n_components": "aic"}, {"init": "random"}, {"reg_covar": -1.0}):
        with pytest.raises(ConfigError):
            GaussianMixture(**kwargs)


def test_unfitted_model_refuses_queries():
    with pytest.raises(RuntimeError):
        GaussianMixture(2).score_samples(np.zeros((2, 2)))


@pytest.mark.parametrize("offset", [0.0, 1e5])
def test_one_em_step_is_the_textbook_step_even_far_from_the_origin(offset):
    # the EM steps go through second moments of the centred points: no digits lost to an offset
    X = random_clusters(7) + offset
    once = GaussianMixture(3, init="kmeans", reg_covar=0.0, max_iter=1, tol=0.0).fit(X)
    start = GaussianMixture(3, init="kmeans", reg_covar=0.0, max_iter=0).fit(X)
    r = start.predict_proba(X)  # the E-step at the initial parameters, in the direct (deviation) form
    nk = r.sum(axis=0)
    means = r.T @ X / nk[:, None]
    np.testing.assert_allclose(once.weights_, nk / len(X), rtol=1e-10)
    np.testing.assert_allclose(once.means_, means, rtol=1e-12, atol=1e-10)
    for k in range(3):
        diff = X - means[k]
        cov = (r[:, k, None] * diff).T @ diff / nk[k]
        np.testing.assert_allclose(once.covariances_[k], cov, rtol=1e-9, atol=1e-10)
    assert once.log_likelihood_history_[0] == pytest.approx(start.log_likelihood(X), rel=1e-12)
