"""The PCA start of a shared GP-LVM fit."""
from __future__ import annotations

import numpy as np
import torch

from rehabgp.models.initialisation import pca_latent


def views(n=120, seed=0):
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, 2.0 * np.pi, n)
    base = np.stack([np.cos(t), np.sin(2 * t)], 1)
    human = base @ rng.normal(size=(2, 9)) + 0.01 * rng.normal(size=(n, 9))
    robot = np.stack([t, t ** 2], 1) @ rng.normal(size=(2, 4))
    return {"human": torch.as_tensor(human), "robot": torch.as_tensor(robot)}


def test_unit_variance_and_a_sign_that_does_not_depend_on_the_data_sign():
    data = views()
    X = pca_latent(data, 2, seed=0)
    assert X.shape == (120, 2) and X.dtype == torch.float64
    np.testing.assert_allclose(X.std(0).numpy(), 1.0, rtol=1e-12)
    flipped = pca_latent({k: -v for k, v in data.items()}, 2, seed=0)
    np.testing.assert_allclose(flipped.numpy(), X.numpy(), atol=1e-10)


def test_only_and_weights_choose_what_the_components_describe():
    data = views()
    own = pca_latent(data, 2, seed=0, only="human")
    np.testing.assert_allclose(own.numpy(), pca_latent({"human": data["human"]}, 2, seed=0).numpy(), atol=1e-12)
    # a view weighted far above the other takes the components over
    heavy = pca_latent(data, 2, seed=0, view_weights={"robot": 1e6})
    robot_only = pca_latent({"robot": data["robot"]}, 2, seed=0)
    corr = abs(np.corrcoef(heavy[:, 0].numpy(), robot_only[:, 0].numpy())[0, 1])
    assert corr > 0.999
    assert abs(np.corrcoef(pca_latent(data, 2, seed=0)[:, 0].numpy(), robot_only[:, 0].numpy())[0, 1]) < corr


def test_more_latent_dimensions_than_data_ones_get_small_seeded_noise():
    data = {"y": torch.as_tensor(np.random.default_rng(1).normal(size=(50, 1)))}
    X = pca_latent(data, 3, seed=4)
    assert X.shape == (50, 3) and torch.isfinite(X).all()
    np.testing.assert_allclose(pca_latent(data, 3, seed=4).numpy(), X.numpy())


def test_a_restart_is_another_seeded_start_near_the_first():
    data = views()
    first, again = pca_latent(data, 2, seed=0, restart=1), pca_latent(data, 2, seed=0, restart=1)
    np.testing.assert_array_equal(first.numpy(), again.numpy())
    base = pca_latent(data, 2, seed=0)
    assert not np.allclose(first.numpy(), base.numpy())
    assert not np.allclose(first.numpy(), pca_latent(data, 2, seed=0, restart=2).numpy())
    np.testing.assert_allclose(first.std(0).numpy(), 1.0, rtol=1e-12)
