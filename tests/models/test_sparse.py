"""The sparse (inducing-point, VFE) variant: its bound against numpy, the exact model it reduces to, its
gradients, its back constraint over M centres, prediction, configuration and model files."""
from __future__ import annotations

import math

import numpy as np
import pytest
import torch
from gp_helpers import objective_differences, paired_views

from rehabgp.errors import ConfigError
from rehabgp.models import SharedGPLVM
from rehabgp.models.sparse import SparseGPView, kmeans
from rehabgp.models.views import GPView


def rbf(A, B, variance, lengthscale):
    d2 = ((A[:, None, :] - B[None, :, :]) ** 2).sum(-1)
    return variance * np.exp(-0.5 * d2 / lengthscale ** 2)


def numpy_vfe(X, Y, Z, variance, lengthscale, noise, jitter):
    """``log N(Y | 0, Qff + s2 I) - D/(2 s2) tr(Kff - Qff)`` summed over columns, densely in numpy."""
    N, D = Y.shape
    Kuu = rbf(Z, Z, variance, lengthscale) + jitter * np.eye(len(Z))
    Kuf = rbf(Z, X, variance, lengthscale)
    Qff = Kuf.T @ np.linalg.solve(Kuu, Kuf)
    C = Qff + noise * np.eye(N)
    _, logdet = np.linalg.slogdet(C)
    fit = -0.5 * np.trace(np.linalg.solve(C, Y @ Y.T)) - 0.5 * D * logdet - 0.5 * N * D * math.log(2 * math.pi)
    return fit - 0.5 * D / noise * (N * variance - np.trace(Qff))


@pytest.fixture(scope="module")
def sparse_fit():
    views = paired_views(40)
    model = SharedGPLVM(latent_dim=2, max_iter=20, inducing=8).fit(views, back_view="human")
    return model, views


def test_bound_matches_a_dense_numpy_computation(sparse_fit):
    model, _ = sparse_fit
    X = model.X_train
    for name, view in model.views.items():
        assert isinstance(view, SparseGPView) and view.num_inducing == 8
        Z = view.Z.detach().numpy()
        v, l = float(view.kernel.variance.detach()), float(view.kernel.lengthscale.detach())
        jitter = 1e-6 * v
        expected = numpy_vfe(X, view.Y.numpy(), Z, v, l, float(view.noise.detach()), jitter)
        with torch.no_grad():
            assert float(view.log_marginal(torch.as_tensor(X))) == pytest.approx(expected, rel=1e-7)
    assert model.log_likelihood() == pytest.approx(-float(model.objective().detach()), rel=1e-12)


def test_bound_is_below_the_exact_marginal_and_equals_it_with_every_point_inducing():
    views = paired_views(25)
    exact = SharedGPLVM(latent_dim=2, max_iter=5).fit(views, back_view="human")
    X = torch.as_tensor(exact.X_train)
    for name, gp in exact.views.items():
        exact_value = float(gp.log_marginal(X).detach())
        for Z, rel in ((X[::5], None), (X, 1e-3)):
            sparse = SparseGPView(name, gp.Y, gp.kernel, Z, noise=float(gp.noise.detach()))
            with torch.no_grad():
                bound = float(sparse.log_marginal(X))
            assert bound <= exact_value + 1e-6
            if rel is not None:  # Z = X: Q_ff = K_ff (up to the K_uu jitter)
                assert bound == pytest.approx(exact_value, rel=rel)


def test_gradients_match_central_finite_differences(sparse_fit):
    model, _ = sparse_fit
    named = [(n, p) for n, p in model.named_parameters() if p.requires_grad]
    assert {"views.human.Z", "views.robot.Z", "back_constraints.human.weights"} <= {n for n, _ in named}
    model.zero_grad()
    model.objective().backward()
    h = 1e-6
    for name, p in named:
        analytic = p.grad.detach().reshape(-1).numpy().copy()
        picks = range(min(p.numel(), 4))
        for i, numeric in zip(picks, objective_differences(model, p, picks, h)):
            assert analytic[i] == pytest.approx(numeric, rel=1e-4, abs=1e-4), name


