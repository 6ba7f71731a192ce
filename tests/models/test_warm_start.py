"""The warm start (stages on subsamples of the frames) and the windowed stopping rule."""
from __future__ import annotations

import numpy as np
import pytest

from rehabgp.errors import ConfigError
from rehabgp.models import SharedGPLVM
from rehabgp.models.training import warm_stages


def curves(n: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, 1.0, n)
    X = np.stack([np.cos(3 * np.pi * t), np.sin(2 * np.pi * t)], 1)
    return np.tanh(X @ rng.normal(size=(2, 8))) + 0.05 * rng.normal(size=(n, 8))


@pytest.mark.parametrize("levels, expected", [(1, [500]), (2, [250, 500]), (5, [250, 500])])
def test_stages_halve_the_frames_down_to_the_minimum(levels, expected):
    m = SharedGPLVM(latent_dim=2, warm_levels=levels).build({"y": curves(1000)}, back_view="y")
    assert warm_stages(m) == expected  # 125 frames would be under WARM_START_MIN
    none = SharedGPLVM(latent_dim=2, warm_start=None, warm_levels=levels).build({"y": curves(1000)}, back_view="y")
    assert warm_stages(none) == []


def test_bad_warm_settings_are_config_errors():
    with pytest.raises(ConfigError, match="warm_levels"):
        SharedGPLVM(warm_levels=0)
    with pytest.raises(ConfigError, match="warm_iters"):
        SharedGPLVM(warm_iters=1.5)


def test_every_stage_is_spent_before_the_full_fit_and_the_window_stops_a_converged_fit():
    Y = curves(820)  # stages of 205 and 410 frames
    one = SharedGPLVM(latent_dim=2, max_iter=15, warm_levels=1).fit({"y": Y}, back_view="y")
    two = SharedGPLVM(latent_dim=2, max_iter=15, warm_levels=2).fit({"y": Y}, back_view="y")
    assert one.fit_result.warm_evaluations > 0 and two.fit_result.warm_evaluations > one.fit_result.warm_evaluations
    # a loose tolerance: the objective barely moves over 10 iterations long before 500 are spent
    loose = SharedGPLVM(latent_dim=2, max_iter=500, tol=1e-3, warm_start=None).fit({"y": Y[::4]}, back_view="y")
    assert loose.fit_result.converged and loose.fit_result.iterations < 500
    assert "10 iterations" in loose.fit_message
