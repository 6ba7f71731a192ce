"""Batched Gaussian densities and factors (:mod:`rehabgp.motion.gaussian`): against SciPy and NumPy."""
from __future__ import annotations

import numpy as np
import pytest
from scipy.stats import multivariate_normal

from rehabgp.errors import NumericalError
from rehabgp.motion.gaussian import cholesky_factors, inverse_factors, log_gauss


def test_logsumexp_rows_is_scipys_to_the_last_bit():
    from scipy.special import logsumexp

    from rehabgp.motion.gaussian import logsumexp_rows

    rng = np.random.default_rng(3)
    for shape in [(200, 5), (40, 1), (9, 20)]:
        for scale in (1.0, 60.0, 900.0):
            a = rng.normal(size=shape) * scale
            a[::5, 0] = a[::5].max(axis=1)  # ties at the maximum
            a[::7, -1] = -np.inf
            a[::11] = -np.inf  # a whole row of zero probability
            assert np.array_equal(logsumexp_rows(a), logsumexp(a, axis=1))
            assert np.array_equal(logsumexp_rows(a, keepdims=True), logsumexp(a, axis=1, keepdims=True))


def test_factors_retry_with_jitter_and_name_the_component_that_fails():
    rng = np.random.default_rng(0)
    A = rng.normal(size=(3, 3))
    good = A @ A.T + 3 * np.eye(3)
    v = rng.normal(size=3)
    singular = np.outer(v, v)  # rank one: plain Cholesky fails, a relative jitter of 1e-12 does not
    chol = cholesky_factors(np.stack([good, singular]))
    np.testing.assert_allclose(chol[0], np.linalg.cholesky(good))
    np.testing.assert_allclose(chol[1] @ chol[1].T, singular, atol=1e-8 * np.trace(singular))
    np.testing.assert_allclose(inverse_factors(chol[:1])[0] @ chol[0], np.eye(3), atol=1e-12)
    with pytest.raises(NumericalError, match="component 1 is not positive definite"):
        cholesky_factors(np.stack([good, -good]))


def test_log_densities_are_scipys():
    rng = np.random.default_rng(1)
    X = rng.normal(size=(50, 3))
    means = rng.normal(size=(2, 3))
    covs = np.stack([np.eye(3) * 0.5, np.diag([1.0, 2.0, 0.3])])
    expected = np.stack([multivariate_normal(m, c).logpdf(X) for m, c in zip(means, covs)], axis=1)
    np.testing.assert_allclose(log_gauss(X, means, cholesky_factors(covs)), expected, rtol=1e-12)


def test_the_e_step_skips_only_exponentials_that_are_zero():
    """The E-step writes 0.0 for entries under ``_EXP_ZERO_BELOW`` instead of taking their exp: exactly what exp
    gives there, so the responsibilities are those of the plain exp, bit for bit (far components included)."""
    from rehabgp.motion import gaussian as gaussian
    from rehabgp.motion.gmm import GaussianMixture

    below = np.linspace(-5000.0, gaussian._EXP_ZERO_BELOW, 200_001)
    assert not np.exp(below).any()
    rng = np.random.default_rng(3)
    X = np.vstack([rng.normal(c, 0.05, size=(100, 2)) for c in (-30.0, 0.0, 30.0)])
    moments = gaussian.EMMoments(X - X.mean(axis=0))
    resp = np.ascontiguousarray(GaussianMixture(6)._initial_resp(X, 6).T)
    w, mu, _, chol = moments.m_step(resp, np.full(2, 1e-6))
    skipped, ll = moments.e_step(w, mu, chol)
    try:  # the same step with every exp taken
        gaussian._EXP_ZERO_BELOW = -np.inf
        full, ll_full = moments.e_step(w, mu, chol)
    finally:
        gaussian._EXP_ZERO_BELOW = -746.0
    assert (skipped == 0.0).mean() > 0.3
    assert np.array_equal(skipped, full) and ll == ll_full
    assert not np.signbit(skipped).any()
