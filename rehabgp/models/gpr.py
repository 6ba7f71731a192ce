"""Exact GP regression (frame-wise human -> robot), the no-latent-space baseline.

Independent outputs share one kernel (Pyro's, ARD over the inputs by default) and one
noise variance, fitted by L-BFGS on the log marginal likelihood; data are standardised.
"""
from __future__ import annotations

from typing import Any

import numpy as np
import torch
from pyro.contrib.gp.parameterized import Parameterized
from pyro.nn.module import PyroParam
from torch.distributions import constraints

from rehabgp.errors import ConfigError, DataError
from rehabgp.models.kernels import make_kernel
from rehabgp.models.linalg import cholesky_with_jitter, gaussian_log_marginal, guarded_loss

__all__ = ["GPRegressor"]


class GPRegressor(Parameterized):
    """``y = f(x) + e`` with ``f ~ GP(0, k)`` per output column.

    :param kernel: kernel name (see :func:`~rehabgp.models.kernels.make_kernel`).
    :param ard: one lengthscale per input dimension.
    :param noise: initial noise variance (standardised units).
    :param max_iter: L-BFGS iterations.
    """

    def __init__(self, kernel: str = "rbf", ard: bool = True, noise: float = 0.1, max_iter: int = 100,
                 max_points: int | None = 1500, seed: int = 0):
        super().__init__()
        self.kernel_name, self.ard, self.noise_init = kernel, bool(ard), float(noise)
        self.max_iter, self.max_points, self.seed = int(max_iter), max_points, int(seed)
        self._fitted = False

    def fit(self, X: Any, Y: Any) -> "GPRegressor":
        X, Y = np.asarray(X, dtype=np.float64), np.asarray(Y, dtype=np.float64)
        if X.ndim != 2 or Y.ndim != 2 or X.shape[0] != Y.shape[0]:
            raise DataError(f"GP regression needs paired (N, D) arrays, got {X.shape} and {Y.shape}")
        if self.max_points and X.shape[0] > self.max_points:
            idx = np.linspace(0, X.shape[0] - 1, self.max_points).round().astype(int)
            X, Y = X[idx], Y[idx]
        self._xm, self._xs = X.mean(0), np.where(X.std(0) > 1e-8, X.std(0), 1.0)
        self._ym, self._ys = Y.mean(0), np.where(Y.std(0) > 1e-8, Y.std(0), 1.0)
        Xt = torch.as_tensor((X - self._xm) / self._xs)
        Yt = torch.as_tensor((Y - self._ym) / self._ys)
        init_ls = float(np.sqrt(X.shape[1]))
        self.kernel = make_kernel(self.kernel_name, input_dim=X.shape[1], lengthscale=init_ls, ard=self.ard)
        self.noise = PyroParam(torch.tensor(self.noise_init, dtype=torch.float64), constraints.greater_than(1e-6))
        params = [p for p in self.parameters() if p.requires_grad]
        opt = torch.optim.LBFGS(params, lr=1.0, max_iter=self.max_iter, line_search_fn="strong_wolfe",
                                tolerance_change=1e-9)
        eye = torch.eye(Xt.shape[0], dtype=torch.float64)

        # kernel.forward, not kernel(...): a PyroModule call syncs its parameters with Pyro's global
        # param store by name, so two regressors in one process would share (and clash on) them
        def closure() -> torch.Tensor:
            opt.zero_grad()
            return guarded_loss(lambda: -gaussian_log_marginal(self.kernel.forward(Xt) + self.noise * eye, Yt,
                                                               "gp_regression"), params)

        opt.step(closure)
        with torch.no_grad():
            L, _ = cholesky_with_jitter(self.kernel.forward(Xt) + self.noise * eye, "gp_regression")
            self._X, self._L, self._alpha = Xt, L, torch.cholesky_solve(Yt, L)
        self._fitted = True
        return self

    def predict(self, X: Any) -> tuple[np.ndarray, np.ndarray]:
        """Mean and variance ``(M, D_out)`` in data units."""
        if not self._fitted:
            raise ConfigError("GPRegressor is not fitted")
        Xs = torch.as_tensor((np.asarray(X, dtype=np.float64) - self._xm) / self._xs)
        with torch.no_grad():
            Ks = self.kernel.forward(Xs, self._X)
            mean = (Ks @ self._alpha).numpy()
            v = torch.linalg.solve_triangular(self._L, Ks.T, upper=False)
            var = (self.kernel.forward(Xs, diag=True) - (v ** 2).sum(0)).clamp_min(0).numpy()
        return mean * self._ys + self._ym, var[:, None] * self._ys ** 2
