"""A GP mapping from the shared latent space to one observation space (a view of :class:`SharedGPLVM`)."""
from __future__ import annotations

from typing import Any

import numpy as np
import torch
from pyro.contrib.gp.parameterized import Parameterized
from pyro.nn.module import PyroParam
from torch import nn
from torch.distributions import constraints

from rehabgp.errors import ConfigError
from rehabgp.models import variance
from rehabgp.models.device import to_numpy
from rehabgp.models.fused import fused_kind, kernel_vector
from rehabgp.models.kernels import hyper_log_prior, make_prior
from rehabgp.models.linalg import cholesky_with_jitter, gaussian_log_marginal
from rehabgp.models.variance import LowRankVariance

__all__ = ["GPView"]


class GPView(Parameterized):
    """One observation space's GP mapping from the shared latent space.

    :param name: the view's name (for errors).
    :param Y: ``(N, D)`` standardised training targets.
    :param kernel: a Pyro kernel over the latent space.
    :param noise: initial noise variance (standardised units).
    :param noise_constraint: constraint of the noise variance (default ``> 1e-6``).
    :param noise_prior: optional prior on the noise variance.
    """

    def __init__(self, name: str, Y: torch.Tensor, kernel: nn.Module, noise: float = 0.1,
                 noise_constraint: constraints.Constraint | None = None, noise_prior: Any = None):
        super().__init__()
        self.name = name
        self.register_buffer("Y", Y)
        self.kernel = kernel
        self.noise = PyroParam(torch.tensor(float(noise), dtype=torch.float64, device=Y.device),
                               noise_constraint or constraints.greater_than(1e-6))
        self.noise_prior = None if noise_prior is None else make_prior(noise_prior)
        self._cache: tuple[torch.Tensor, torch.Tensor, torch.Tensor] | None = None

    @property
    def dim(self) -> int:
        return int(self.Y.shape[1])

    def _k(self, X: torch.Tensor, Z: torch.Tensor | None = None, diag: bool = False) -> torch.Tensor:
        # ``forward``, not ``__call__``: a PyroModule call syncs its parameters with Pyro's global
        # param store by name ("kernel.variance"), which would make every view of every model in
        # the process share (and freeze) one set of kernel hyperparameters.
        return self.kernel.forward(X, Z, diag=diag)

    def covariance(self, X: torch.Tensor) -> torch.Tensor:
        K = self._k(X)
        return K + self.noise * torch.eye(X.shape[0], dtype=X.dtype, device=X.device)

    def log_marginal(self, X: torch.Tensor) -> torch.Tensor:
        """``log N(Y | 0, K(X) + s^2 I)`` summed over the ``D`` independent columns."""
        return gaussian_log_marginal(self.covariance(X), self.Y, self.name)

    def log_prior(self) -> torch.Tensor:
        return hyper_log_prior(self.kernel, self.noise, self.noise_prior)

    def condition(self, X: torch.Tensor) -> None:
        """Cache the factorisation at the training latent points for prediction."""
        with torch.no_grad():
            L, _ = cholesky_with_jitter(self.covariance(X), self.name)
            alpha = torch.cholesky_solve(self.Y, L)
        self._cache = (X.detach(), L, alpha)
        self._small = None

    def _small_batch_arrays(self) -> dict[str, Any] | None:
        """Numpy copies of what a prediction at a few points needs (the variance's factor,
        :class:`~rehabgp.models.variance.LowRankVariance`), made on first use; ``None`` where the kernel is not one
        the numpy path evaluates."""
        if getattr(self, "_small", None) is None:
            kind = fused_kind(self.kernel)
            if kind is None or self._cache is None:
                return None
            X, L, alpha = self._cache
            with torch.no_grad():
                signal, noise = float(self.kernel.variance.detach()), float(self.noise.detach())
                self._small = {"kind": kind, "X": to_numpy(X).copy(), "x2": to_numpy((X * X).sum(1)),
                               "alpha": to_numpy(alpha).copy(), "variance": signal,
                               "quad": LowRankVariance(to_numpy(L), noise, variance.VARIANCE_TOL * signal),
                               "lengthscale": float(self.kernel.lengthscale.detach().reshape(-1)[0]),
                               "noise": noise}
        return self._small

    def predict_small(self, Xs: np.ndarray, include_noise: bool = False) -> tuple[np.ndarray, np.ndarray] | None:
        """:meth:`predict` (mean and variance, standardised units) in numpy, for a few points: no torch call, the
        mean exact, the variance within :data:`~rehabgp.models.variance.VARIANCE_TOL` x the signal variance of the
        exact one; ``None`` where the kernel is not covered."""
        arrays = self._small_batch_arrays()
        if arrays is None:
            return None
        r2 = np.maximum(arrays["x2"][None, :] - 2.0 * Xs @ arrays["X"].T + (Xs * Xs).sum(1, keepdims=True), 0.0)
        Ks = kernel_vector(arrays["kind"], r2, arrays["variance"], arrays["lengthscale"])
        mean = Ks @ arrays["alpha"]
        var = np.maximum(arrays["variance"] - arrays["quad"](Ks), 0.0)
        return mean, var + arrays["noise"] if include_noise else var

    def mean_support(self) -> tuple[torch.Tensor, torch.Tensor]:
        """``(X, alpha)``: the posterior mean is ``k(x, X) alpha`` (standardised units)."""
        if self._cache is None:
            raise ConfigError(f"view {self.name!r} is not conditioned: fit the model first")
        return self._cache[0], self._cache[2]

    def predict(self, Xs: torch.Tensor, full_cov: bool = False, include_noise: bool = False, grad: bool = False
                ) -> tuple[torch.Tensor, torch.Tensor]:
        """Posterior mean ``(M, D)`` and variance ``(M,)`` (or covariance ``(M, M)``), standardised units.

        :param grad: keep the graph from ``Xs`` (to differentiate with respect to the inputs, e.g. latent points
            refined on the view: :mod:`rehabgp.models.refine`); without it nothing is recorded.
        """
        if self._cache is None:
            raise ConfigError(f"view {self.name!r} is not conditioned: fit the model first")
        X, L, alpha = self._cache
        with torch.set_grad_enabled(grad):
            Ks = self._k(Xs, X)
            mean = Ks @ alpha
            v = torch.linalg.solve_triangular(L, Ks.T, upper=False)
            if full_cov:
                cov = self._k(Xs) - v.T @ v
                if include_noise:
                    cov = cov + self.noise * torch.eye(Xs.shape[0], dtype=Xs.dtype, device=Xs.device)
                return mean, cov
            var = self._k(Xs, diag=True) - (v ** 2).sum(0)
            var = var.clamp_min(0.0)
            if include_noise:
                var = var + self.noise
            return mean, var
