"""The demonstrations' low-rank variation: its direction is found, a deviation along it is discounted, across it not."""
from __future__ import annotations

import numpy as np
import pytest

from rehabgp.assessment.variation import principal_variation, tolerant_distance


def _demos(rng, n=60, d=6, along=None):
    """Three demonstrations whose residuals vary along one known direction per frame (plus unit noise)."""
    t = np.linspace(0, 1, n)
    along = along if along is not None else np.column_stack([np.cos(np.pi * t), np.sin(np.pi * t),
                                                            np.zeros((n, d - 2))])
    residuals = [a * 6.0 * along + 0.3 * rng.normal(size=(n, d)) for a in (-1.0, 0.2, 0.9)]
    return residuals, [np.arange(n, dtype=float)] * 3, along


def test_the_direction_and_its_variance_are_recovered():
    rng = np.random.default_rng(0)
    residuals, indices, along = _demos(rng)
    u, lam = principal_variation(residuals, indices, 60, width=0.02)
    assert u.shape == (60, 6) and lam.shape == (60,)
    np.testing.assert_allclose(np.linalg.norm(u, axis=1), 1.0)
    assert np.abs(np.einsum("td,td->t", u, along)).min() > 0.95  # the sign of an eigenvector is free
    expected = np.mean([(6.0 * a) ** 2 for a in (-1.0, 0.2, 0.9)])
    assert np.median(lam) == pytest.approx(expected, rel=0.2)


def test_along_is_discounted_across_is_not():
    rng = np.random.default_rng(1)
    residuals, indices, along = _demos(rng)
    u, lam = principal_variation(residuals, indices, 60, width=0.02)
    across = np.column_stack([np.zeros((60, 2)), np.ones((60, 1)), np.zeros((60, 3))])
    big = 8.0
    plain_along = tolerant_distance(big * along, u, lam, 0.0)
    assert plain_along == pytest.approx(np.full(60, big ** 2 / 6))  # no tolerance: the mean squared residual
    assert tolerant_distance(big * along, u, lam, 4.0).max() < 0.1 * plain_along.min()
    np.testing.assert_allclose(tolerant_distance(big * across, u, lam, 4.0), big ** 2 / 6, rtol=0.02)
    # more tolerance never raises a score
    z = rng.normal(size=(60, 6)) * 3
    assert np.all(tolerant_distance(z, u, lam, 25.0) <= tolerant_distance(z, u, lam, 4.0) + 1e-12)
