"""The numpy path of ``latent`` and ``predict`` for a few points: the torch path's numbers, kept in step with the model."""
from __future__ import annotations

import numpy as np
import pytest
import torch
from gp_helpers import paired_views

import rehabgp.models.inference as inference
from rehabgp.models import SharedGPLVM


def both_paths(model, query, include_noise=False):
    fast = model.predict("robot", model.latent({"human": query}), include_noise=include_noise)
    before = inference.SMALL_BATCH
    inference.SMALL_BATCH = 0
    try:
        slow = model.predict("robot", model.latent({"human": query}), include_noise=include_noise)
    finally:
        inference.SMALL_BATCH = before
    return fast, slow


@pytest.mark.parametrize("kernel", ["rbf", "matern32", "matern52", "rq"])
def test_a_few_frames_get_the_torch_paths_mean_and_variance(kernel):
    views = paired_views(30)
    model = SharedGPLVM(latent_dim=2, kernel=kernel, max_iter=10).fit(views, back_view="human")
    query = views["human"][:5] + 0.05
    for noise in (False, True):
        (mu, var), (mu_t, var_t) = both_paths(model, query, noise)
        assert mu.shape == mu_t.shape and var.shape == var_t.shape
        np.testing.assert_allclose(mu, mu_t, rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(var, var_t, rtol=1e-7, atol=1e-10)
    one = model.predict("robot", model.latent({"human": query[0]}))  # a single frame as a vector
    np.testing.assert_allclose(one[0], mu_t[:1], rtol=1e-9, atol=1e-9)


def test_the_numpy_copies_follow_weights_changed_in_place():
    views = paired_views(30)
    model = SharedGPLVM(latent_dim=2, max_iter=10).fit(views, back_view="human")
    query = views["human"][:3]
    first = model.latent({"human": query})
    with torch.no_grad():  # as an adaptation step does to a back constraint
        model.back_constraints["human"].bias.add_(1.0)
    np.testing.assert_allclose(model.latent({"human": query}), first + 1.0, rtol=1e-12, atol=1e-12)
    refit = model.fit({k: v * 2.0 for k, v in views.items()}, back_view="human")
    (mu, _), (mu_t, _) = both_paths(refit, query * 2.0)
    np.testing.assert_allclose(mu, mu_t, rtol=1e-9, atol=1e-9)
