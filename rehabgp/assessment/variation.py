"""How correct repetitions vary about the ideal pose: a low-rank covariance learnt from the demonstrations.

Correct repetitions of one exercise differ from each other mostly along one direction at each
moment of the movement (a larger or smaller movement, a joint reached a little earlier), not
isotropically. Along the ideal's timeline, the demonstrations' whitened residuals about the ideal
pose give, at each frame, their principal direction ``u`` and the variance ``lam`` along it
(outer products pooled over a window of neighbouring frames, so that few demonstrations give a
stable direction). A repetition's whitened residual ``z`` is then scored under the covariance
``I + tolerance * lam * u u^T``: its component along the direction correct repetitions take is
discounted, its component across it (a shape the demonstrations never show) is not.
"""
from __future__ import annotations

from typing import Sequence

import numpy as np

__all__ = ["principal_variation", "tolerant_distance"]


def principal_variation(residuals: Sequence[np.ndarray], indices: Sequence[np.ndarray], n: int,
                        width: float = 0.05) -> tuple[np.ndarray, np.ndarray]:
    """The demonstrations' main direction of variation along the ideal's timeline.

    :param residuals: per demonstration, ``(T_i, d)`` whitened residuals about the ideal pose.
    :param indices: per demonstration, ``(T_i,)`` fractional ideal index of each of its frames.
    :param n: the ideal's number of frames.
    :param width: the pooling window's Gaussian standard deviation, a fraction of ``n``.
    :return: ``(u, lam)``: ``(n, d)`` unit directions and ``(n,)`` mean squared residual along them.
    """
    d = residuals[0].shape[1]
    outer = np.zeros((n, d, d))
    count = np.zeros(n)
    for r, index in zip(residuals, indices):
        bins = np.clip(np.rint(index).astype(int), 0, n - 1)
        np.add.at(outer, bins, r[:, :, None] * r[:, None, :])
        np.add.at(count, bins, 1.0)
    sigma = max(float(width) * n, 1.0)
    grid = np.arange(n, dtype=np.float64)
    kernel = np.exp(-0.5 * ((grid[:, None] - grid[None, :]) / sigma) ** 2)
    pooled = np.einsum("jk,kab->jab", kernel, outer) / np.maximum(kernel @ count, 1e-12)[:, None, None]
    values, vectors = np.linalg.eigh(pooled)
    return vectors[:, :, -1], np.maximum(values[:, -1], 0.0)


def tolerant_distance(z: np.ndarray, u: np.ndarray, lam: np.ndarray, tolerance: float) -> np.ndarray:
    """``(T,)`` mean squared whitened residual with the part along ``u`` discounted.

    The squared Mahalanobis distance of ``z`` ``(T, d)`` under ``I + tolerance * lam u u^T``
    (``u`` ``(T, d)``, ``lam`` ``(T,)`` at each frame's matched ideal frame), over ``d``.
    """
    along = np.einsum("td,td->t", z, u)
    inflated = float(tolerance) * lam
    return ((z ** 2).sum(axis=1) - along ** 2 * inflated / (1.0 + inflated)) / z.shape[1]
