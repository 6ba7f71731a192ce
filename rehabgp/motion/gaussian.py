"""Batched full-covariance Gaussian densities and the EM steps of :class:`~rehabgp.motion.gmm.GaussianMixture`.

Cholesky factors with jitter retries, their inverses, log densities of points under every component, the
E- and M-steps through the points' second moments, k-means labels for the initialisation, and a row-wise
``logsumexp`` (also read by :mod:`rehabgp.motion.gmr`).
"""
from __future__ import annotations

import math

import numpy as np
from scipy.linalg.lapack import dtrtri

from rehabgp.errors import NumericalError

__all__ = ["cholesky_factors", "inverse_factors", "log_gauss", "log_gauss_diff", "logsumexp_rows", "EMMoments",
           "kmeans_labels"]

_LOG_2PI = math.log(2.0 * math.pi)
# A component whose effective number of points falls below this fraction of the data is
# dropped (its mean would be 0/0); its weight is then so small that removing it changes
# the log-likelihood by float noise only.
_COLLAPSE_FRACTION = 1e-10
_KMEANS_ITERS = 50
#: ``exp`` of a float64 under this is 0.0 exactly: ``e^-746`` is less than half the smallest subnormal (``2^-1075 ~=
#: e^-745.13``), so any exp within an ulp rounds it to zero. The E-step skips those, most of its entries at many
#: components (each frame is near a few of them only), and writes the zeros itself
_EXP_ZERO_BELOW = -746.0


def cholesky_factors(covariances: np.ndarray) -> np.ndarray:
    """Batched lower Cholesky factors; escalating jitter only if a factor fails."""
    try:
        return np.linalg.cholesky(covariances)
    except np.linalg.LinAlgError:
        pass
    chol = np.empty_like(covariances)
    eye = np.eye(covariances.shape[-1])
    for k, cov in enumerate(covariances):
        scale = max(float(np.trace(cov)) / cov.shape[0], np.finfo(float).tiny)
        for jitter in (0.0, 1e-12, 1e-10, 1e-8, 1e-6):
            try:
                chol[k] = np.linalg.cholesky(cov + jitter * scale * eye)
                break
            except np.linalg.LinAlgError:
                continue
        else:
            raise NumericalError(
                f"covariance of mixture component {k} is not positive definite; use reg_covar > 0 or fewer components"
            )
    return chol


def logsumexp_rows(a: np.ndarray, keepdims: bool = False) -> np.ndarray:
    """``log(sum(exp(a), axis=1))`` of a real 2-D array, with SciPy's ``logsumexp`` arithmetic to the last bit.

    The maxima of each row are taken out of the sum (``log1p`` of the rest over their count, plus the log of
    the count, plus the maximum) exactly as ``scipy.special.logsumexp`` does since SciPy 1.15, without its
    array-API dispatch, which cost ten times the arithmetic on the small arrays EM evaluates thousands of times.
    """
    a_max = a.max(axis=1, keepdims=True)
    at_max = a == a_max
    m = at_max.sum(axis=1, keepdims=True, dtype=a.dtype)
    with np.errstate(invalid="ignore"):  # rows whose maximum is infinite: replaced below, as SciPy does
        s = np.exp(np.where(at_max, -np.inf, a) - a_max).sum(axis=1, keepdims=True, dtype=a.dtype)
    s = np.where(s == 0, s, s / m)
    out = np.log1p(s) + np.log(m) + a_max
    bad = ~np.isfinite(out)
    if bad.any():
        with np.errstate(divide="ignore", over="ignore"):
            out = np.where(bad, np.log(np.exp(a).sum(axis=1, keepdims=True)), out)
    return out if keepdims else out[:, 0]


def inverse_factors(chol: np.ndarray) -> np.ndarray:
    """Batched inverses of lower Cholesky factors, so that ``z = (x - mu) @ inv_L.T`` whitens.

    LAPACK's triangular inverse, then one matrix product per component, rather than
    ``scipy.linalg.solve_triangular`` on all points: its many-right-hand-side path costs
    milliseconds per call when OpenBLAS threads compete for few cores.
    """
    out = np.empty_like(chol)
    for k, factor in enumerate(chol):
        out[k], info = dtrtri(factor, lower=1)
        if info != 0:
            raise NumericalError(f"Cholesky factor of component {k} is singular")
    return np.tril(out)


