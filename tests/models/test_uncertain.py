"""Prediction at uncertain latent points: exact for RBF kernels, Monte Carlo otherwise."""
from __future__ import annotations

import numpy as np
import pytest
from gp_helpers import paired_views

from rehabgp.errors import DataError
from rehabgp.models import SharedGPLVM


def _model(**kwargs) -> SharedGPLVM:
    return SharedGPLVM(latent_dim=2, max_iter=15, **kwargs).fit(paired_views(30), back_view="human")


def _inputs(model: SharedGPLVM, scale: float) -> tuple[np.ndarray, np.ndarray]:
    mean = model.X_train[::5] + 0.05
    rng = np.random.default_rng(0)
    A = scale * rng.standard_normal((len(mean), 2, 2))
    return mean, A @ A.transpose(0, 2, 1) + 1e-3 * scale * np.eye(2)


def _monte_carlo(model: SharedGPLVM, mean: np.ndarray, cov: np.ndarray, n: int = 4000) -> np.ndarray:
    rng = np.random.default_rng(1)
    chol = np.linalg.cholesky(cov)
    draws = mean[None] + np.einsum("tij,stj->sti", chol, rng.standard_normal((n, *mean.shape)))
    return model.predict("robot", draws.reshape(-1, 2))[0].reshape(n, len(mean), -1).mean(0)


@pytest.mark.parametrize("kwargs", [{}, {"kernel": {"name": "rbf", "ard": True}}, {"inducing": 8}])
def test_exact_expectation_matches_monte_carlo_for_rbf(kwargs):
    model = _model(**kwargs)
    mean, cov = _inputs(model, 0.3)
    exact = model.predict_expected("robot", mean, cov)
    mc = _monte_carlo(model, mean, cov)
    spread = model.predict("robot", model.X_train)[0].std()
    assert np.abs(exact - mc).max() < 0.05 * spread
    # with no uncertainty it is the ordinary posterior mean
    np.testing.assert_allclose(model.predict_expected("robot", mean, 0.0 * cov), model.predict("robot", mean)[0],
                               rtol=1e-9, atol=1e-9)


def test_other_kernels_take_the_seeded_monte_carlo_path():
    model = _model(kernel="matern52")
    mean, cov = _inputs(model, 0.2)
    a = model.predict_expected("robot", mean, cov, n_samples=256, seed=3)
    np.testing.assert_array_equal(a, model.predict_expected("robot", mean, cov, n_samples=256, seed=3))
    assert np.abs(a - _monte_carlo(model, mean, cov)).max() < 0.1 * model.predict("robot", model.X_train)[0].std()


def test_uncertain_prediction_rejects_bad_shapes():
    model = _model()
    with pytest.raises(DataError, match="covariances"):
        model.predict_expected("robot", np.zeros((3, 2)), np.zeros((3, 2)))
    with pytest.raises(DataError):
        model.predict_expected("robot", np.zeros((3, 3)), np.zeros((3, 3, 3)))
