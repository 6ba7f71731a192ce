"""Where a sparse fit starts: its back constraint follows the exact warm start's latent points, its inducing inputs
are the k-means centres of those points, and ``inducing="auto"`` chooses M from the number of frames."""
from __future__ import annotations

import pytest
import torch
from gp_helpers import paired_views

from rehabgp.errors import ConfigError
from rehabgp.models import SharedGPLVM
from rehabgp.models.gplvm import SPARSE_BACK_CENTRES, SPARSE_WARM_RIDGE
from rehabgp.models.sparse import AUTO_MAX, AUTO_MIN, inducing_points, kmeans
from rehabgp.models.training import exact_warm_start


@pytest.fixture(scope="module")
def warm():
    views = paired_views(160)
    model = SharedGPLVM(latent_dim=2, max_iter=30, inducing=12, back_centres=40, warm_start=60)
    X, exact, _ = exact_warm_start(model, views, "human", 30)
    return model, views, X, exact


def _layout_error(model: SharedGPLVM, X: torch.Tensor) -> float:
    with torch.no_grad():
        return float(((model._latent_train() - X) ** 2).mean().sqrt() / X.std())


def test_the_sparse_back_constraint_starts_on_the_warm_starts_layout(warm):
    model, views, X, _ = warm
    model.build(views, back_view="human", initial_latent=X)
    close = _layout_error(model, X)
    bc = model.back_constraints["human"]
    assert bc.centres.shape[0] == 40  # k-means centres of the back view, not every frame
    # the PCA start's ridge (1e-3) on the same 40 centres misses the layout by much more
    bc.initialise(model._Yback, X)
    model._phi_cache = None
    loose = _layout_error(model, X)
    assert close < 0.01 and close < 0.25 * loose
    assert SPARSE_WARM_RIDGE < 1e-6


def test_inducing_inputs_are_kmeans_of_the_back_projected_latent_points(warm):
    model, views, X, _ = warm
    model.build(views, back_view="human", initial_latent=X)
    expected = kmeans(X, 12, seed=model.seed + 1)
    for view in model.views.values():
        torch.testing.assert_close(view.Z.detach(), expected, rtol=0, atol=0)
    # a PCA start (no warm start) takes its centres from the PCA latent points instead
    cold = SharedGPLVM(latent_dim=2, inducing=12, back_centres=40, warm_start=None).build(views, "human")
    assert not torch.allclose(cold.views["robot"].Z.detach(), expected)


def test_auto_chooses_more_inducing_points_where_they_are_cheap():
    assert inducing_points(1000, "auto") == 192
    assert inducing_points(4000, "auto") == 96
    assert inducing_points(16000, "auto") == inducing_points(100000, "auto") == AUTO_MIN
    assert inducing_points(500, "auto") == AUTO_MAX
    assert inducing_points(30, "auto") == 30  # never more than the frames
    assert inducing_points(1000, 64) == 64 and inducing_points(1000, None) is None
    ms = [inducing_points(n, "auto") for n in (300, 1000, 2000, 4000, 8000, 64000)]
    assert ms == sorted(ms, reverse=True)


def test_auto_resolves_at_each_fit_and_survives_a_model_file(tmp_path):
    views = paired_views(40)
    model = SharedGPLVM(latent_dim=2, max_iter=5, inducing="auto").fit(views, back_view="human")
    assert model.config()["inducing"] == "auto" and model.is_sparse
    assert {v.num_inducing for v in model.views.values()} == {40}
    assert model.back_constraints["human"].centres.shape[0] == min(40, SPARSE_BACK_CENTRES)
    path = tmp_path / "auto.pt"
    model.save(path)
    loaded = SharedGPLVM.load(path)
    assert loaded.inducing == "auto" and loaded.views["robot"].num_inducing == 40
    X = model.X_train[:5]
    torch.testing.assert_close(torch.as_tensor(loaded.predict("robot", X)[0]),
                               torch.as_tensor(model.predict("robot", X)[0]), rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("inducing", ["many", "", [3], 0, True])
def test_a_bad_inducing_setting_is_a_config_error(inducing):
    with pytest.raises(ConfigError):
        SharedGPLVM(inducing=inducing)
