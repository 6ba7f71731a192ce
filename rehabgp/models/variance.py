"""The predictive variance's quadratic form ``k*^T K^-1 k*`` at a few points, fast and with a guaranteed error.

The exact form reads an ``N x N`` factor per call (32 MB at ``N`` = 2,000): memory-bound at milliseconds.
:class:`LowRankVariance` keeps the eigenpairs ``(mu_i, u_i)`` of ``K = K_f + s^2 I`` whose ``mu_i`` exceed
``s^2 + lambda_c`` and, per point, the kept part ``sum_kept (u_i^T k*)^2 / mu_i``. The dropped part is at
least ``||P k*||^2 / (s^2 + lambda_c)`` and at most ``||P k*||^2 / s^2`` (``P`` the projection onto the dropped
eigenvectors, each with ``s^2 <= mu_i <= s^2 + lambda_c``), and ``||P k*||^2 = ||k*||^2 - sum_kept (u_i^T k*)^2``
costs nothing more: the lower end is added (the form never exceeds the exact one, so the variance is never
under it), and a point whose interval is wider than the tolerance is computed exactly (a triangular solve with
the Cholesky factor). A point far from the
training points (``||k*||^2 / s^2`` under the tolerance: the RBF's compact support in practice) needs no product.
At a training point ``u_i^T k_j = lambda_i u_ij``, so with ``lambda_c^3 / s^4 = tol`` the interval is within the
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
        self.W: np.ndarray | None = None  # (rank, N): u_i^T / sqrt(mu_i), the largest mu_i first
        self.mu = np.zeros(0)
        # Two tiers. At a training point ||P k_j||^2 <= cut^2, so the dropped part's interval is at most
        # cut^3 / floor^2 wide there with the first tier's cut (cut^3 = tol floor^2), and at most cut^2 / floor with
        # the second's (cut^2 = tol floor: a bound of [0, ||P k||^2 / floor] would be within the tolerance too).
        # Every point reads the first tier's eigenvectors; one whose interval is too wide, the second's as well;
        # one still too wide, the Cholesky factor.
        #: (first tier's cut, second's): the larger, then the smaller
        self.cuts = tuple(sorted((float(np.cbrt(self.tol * self.floor ** 2)), float(np.sqrt(self.tol * self.floor))),
                                 reverse=True))
        self.first = 0
        if self.tol > 0.0 and self.floor > 0.0:
            coarse, fine = self.cuts
            K = self.L @ self.L.T
            mu, U = scipy.linalg.eigh(K, subset_by_value=(self.floor + fine, np.inf), driver="evr")
            if mu.size < n // 2:  # otherwise the exact form reads no more than the factor would
                order = np.argsort(-mu, kind="stable")
                self.mu = mu[order]
                self.W = np.ascontiguousarray((U[:, order] / np.sqrt(self.mu)).T)
                self.first = int((self.mu > self.floor + coarse).sum())

    @property
    def rank(self) -> int:
        """Eigenpairs kept, both tiers (0: every near point is computed exactly)."""
        return int(self.mu.size)

    def exact(self, Ks: np.ndarray) -> np.ndarray:
        """The exact form of each row of ``Ks`` ``(M, N)``."""
        v = scipy.linalg.solve_triangular(self.L, Ks.T, lower=True, check_finite=False)
        return (v * v).sum(0)

    def _tier(self, Ks: np.ndarray, kk: np.ndarray, rows: slice, cut: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(kept, dropped, wide)`` after the eigenvectors ``rows``: the kept part, ``||P k||^2`` beyond them (``kk``
        the same before them) and whether the dropped part's interval (eigenvalues within ``floor + cut``) is wider
        than the tolerance."""
        w = Ks @ self.W[rows].T
        w2 = w * w
        dropped = np.maximum(kk - w2 @ self.mu[rows], 0.0)
        return w2.sum(1), dropped, dropped * (cut / (self.floor * (self.floor + cut))) > self.tol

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
        # the dropped part lies in [||P k||^2 / (floor + cut), ||P k||^2 / floor]: its lower end is added, so the form
        # stays at or below the exact one (the variance at or above it)
        coarse, fine = self.cuts
        kept, dropped, wide = self._tier(Ks[near], kk[near], slice(0, self.first), coarse)
        out[near] = kept + dropped / (self.floor + coarse)
        loose = near[wide]
        if loose.size and self.rank > self.first:
            more, dropped, wide = self._tier(Ks[loose], dropped[wide], slice(self.first, None), fine)
            out[loose] = kept[near.searchsorted(loose)] + more + dropped / (self.floor + fine)
            loose = loose[wide]
        if loose.size:
            out[loose] = self.exact(Ks[loose])
        return out
