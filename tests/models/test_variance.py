"""The fast predictive variance: within its stated tolerance of the exact one, exact where its bound says so."""
from __future__ import annotations

import numpy as np
import pytest
from gp_helpers import paired_views

import rehabgp.models.inference as inference
from rehabgp.models import SharedGPLVM
from rehabgp.models.variance import VARIANCE_TOL, LowRankVariance


def rbf(A: np.ndarray, B: np.ndarray, lengthscale: float = 0.7) -> np.ndarray:
    r2 = ((A[:, None, :] - B[None, :, :]) ** 2).sum(-1)
    return np.exp(-0.5 * r2 / lengthscale ** 2)


@pytest.fixture(scope="module")
def problem():
    rng = np.random.default_rng(3)
    X = rng.uniform(-3.0, 3.0, (400, 2))
    noise = 0.02
    L = np.linalg.cholesky(rbf(X, X) + noise * np.eye(len(X)))
    queries = np.concatenate([X[::7], X[::11] + 0.1 * rng.standard_normal((37, 2)),  # training, nearby
                              rng.uniform(-3.5, 3.5, (60, 2)), rng.uniform(8.0, 12.0, (10, 2))])  # inside, far
    return X, L, noise, queries


def exact_form(L: np.ndarray, Ks: np.ndarray) -> np.ndarray:
    v = np.linalg.solve(L, Ks.T)
    return (v * v).sum(0)


@pytest.mark.parametrize("tol", [1e-6, 1e-4])
def test_the_truncated_form_is_within_its_tolerance_below_the_exact_one(problem, tol):
    X, L, noise, queries = problem
    quad = LowRankVariance(L, noise, tol)
    assert 0 < quad.rank < len(X) // 2  # the eigenpairs really are truncated
    Ks = rbf(queries, X)
    err = exact_form(L, Ks) - quad(Ks)
    assert err.max() <= tol and err.min() >= -1e-10
    assert np.abs(err).max() > 1e-12  # not computed exactly everywhere


def test_a_row_outside_the_kept_eigenvectors_is_computed_exactly(problem):
    X, L, noise, _ = problem
    quad = LowRankVariance(L, noise, 1e-6)
    rows = np.random.default_rng(0).standard_normal((3, len(X)))  # no kernel row: a large dropped part
    np.testing.assert_allclose(quad(rows), exact_form(L, rows), rtol=1e-10)


def test_a_zero_tolerance_is_exact_and_far_points_read_no_factor(problem):
    X, L, noise, queries = problem
    Ks = rbf(queries, X)
    exact = LowRankVariance(L, noise, 0.0)
    assert exact.rank == 0
    np.testing.assert_allclose(exact(Ks), exact_form(L, Ks), rtol=1e-10, atol=1e-14)
    far = rbf(queries[-10:], X)
    assert np.all(LowRankVariance(L, noise, 1e-6)(far) == 0.0)  # ||k||^2 / s^2 is under the tolerance there


def test_the_models_variance_stays_within_the_documented_tolerance_of_the_torch_path():
    views = paired_views(400)
    model = SharedGPLVM(latent_dim=2, max_iter=15).fit(views, back_view="human")
    query = np.concatenate([views["human"][::13] + 0.03, views["human"][5:6] + 3.0])
    X = model.latent({"human": query})
    mean, var = model.predict("robot", X)
    quad = model.views["robot"]._small_batch_arrays()["quad"]
    assert 0 < quad.rank < 200
    before = inference.SMALL_BATCH
    inference.SMALL_BATCH = 0
    try:
        mean_t, var_t = model.predict("robot", X)
    finally:
        inference.SMALL_BATCH = before
    np.testing.assert_allclose(mean, mean_t, rtol=1e-9, atol=1e-9)
    signal = float(model.views["robot"].kernel.variance.detach())
    scale = model._stds["robot"].numpy() ** 2
    err = (var - var_t) / scale  # standardised units
    # never under the torch path's variance but for the rounding of the two: the lower end of the dropped part
    # added brings the form within rounding of the exact one, and a form k^T K^-1 k computed in float64 is only
    # known to about N eps ||K^-1|| ||k||^2 (||K^-1|| <= 1 / floor)
    arrays = model.views["robot"]._small_batch_arrays()
    Ks = rbf_rows(X, arrays)
    rounding = len(arrays["X"]) * np.finfo(float).eps * (Ks * Ks).sum(1) / quad.floor
    assert err.max() <= VARIANCE_TOL * signal
    assert (err.min(1) >= -rounding).all() and rounding.max() < 1e-8


def rbf_rows(X: np.ndarray, arrays: dict) -> np.ndarray:
    """The kernel rows ``k(x, X_train)`` the fast variance reads, from its own cached arrays."""
    from rehabgp.models.fused import kernel_vector

    r2 = np.maximum(arrays["x2"][None, :] - 2.0 * X @ arrays["X"].T + (X * X).sum(1, keepdims=True), 0.0)
    return kernel_vector(arrays["kind"], r2, arrays["variance"], arrays["lengthscale"])


def test_points_the_first_tier_leaves_wide_read_the_second_before_the_factor(problem, monkeypatch):
    X, L, noise, queries = problem
    quad = LowRankVariance(L, noise, 1e-6)
    assert 0 < quad.first < quad.rank  # two tiers of eigenvectors
    Ks = rbf(np.concatenate([queries, X[::3] + 0.05]), X)
    tiers, exact_rows = [], []
    tier, exact = quad._tier, quad.exact
    monkeypatch.setattr(quad, "_tier", lambda K, kk, rows, cut: tiers.append(len(K)) or tier(K, kk, rows, cut))
    monkeypatch.setattr(quad, "exact", lambda K: exact_rows.append(len(K)) or exact(K))
    err = exact_form(L, Ks) - quad(Ks)
    assert len(tiers) == 2 and 0 < tiers[1] < tiers[0]  # some points needed the second tier, not all
    assert sum(exact_rows) < tiers[1]  # and it settled most of them without the factor
    assert err.max() <= 1e-6 and err.min() >= -1e-10