class EMMoments:
    """EM's two steps for all components at once, through the points' second moments ``x x^T`` (computed once per
    fit): the M-step's sums are one ``(K, N) x (N, D^2)`` product, and the E-step's Mahalanobis distances
    ``<x x^T, P_k> - 2 x^T P_k mu_k + mu_k^T P_k mu_k`` (``P_k`` the precision) two products, instead of a pass
    over ``(K, N, D)`` deviations per step. Responsibilities are ``(K, N)``: their sums over components run along
    long rows. Meant for centred points (:meth:`GaussianMixture._fit_k`)."""

    def __init__(self, X: np.ndarray):
        n, d = X.shape
        self.X = X
        self.outer = (X[:, :, None] * X[:, None, :]).reshape(n, d * d)
        self.X_t = np.ascontiguousarray(X.T)
        self.outer_t = np.ascontiguousarray(self.outer.T)

    def m_step(self, resp: np.ndarray, reg: np.ndarray):
        """Weights, means, covariances and their factors from ``(K, N)`` responsibilities."""
        n, d = self.X.shape
        nk = resp.sum(axis=1)
        keep = nk >= _COLLAPSE_FRACTION * n
        if not keep.all():
            resp, nk = resp[keep], nk[keep]
        mu = (resp @ self.X) / nk[:, None]
        second = (resp @ self.outer).reshape(-1, d, d) / nk[:, None, None]
        cov = second - mu[:, :, None] * mu[:, None, :]
        cov = 0.5 * (cov + np.swapaxes(cov, 1, 2))
        cov[:, np.arange(d), np.arange(d)] += reg
        return nk / nk.sum(), mu, cov, cholesky_factors(cov)

    def e_step(self, w: np.ndarray, mu: np.ndarray, chol: np.ndarray) -> tuple[np.ndarray, float]:
        """``(K, N)`` responsibilities and the total log-likelihood."""
        k, d = mu.shape
        inv_chol = inverse_factors(chol)
        precision = np.swapaxes(inv_chol, 1, 2) @ inv_chol
        p_mu = np.einsum("kij,kj->ki", precision, mu)
        maha = precision.reshape(k, d * d) @ self.outer_t
        maha -= 2.0 * (p_mu @ self.X_t)
        maha += (mu * p_mu).sum(axis=1)[:, None]
        np.maximum(maha, 0.0, out=maha)
        half_logdet = np.log(np.diagonal(chol, axis1=1, axis2=2)).sum(axis=1)
        maha *= -0.5
        maha += (np.log(w) - half_logdet - 0.5 * d * _LOG_2PI)[:, None]
        top = maha.max(axis=0)
        maha -= top
        zero = maha < _EXP_ZERO_BELOW  # their exp is 0.0 (see _EXP_ZERO_BELOW); NaNs still go through exp
        resp = np.exp(maha, out=maha, where=~zero)
        np.copyto(resp, 0.0, where=zero)
        total = resp.sum(axis=0)
        resp /= total
        return resp, float((np.log(total) + top).sum())


def log_gauss_diff(diff: np.ndarray, chol: np.ndarray) -> np.ndarray:
    """(N, K) log densities from the ``(K, N, D)`` deviations of each point from each mean and the factors."""
    d = diff.shape[2]
    inv_chol = inverse_factors(chol)
    half_logdet = np.log(np.diagonal(chol, axis1=1, axis2=2)).sum(axis=1)
    z = np.matmul(diff, np.swapaxes(inv_chol, 1, 2))
    maha = np.einsum("knd,knd->nk", z, z)
    return -0.5 * maha - (half_logdet + 0.5 * d * _LOG_2PI)


def log_gauss(X: np.ndarray, means: np.ndarray, chol: np.ndarray) -> np.ndarray:
    """(N, K) log densities of each point under each component, from Cholesky factors."""
    return log_gauss_diff(X[None, :, :] - means[:, None, :], chol)


def kmeans_labels(X: np.ndarray, k: int, rng: np.random.Generator) -> np.ndarray:
    """Labels of k-means (k-means++ seeding, Lloyd iterations) on standardised columns."""
    std = X.std(axis=0)
    Z = (X - X.mean(axis=0)) / np.where(std > 0, std, 1.0)
    n = Z.shape[0]
    centres = np.empty((k, Z.shape[1]))
    centres[0] = Z[rng.integers(n)]
    d2 = ((Z - centres[0]) ** 2).sum(axis=1)
    for j in range(1, k):
        total = d2.sum()
        # all remaining points coincide with a centre: any choice is as good
        idx = rng.integers(n) if total <= 0 else rng.choice(n, p=d2 / total)
        centres[j] = Z[idx]
        d2 = np.minimum(d2, ((Z - centres[j]) ** 2).sum(axis=1))
    labels = None
    for _ in range(_KMEANS_ITERS):
        dist = ((Z[:, None, :] - centres[None]) ** 2).sum(axis=2)
        new = dist.argmin(axis=1)
        if labels is not None and np.array_equal(new, labels):
            break
        labels = new
        for j in range(k):
            members = labels == j
            if members.any():
                centres[j] = Z[members].mean(axis=0)
    return labels
