"""Cholesky with jitter retries and the Gaussian log marginal with its analytic gradient."""
from __future__ import annotations

import math

import numpy as np
import pytest
import torch

from rehabgp.errors import NumericalError
from rehabgp.models.gplvm import GPView
from rehabgp.models.kernels import make_kernel
from rehabgp.models.linalg import DEFAULT_JITTERS, cholesky, cholesky_with_jitter, gaussian_log_marginal


def spd(n: int, seed: int = 0) -> torch.Tensor:
    gen = torch.Generator().manual_seed(seed)
    A = torch.randn(n, n, generator=gen, dtype=torch.float64)
    return A @ A.T + 0.5 * torch.eye(n, dtype=torch.float64)


def rbf_matrix(X: torch.Tensor, lengthscale: float = 1.0) -> torch.Tensor:
    return torch.exp(-0.5 * torch.cdist(X, X) ** 2 / lengthscale ** 2)


# ---------------------------------------------------------------------- Cholesky recovery
def test_well_conditioned_matrix_needs_no_jitter():
    K = spd(6)
    L, jitter = cholesky_with_jitter(K, "robot")
    assert jitter == 0.0
    torch.testing.assert_close(L @ L.T, K)
    assert torch.all(torch.triu(L, 1) == 0)
    torch.testing.assert_close(cholesky(K), L)


def test_singular_kernel_matrix_from_duplicate_rows_succeeds_with_jitter():
    X = torch.linspace(0, 1, 8, dtype=torch.float64)[:, None]
    X = torch.cat([X, X[:3]])  # duplicate latent points, zero noise: rank-deficient K
    K = rbf_matrix(X, 0.5)
    assert int(torch.linalg.cholesky_ex(K).info) != 0
    L, jitter = cholesky_with_jitter(K, "human")
    assert jitter > 0.0 and jitter in DEFAULT_JITTERS
    scale = float(K.diagonal().mean())
    torch.testing.assert_close(L @ L.T, K + jitter * scale * torch.eye(len(X), dtype=K.dtype))


def test_near_singular_kernel_matrix_succeeds():
    X = torch.linspace(0, 1, 30, dtype=torch.float64)[:, None]
    K = rbf_matrix(X, 5.0)  # smooth kernel, dense points: numerically singular
    L, jitter = cholesky_with_jitter(K, "robot")
    assert torch.isfinite(L).all()
    assert jitter <= 1e-4


def test_log_marginal_of_singular_covariance_is_finite():
    X = torch.tensor([[0.0], [0.0], [1.0], [1.0], [2.0]], dtype=torch.float64)
    K = rbf_matrix(X)
    Y = torch.tensor([[1.0], [1.0], [-1.0], [-1.0], [0.5]], dtype=torch.float64)
    value = gaussian_log_marginal(K.clone().requires_grad_(True), Y, "robot")
    assert math.isfinite(float(value.detach()))
    value.backward()


@pytest.mark.parametrize("bad", [float("nan"), float("inf")])
def test_non_finite_matrix_raises_naming_the_view(bad):
    K = spd(4)
    K[1, 2] = K[2, 1] = bad
    with pytest.raises(NumericalError, match="'left_arm'.*NaN or inf"):
        cholesky_with_jitter(K, "left_arm")
    with pytest.raises(NumericalError, match="'left_arm'"):
        gaussian_log_marginal(K, torch.ones(4, 1, dtype=torch.float64), "left_arm")


def test_indefinite_matrix_raises_naming_the_view_and_the_jitters():
    K = torch.tensor([[1.0, 2.0, 0.0], [2.0, 1.0, 0.0], [0.0, 0.0, 1.0]], dtype=torch.float64)  # eigenvalue -1
    with pytest.raises(NumericalError) as info:
        cholesky_with_jitter(K, "spine")
    msg = str(info.value)
    assert "'spine'" in msg
    assert "0.01" in msg  # the largest jitter tried
    assert "1e-08" in msg  # and the others
    assert "positive definite" in msg


def test_custom_jitter_list_is_reported():
    K = -torch.eye(3, dtype=torch.float64)
    with pytest.raises(NumericalError, match=r"'v'.*jitter 0\.5.*tried 0\.1, 0\.5"):
        cholesky_with_jitter(K, "v", jitters=(0.1, 0.5))


def test_view_with_a_diverged_kernel_names_itself():
    kernel = make_kernel("rbf", input_dim=1)
    view = GPView("robot", torch.ones(3, 1, dtype=torch.float64), kernel)
    X = torch.tensor([[0.0], [float("nan")], [1.0]], dtype=torch.float64)
    with pytest.raises(NumericalError, match="'robot'"):
        view.log_marginal(X)
    with pytest.raises(NumericalError, match="'robot'"):
        view.condition(X)


# ---------------------------------------------------------------------- Gaussian log marginal
def test_log_marginal_equals_the_textbook_formula():
    K = spd(7, seed=1)
    gen = torch.Generator().manual_seed(2)
    Y = torch.randn(7, 3, generator=gen, dtype=torch.float64)
    Kn, Yn = K.numpy(), Y.numpy()
    N, D = Yn.shape
    expected = (-0.5 * np.trace(np.linalg.solve(Kn, Yn @ Yn.T)) - 0.5 * D * np.linalg.slogdet(Kn)[1]
                - 0.5 * N * D * math.log(2 * math.pi))
    assert float(gaussian_log_marginal(K, Y)) == pytest.approx(expected, rel=1e-12)
    mvn = torch.distributions.MultivariateNormal(torch.zeros(7, dtype=torch.float64), covariance_matrix=K)
    assert float(gaussian_log_marginal(K, Y)) == pytest.approx(float(mvn.log_prob(Y.T).sum()), rel=1e-12)


def test_analytic_gradient_passes_gradcheck():
    gen = torch.Generator().manual_seed(4)
    A = torch.randn(6, 6, generator=gen, dtype=torch.float64, requires_grad=True)
    Y = torch.randn(6, 2, generator=gen, dtype=torch.float64, requires_grad=True)

    def f(A: torch.Tensor, Y: torch.Tensor) -> torch.Tensor:
        # K depends on its parameters symmetrically, as every kernel matrix does
        K = A @ A.T + 0.5 * torch.eye(6, dtype=torch.float64)
        return gaussian_log_marginal(K, Y, "check")

    assert torch.autograd.gradcheck(f, (A, Y), eps=1e-6, atol=1e-6, rtol=1e-5)


def test_analytic_gradient_equals_autograd_through_the_factorisation():
    X = torch.linspace(-1, 1, 9, dtype=torch.float64)[:, None]
    gen = torch.Generator().manual_seed(5)
    Y = torch.randn(9, 3, generator=gen, dtype=torch.float64)
    log_ls = torch.tensor(-0.3, dtype=torch.float64, requires_grad=True)
    log_noise = torch.tensor(-2.0, dtype=torch.float64, requires_grad=True)

    def cov():
        return (torch.exp(-0.5 * torch.cdist(X, X) ** 2 / torch.exp(log_ls) ** 2)
                + torch.exp(log_noise) * torch.eye(9, dtype=torch.float64))

    ours = torch.autograd.grad(gaussian_log_marginal(cov(), Y), (log_ls, log_noise))
    mvn = torch.distributions.MultivariateNormal(torch.zeros(9, dtype=torch.float64), covariance_matrix=cov())
    reference = torch.autograd.grad(mvn.log_prob(Y.T).sum(), (log_ls, log_noise))
    for a, b in zip(ours, reference):
        torch.testing.assert_close(a, b, rtol=1e-9, atol=1e-10)