def test_back_constraint_centres_and_inducing_inputs(sparse_fit):
    model, views = sparse_fit
    # max(M, 256) centres by default, at most every frame
    assert tuple(model.back_constraints["human"].centres.shape) == (40, 3)
    few = SharedGPLVM(latent_dim=2, inducing=8, back_centres=12).build(views, back_view="human")
    assert tuple(few.back_constraints["human"].centres.shape) == (12, 3)
    assert tuple(few._train_features().shape) == (40, 12)  # N x centres features: no N x N matrix
    assert tuple(few.views["robot"].Z.shape) == (8, 2)


def test_kmeans_is_deterministic_and_covers_clusters():
    rng = np.random.default_rng(0)
    blobs = np.concatenate([rng.normal(c, 0.05, size=(30, 2)) for c in ((0, 0), (3, 0), (0, 3))])
    X = torch.as_tensor(blobs)
    a, b = kmeans(X, 3, seed=1), kmeans(X, 3, seed=1)
    torch.testing.assert_close(a, b)
    found = sorted(map(tuple, np.round(a.numpy()).astype(int).tolist()))
    assert found == [(0, 0), (0, 3), (3, 0)]
    assert kmeans(X[:4], 10).shape == (4, 2)


def test_sparse_prediction_tracks_the_data_and_the_exact_model():
    views = paired_views(60)
    exact = SharedGPLVM(latent_dim=2, max_iter=60).fit(views, back_view="human")
    sparse = SharedGPLVM(latent_dim=2, max_iter=60, inducing=20).fit(views, back_view="human")
    err = {}
    for name, m in (("exact", exact), ("sparse", sparse)):
        mean, var = m.predict("robot", m.latent({"human": views["human"]}))
        assert np.all(var > 0)
        err[name] = float(np.sqrt(((mean - views["robot"]) ** 2).mean()))
    assert err["sparse"] < 0.1 * views["robot"].std()
    assert err["sparse"] < 1.5 * err["exact"] + 0.5


def test_full_covariance_and_samples_work_for_the_sparse_view(sparse_fit):
    model, _ = sparse_fit
    X = model.X_train[:6]
    mean, cov = model.predict("robot", X, full_cov=True)
    assert cov.shape == (6, 6) and np.allclose(cov, cov.T, atol=1e-10)
    _, var = model.predict("robot", X)
    std2 = model._stds["robot"].numpy() ** 2
    np.testing.assert_allclose(np.diag(cov)[:, None] * std2, var, rtol=1e-6, atol=1e-9)
    assert model.sample("robot", X, n_samples=3).shape == (3, 6, 2)


def test_round_trip_keeps_inducing_inputs_and_predictions(tmp_path, sparse_fit):
    model, views = sparse_fit
    path = tmp_path / "sparse.pt"
    model.save(path)
    loaded = SharedGPLVM.load(path)
    assert loaded.inducing == 8 and isinstance(loaded.views["robot"], SparseGPView)
    torch.testing.assert_close(loaded.views["robot"].Z, model.views["robot"].Z, rtol=0, atol=0)
    X = loaded.latent({"human": views["human"][:7]})
    np.testing.assert_array_equal(X, model.latent({"human": views["human"][:7]}))
    for a, b in zip(loaded.predict("robot", X), model.predict("robot", X)):
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("kwargs", [{"inducing": 0}, {"inducing": -3}, {"inducing": True}, {"back_centres": 0}])
def test_bad_sparse_config_is_refused(kwargs):
    with pytest.raises(ConfigError):
        SharedGPLVM(**kwargs)


def test_body_part_model_selects_the_sparse_variant_by_config():
    from gp_helpers import BODY_PARTS, body_part_data

    from rehabgp.models import BodyPartModel

    human, robot = body_part_data()
    model = BodyPartModel(BODY_PARTS, {"latent_dim": 2, "max_iter": 5, "inducing": 6}, human_view="therapist",
                          robot_view="robot", human_dim=6, robot_names=["a", "b", "c", "d"]).fit(human, robot)
    assert all(isinstance(v, SparseGPView) for part in model.parts.values() for v in part.views.values())
    mean, var = model.map_to_robot(human)
    assert mean.shape == (20, 4) and np.isfinite(mean).all()


