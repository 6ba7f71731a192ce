"""The predictive variance's quadratic form ``k*^T K^-1 k*`` at a few points, fast and with a guaranteed error.

The exact form reads an ``N x N`` factor per call (32 MB at ``N`` = 2,000): memory-bound at milliseconds.
:class:`LowRankVariance` keeps the eigenpairs ``(mu_i, u_i)`` of ``K = K_f + s^2 I`` whose ``mu_i`` exceed
``s^2 + lambda_c`` and, per point, the kept part ``sum_kept (u_i^T k*)^2 / mu_i``. The dropped part is at
least 0 and at most ``||P k*||^2 / s^2`` (``P`` the projection onto the dropped eigenvectors, each with
``mu_i >= s^2``), and ``||P k*||^2 = ||k*||^2 - sum_kept (u_i^T k*)^2`` costs nothing more: a point whose bound
exceeds the tolerance is computed exactly (a triangular solve with the Cholesky factor). A point far from the
training points (``||k*||^2 / s^2`` under the tolerance: the RBF's compact support in practice) needs no product.
At a training point ``u_i^T k_j = lambda_i u_ij``, so with ``lambda_c^2 / s^2 = tol`` the bound is within the
tolerance there: the exact fallback is for points unlike the training ones.
"""
from __future__ import annotations

import numpy as np
import scipy.linalg

__all__ = ["VARIANCE_TOL", "LowRankVariance"]

#: the largest error of the fast predictive variance, as a fraction of the kernel's signal variance
#: (standardised units); ``0`` makes every point exact
VARIANCE_TOL = 1e-6


class LowRankVariance:
    """``k*^T K^-1 k*`` for rows ``k*`` of kernel values, within ``tol`` of the exact value.

    :param L: lower Cholesky factor of ``K = K_f + s^2 I`` (jitter included), ``(N, N)``.
    :param floor: a lower bound of ``K``'s eigenvalues: the noise variance ``s^2``.
    :param tol: the absolute error allowed on the quadratic form (``>= 0``).
    """

    def __init__(self, L: np.ndarray, floor: float, tol: float):
        self.L = np.ascontiguousarray(L, dtype=np.float64)
        self.floor = float(floor)
        self.tol = float(tol)
        n = self.L.shape[0]
        self.W: np.ndarray | None = None  # (rank, N): u_i^T / sqrt(mu_i)
        self.mu = np.zeros(0)
        if self.tol > 0.0 and self.floor > 0.0:
            cut = np.sqrt(self.tol * self.floor)
            K = self.L @ self.L.T
            mu, U = scipy.linalg.eigh(K, subset_by_value=(self.floor + cut, np.inf), driver="evr")
            if mu.size < n // 2:  # otherwise the exact form reads no more than the factor would
                self.mu = mu
                self.W = np.ascontiguousarray((U / np.sqrt(mu)).T)

    @property
    def rank(self) -> int:
        """Eigenpairs kept (0: every near point is computed exactly)."""
        return int(self.mu.size)

    def exact(self, Ks: np.ndarray) -> np.ndarray:
        """The exact form of each row of ``Ks`` ``(M, N)``."""
        v = scipy.linalg.solve_triangular(self.L, Ks.T, lower=True, check_finite=False)
        return (v * v).sum(0)

    def __call__(self, Ks: np.ndarray) -> np.ndarray:
        """``(M,)`` quadratic forms of the rows of ``Ks``: each at most ``tol`` below the exact one (rounding aside)."""
        kk = np.einsum("ij,ij->i", Ks, Ks)
        out = np.zeros(Ks.shape[0])
        near = np.flatnonzero(kk > self.tol * self.floor)  # elsewhere the form is at most kk / floor <= tol
        if near.size == 0:
            return out
        if self.W is None:
            out[near] = self.exact(Ks[near])
            return out
        w = Ks[near] @ self.W.T
        w2 = w * w
        out[near] = w2.sum(1)
        bound = (kk[near] - w2 @ self.mu) / self.floor
        loose = near[bound > self.tol]
        if loose.size:
            out[loose] = self.exact(Ks[loose])
        return out
