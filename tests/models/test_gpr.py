"""The GP-regression baseline: fits a smooth map, and regressors in one process stay independent."""
from __future__ import annotations

import numpy as np
import pytest

from rehabgp.errors import ConfigError, DataError
from rehabgp.models.gpr import GPRegressor


def _data(n: int, d: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    X = rng.uniform(-1, 1, (n, d))
    Y = np.c_[np.sin(3 * X[:, 0]), X[:, -1] ** 2] + 0.01 * rng.standard_normal((n, 2))
    return X, Y


def test_regression_recovers_a_smooth_function_on_held_out_points():
    X, Y = _data(80, 3, 0)
    Xs, Ys = _data(50, 3, 1)
    mean, var = GPRegressor(max_iter=60).fit(X, Y).predict(Xs)
    assert mean.shape == Ys.shape and var.shape == Ys.shape and np.all(var >= 0)
    assert np.sqrt(np.mean((mean - Ys) ** 2)) < 0.1 * Ys.std()


def test_two_regressors_of_different_input_sizes_do_not_share_hyperparameters():
    """Pyro modules called through ``__call__`` share parameters by name in Pyro's param store."""
    X1, Y1 = _data(40, 5, 0)
    X2, Y2 = _data(40, 2, 1)
    first = GPRegressor(max_iter=20).fit(X1, Y1)
    second = GPRegressor(max_iter=20).fit(X2, Y2)
    assert first.kernel.lengthscale.shape == (5,) and second.kernel.lengthscale.shape == (2,)
    assert first.predict(X1[:3])[0].shape == (3, 2) and second.predict(X2[:3])[0].shape == (3, 2)


def test_bad_input_is_refused():
    with pytest.raises(DataError):
        GPRegressor().fit(np.zeros((5, 2)), np.zeros((4, 1)))
    with pytest.raises(ConfigError):
        GPRegressor().predict(np.zeros((1, 2)))