def test_a_sparse_fit_starts_from_the_exact_model_on_a_subsample():
    from rehabgp.models.training import SPARSE_WARM_MAX, exact_warm_start, sparse_warm_frames

    views = paired_views(120)
    model = SharedGPLVM(latent_dim=2, max_iter=30, inducing=10, warm_start=40)
    model.build(views, back_view="human")
    assert sparse_warm_frames(model, 120) == 40
    assert sparse_warm_frames(SharedGPLVM(inducing=10, warm_start=0.5), 10 ** 6) == SPARSE_WARM_MAX
    assert sparse_warm_frames(SharedGPLVM(inducing=10, warm_start=0.5), 300) == 0  # under WARM_START_MIN
    assert sparse_warm_frames(SharedGPLVM(inducing=10, warm_start=5000), 6000) == 3000  # at most N / 2
    assert sparse_warm_frames(SharedGPLVM(inducing=10, warm_start=None), 120) == 0
    assert sparse_warm_frames(SharedGPLVM(warm_start=0.5), 120) == 0  # the exact model warms up its own way
    X, exact, evaluations = exact_warm_start(model, views, "human", 30)
    assert X.shape == (120, 2) and evaluations > 0 and exact.inducing is None
    assert exact.X_train.shape == (40, 2)  # fitted on the subsample, X is every frame through its back constraint
    model.build(views, back_view="human", initial_latent=X)
    model._adopt_hyperparameters(exact)
    for name in ("human", "robot"):
        assert float(model.views[name].kernel.lengthscale.detach()) == pytest.approx(
            float(exact.views[name].kernel.lengthscale.detach()))
        assert float(model.views[name].noise.detach()) == pytest.approx(float(exact.views[name].noise.detach()))
    warm = SharedGPLVM(latent_dim=2, max_iter=30, inducing=10, warm_start=40).fit(views, back_view="human")
    cold = SharedGPLVM(latent_dim=2, max_iter=30, inducing=10, warm_start=None).fit(views, back_view="human")
    assert warm.fit_result.warm_evaluations > 0 and cold.fit_result.warm_evaluations == 0


def test_more_frames_than_max_exact_frames_fit_the_sparse_model(caplog, tmp_path):
    """inducing=None past max_exact_frames: the sparse model with inducing='auto', said in a warning and kept in
    the model file; at or under it, or with max_exact_frames=None, the exact model. The switch belongs to the fit:
    the configuration keeps inducing=None, and the same model refitted on fewer frames is exact again."""
    import logging

    from rehabgp.models.sparse import inducing_points

    views = paired_views(60)
    with caplog.at_level(logging.WARNING, logger="rehabgp.models.gplvm"):
        model = SharedGPLVM(latent_dim=2, max_iter=5, max_exact_frames=50).fit(views, back_view="human")
    assert model.is_sparse and model.fit_inducing == "auto" and model.config()["inducing"] is None
    assert isinstance(model.views["human"], SparseGPView)
    assert model.views["human"].Z.shape[0] == inducing_points(60, "auto")
    assert "60 training frames is more than max_exact_frames=50" in caplog.text
    path = tmp_path / "m.pt"
    model.save(path)
    loaded = SharedGPLVM.load(path)
    assert loaded.is_sparse and isinstance(loaded.views["human"], SparseGPView)
    np.testing.assert_allclose(loaded.predict("robot", loaded.X_train[:5])[0],
                               model.predict("robot", model.X_train[:5])[0], rtol=1e-10, atol=1e-10)
    refit = model.fit({k: v[:40] for k, v in views.items()}, back_view="human")
    assert not refit.is_sparse and type(refit.views["human"]) is GPView
    for kept in (SharedGPLVM(latent_dim=2, max_iter=5, max_exact_frames=60),
                 SharedGPLVM(latent_dim=2, max_iter=5, max_exact_frames=None)):
        assert not kept.fit(views, back_view="human").is_sparse and kept.config()["inducing"] is None
    with pytest.raises(ConfigError, match="max_exact_frames"):
        SharedGPLVM(max_exact_frames=0)
