"""Back constraints: latent points as a function of observations, X = h(Y; W).

Lawrence & Quinonero-Candela (2006): instead of free latent points, the latent
coordinates are a smooth function of the back-constrained view, so a new pose maps
straight to the latent space and nearby poses stay nearby.
"""
from __future__ import annotations

import torch
from pyro.contrib.gp.parameterized import Parameterized
from torch import nn

__all__ = ["RBFBackConstraint", "median_bandwidth"]


def median_bandwidth(Y: torch.Tensor, max_points: int = 2000) -> float:
    """The median pairwise distance of (a subsample of) the rows of ``Y``."""
    if Y.shape[0] > max_points:
        idx = torch.linspace(0, Y.shape[0] - 1, max_points).long().to(Y.device)  # the CPU's rounding
        Y = Y[idx]
    d = torch.cdist(Y, Y)
    iu = torch.triu_indices(Y.shape[0], Y.shape[0], offset=1, device=Y.device)
    vals = d[iu[0], iu[1]]
    return float(vals.median()) if vals.numel() else 1.0


class RBFBackConstraint(Parameterized):
    """``h(Y) = K(Y, C) W + b`` with an RBF kernel of fixed bandwidth over centres ``C``.

    The centres are the (standardised) training points of the back-constrained view, or
    ``M`` of them for the sparse model; ``W`` is ``(M, Q)`` and ``b`` is ``(Q,)``.

    :param centres: ``(M, D)`` centres.
    :param latent_dim: ``Q``.
    :param bandwidth: RBF lengthscale ``l`` in ``exp(-|y - c|^2 / (2 l^2))``.
    """

    def __init__(self, centres: torch.Tensor, latent_dim: int, bandwidth: float):
        super().__init__()
        self.register_buffer("centres", centres.detach().clone().double())
        self.bandwidth = float(bandwidth)
        self.latent_dim = int(latent_dim)
        device = self.centres.device
        self.weights = nn.Parameter(torch.zeros(centres.shape[0], latent_dim, dtype=torch.float64, device=device))
        self.bias = nn.Parameter(torch.zeros(latent_dim, dtype=torch.float64, device=device))
        self.register_buffer("_c2", (self.centres ** 2).sum(-1))

    def features(self, Y: torch.Tensor) -> torch.Tensor:
        """``K(Y, C)``, ``(N, M)``."""
        y2 = (Y ** 2).sum(-1, keepdim=True)
        r2 = (y2 - 2.0 * Y @ self.centres.T + self._c2[None, :]).clamp_min(0.0)
        return torch.exp(-0.5 * r2 / self.bandwidth ** 2)

    def forward(self, Y: torch.Tensor) -> torch.Tensor:
        return self.features(Y) @ self.weights + self.bias

    def initialise(self, Y: torch.Tensor, X_target: torch.Tensor, ridge: float = 1e-3) -> None:
        """Least-squares weights so that ``h(Y) ~= X_target`` (e.g. a PCA initialisation)."""
        with torch.no_grad():
            Phi = self.features(Y)
            mean = X_target.mean(0)
            A = Phi.T @ Phi
            lam = ridge * A.diagonal().mean().clamp_min(1e-12)
            rhs = Phi.T @ (X_target - mean)
            W = torch.linalg.solve(A + lam * torch.eye(A.shape[0], dtype=A.dtype, device=A.device), rhs)
            self.weights.copy_(W)
            self.bias.copy_(mean)

    def copy(self) -> "RBFBackConstraint":
        """An independent constraint with the same centres, buffers and current weights."""
        other = RBFBackConstraint(self.centres, self.latent_dim, self.bandwidth)
        with torch.no_grad():
            other._c2.copy_(self._c2)  # bit-identical features to this constraint's, whatever set _c2
            other.weights.copy_(self.weights)
            other.bias.copy_(self.bias)
        return other
