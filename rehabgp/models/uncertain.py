"""GP prediction at an uncertain input: the expected posterior mean under ``x ~ N(mu, Sigma)``.

For a squared-exponential kernel ``k(x, x') = s^2 exp(-(x - x')^T L^-1 (x - x') / 2`` with
``L = diag(l^2)`` the expectation is exact (Girard et al. 2003; Deisenroth's moment matching):

    E[k(x, x_i)] = s^2 |I + L^-1 Sigma|^-1/2 exp(-(mu - x_i)^T (L + Sigma)^-1 (mu - x_i) / 2)

and the expected mean is ``sum_i E[k(x, x_i)] alpha_i``. Other kernels are served by Monte Carlo.
"""
from __future__ import annotations

import torch
from pyro.contrib.gp import kernels as gpk

from rehabgp.models.kernels import reads_all_inputs

__all__ = ["expected_rbf_mean", "is_squared_exponential"]


def is_squared_exponential(kernel: object) -> bool:
    """Whether ``kernel`` is Pyro's RBF (isotropic or ARD) over all its input dimensions."""
    return type(kernel) is gpk.RBF and reads_all_inputs(kernel)


def expected_rbf_mean(support: torch.Tensor, alpha: torch.Tensor, variance: torch.Tensor, lengthscale: torch.Tensor,
                      mean: torch.Tensor, cov: torch.Tensor) -> torch.Tensor:
    """``E[k(x, support) alpha]`` for ``x ~ N(mean_t, cov_t)`` at each of ``T`` inputs.

    :param support: ``(N, Q)`` the points the posterior mean is a kernel sum over.
    :param alpha: ``(N, D)`` their weights.
    :param variance: the kernel variance ``s^2``.
    :param lengthscale: a scalar or ``(Q,)`` lengthscales.
    :param mean: ``(T, Q)`` input means.
    :param cov: ``(T, Q, Q)`` input covariances.
    :return: ``(T, D)``.
    """
    Q = support.shape[1]
    lam = (lengthscale.reshape(-1) ** 2).expand(Q)
    eye = torch.eye(Q, dtype=mean.dtype, device=mean.device)
    sym = 0.5 * (cov + cov.transpose(-1, -2))
    A = torch.diag_embed(lam).expand_as(sym) + sym                     # L + Sigma_t
    chol = torch.linalg.cholesky(A)
    diff = mean[:, None, :] - support[None, :, :]                      # (T, N, Q)
    solved = torch.cholesky_solve(diff.transpose(1, 2), chol)          # (T, Q, N)
    quad = (diff.transpose(1, 2) * solved).sum(1)                      # (T, N)
    det = torch.linalg.det(eye + sym / lam)                            # |I + L^-1 Sigma_t| (same as Sigma L^-1)
    q = variance * det.clamp_min(1e-300).rsqrt()[:, None] * torch.exp(-0.5 * quad)
    return q @ alpha
