"""The shared back-constrained GP-LVM against direct numpy computations, and its contracts."""
from __future__ import annotations

import math

import numpy as np
import pytest
import torch
from gp_helpers import fitted_gplvm, objective_differences, paired_views

from rehabgp.models import SharedGPLVM


# ---------------------------------------------------------------------- numpy reference
def standardise(Y: np.ndarray, mode: str = "column") -> np.ndarray:
    """Centre each column; divide by each column's std (``column``) or by one scale per view (``view``:
    the root mean column variance)."""
    std = Y.std(0, ddof=1)
    if mode == "view":
        std = np.full_like(std, np.sqrt(np.mean(std ** 2)))
    return (Y - Y.mean(0)) / std


def mode_of(model: SharedGPLVM) -> str:
    return getattr(model, "standardise", "column")


def rbf(A: np.ndarray, B: np.ndarray, variance: float, lengthscale: float) -> np.ndarray:
    d2 = ((A[:, None, :] - B[None, :, :]) ** 2).sum(-1)
    return variance * np.exp(-0.5 * d2 / lengthscale ** 2)


def median_pairwise(Y: np.ndarray) -> float:
    iu = np.triu_indices(len(Y), 1)
    return float(np.median(np.linalg.norm(Y[:, None] - Y[None], axis=-1)[iu]))


def numpy_latent(model: SharedGPLVM, Y_back: np.ndarray) -> np.ndarray:
    """``X = K_bc(Y_b, C) W + b`` with the training points as centres, in numpy."""
    Yb = standardise(Y_back, mode_of(model))
    bc = model.back_constraints[model.back_view]
    W = bc.weights.detach().numpy()
    b = bc.bias.detach().numpy()
    return rbf(Yb, Yb, 1.0, bc.bandwidth) @ W + b


def numpy_log_marginal(model: SharedGPLVM, views: dict[str, np.ndarray]) -> float:
    """``sum_v [-1/2 tr(K_v^-1 Y_v Y_v^T) - D_v/2 log|K_v| - N D_v/2 log 2pi]``."""
    X = numpy_latent(model, views[model.back_view])
    total = 0.0
    for name, Y in views.items():
        view = model.views[name]
        Ys = standardise(Y, mode_of(model))
        N, D = Ys.shape
        variance, lengthscale = float(view.kernel.variance.detach()), float(view.kernel.lengthscale.detach())
        K = rbf(X, X, variance, lengthscale) + float(view.noise.detach()) * np.eye(N)
        _, logdet = np.linalg.slogdet(K)
        total += -0.5 * np.trace(np.linalg.solve(K, Ys @ Ys.T)) - 0.5 * D * logdet - 0.5 * N * D * math.log(2 * np.pi)
    return total


# ---------------------------------------------------------------------- likelihood and gradients
def test_objective_equals_numpy_joint_log_marginal(gplvm):
    model, views = gplvm
    # the hyperparameters of the two views were learned separately
    kh, kr = model.views["human"].kernel, model.views["robot"].kernel
    assert float(kh.lengthscale.detach()) != float(kr.lengthscale.detach())
    bandwidth = median_pairwise(standardise(views["human"], mode_of(model)))
    assert model.back_constraints["human"].bandwidth == pytest.approx(bandwidth)
    expected = numpy_log_marginal(model, views)
    with torch.no_grad():
        assert -float(model.objective()) == pytest.approx(expected, rel=1e-10, abs=1e-9)
    assert model.log_likelihood() == pytest.approx(expected, rel=1e-10, abs=1e-9)
    assert model.fit_result.log_likelihood == pytest.approx(expected, rel=1e-10, abs=1e-9)


def test_objective_matches_numpy_at_perturbed_parameters():
    model, views = fitted_gplvm(max_iter=3)
    gen = torch.Generator().manual_seed(3)
    with torch.no_grad():
        for p in model.parameters():
            p.add_(0.3 * torch.randn(p.shape, generator=gen, dtype=p.dtype))
        value = -float(model.objective())
    assert value == pytest.approx(numpy_log_marginal(model, views), rel=1e-10, abs=1e-9)


@pytest.mark.parametrize("mode", ["view", "column"])
def test_objective_matches_numpy_in_every_standardisation(mode):
    import inspect

    if "standardise" not in inspect.signature(SharedGPLVM).parameters:
        pytest.skip("this SharedGPLVM has no standardise option")
    views = paired_views()
    model = SharedGPLVM(latent_dim=2, max_iter=3, standardise=mode).fit(views)
    assert model.log_likelihood() == pytest.approx(numpy_log_marginal(model, views), rel=1e-10, abs=1e-9)
    np.testing.assert_allclose(model.X_train, numpy_latent(model, views["human"]), rtol=1e-9, atol=1e-10)


def test_gradients_match_central_finite_differences():
    model, _ = fitted_gplvm(max_iter=4)
    named = [(n, p) for n, p in model.named_parameters() if p.requires_grad]
    names = {n for n, _ in named}
    # every learnable part is there: back-constraint weights and bias, both views' kernels and noises
    for expected in ("back_constraints.human.weights", "back_constraints.human.bias",
                     "views.human.kernel.lengthscale_unconstrained", "views.robot.kernel.lengthscale_unconstrained",
                     "views.human.kernel.variance_unconstrained", "views.robot.kernel.variance_unconstrained",
                     "views.human.noise_unconstrained", "views.robot.noise_unconstrained"):
        assert expected in names
    model.zero_grad()
    model.objective().backward()
    h = 1e-5
    for name, p in named:
        analytic = p.grad.detach().clone().reshape(-1).numpy()
        numeric = objective_differences(model, p, range(p.numel()), h)
        np.testing.assert_allclose(analytic, numeric, rtol=1e-4, atol=1e-5, err_msg=name)


def test_fit_improves_the_objective():
    views = paired_views()
    model = SharedGPLVM(latent_dim=2).build(views, back_view="human")
    with torch.no_grad():
        start = float(model.objective())
    fitted = SharedGPLVM(latent_dim=2, max_iter=10).fit(views, back_view="human")
    assert -fitted.log_likelihood() < start - 1.0
    assert fitted.fit_result.iterations >= 1 and fitted.fit_result.evaluations >= fitted.fit_result.iterations


def test_adam_optimizer_decreases_the_objective():
    model = SharedGPLVM(latent_dim=2, optimizer="adam", lr=0.05, max_iter=15).fit(paired_views())
    assert len(model.history) >= 2
    assert model.history[-1] < model.history[0]
    assert math.isfinite(model.log_likelihood())


def test_kernel_hyperparameters_are_not_shared_between_models():
    first, _ = fitted_gplvm(max_iter=4)
    before = {n: p.detach().clone() for n, p in first.named_parameters()}
    pred_before = first.predict("robot", first.X_train)[0]
    views = paired_views(18, seed=4)
    views["robot"] = 3.0 * views["robot"]
    second = SharedGPLVM(latent_dim=2, max_iter=10).fit(views)
    for n, p in first.named_parameters():
        assert torch.equal(p.detach(), before[n]), n
    np.testing.assert_array_equal(first.predict("robot", first.X_train)[0], pred_before)
    assert float(second.views["robot"].kernel.variance.detach()) != float(first.views["robot"].kernel.variance.detach())


# ---------------------------------------------------------------------- back constraint
def test_back_constraint_reproduces_training_latent_points(gplvm):
    model, views = gplvm
    np.testing.assert_allclose(model.latent({"human": views["human"]}), model.X_train, rtol=0, atol=1e-12)
    np.testing.assert_allclose(model.X_train, numpy_latent(model, views["human"]), rtol=1e-9, atol=1e-10)
    assert model.X_train.shape == (15, 2)


def test_latent_of_one_frame_and_copy_semantics(gplvm):
    model, views = gplvm
    x = model.latent({"human": views["human"][3]})
    np.testing.assert_allclose(x, model.X_train[3:4], atol=1e-12)
    X = model.X_train
    X[:] = 0.0
    assert not np.allclose(model.X_train, 0.0)


def test_added_back_constraint_starts_as_a_copy(gplvm):
    model, views = fitted_gplvm(max_iter=3)
    bc = model.add_back_constraint("patient")
    np.testing.assert_allclose(model.latent({"patient": views["human"]}), model.X_train, atol=1e-12)
    with torch.no_grad():
        bc.bias.add_(1.0)
    np.testing.assert_allclose(model.latent({"patient": views["human"]}), model.X_train + 1.0, atol=1e-12)
    np.testing.assert_allclose(model.latent({"human": views["human"]}), model.X_train, atol=1e-12)


def test_prediction_at_training_latents_reconstructs_the_data(gplvm):
    model, views = gplvm
    mean, var = model.predict("robot", model.X_train)
    assert mean.shape == (15, 2) and var.shape == (15, 2)
    assert np.all(var >= 0)
    spread = np.sqrt(np.mean(views["robot"].var(0)))
    assert np.sqrt(np.mean((mean - views["robot"]) ** 2)) < 0.3 * spread
    _, var_noisy = model.predict("robot", model.X_train, include_noise=True)
    assert np.all(var_noisy > var)


# ---------------------------------------------------------------------- single view
def test_single_view_is_an_ordinary_back_constrained_gplvm():
    Y = paired_views()["human"]
    model = SharedGPLVM(latent_dim=2, max_iter=10).fit({"human": Y}, back_view="human")
    assert model.view_names == ["human"]
    assert math.isfinite(model.log_likelihood())
    assert model.X_train.shape == (15, 2)
    np.testing.assert_allclose(model.latent({"human": Y}), model.X_train, atol=1e-12)
    mean, _ = model.predict("human", model.X_train)
    assert mean.shape == Y.shape
    assert model.log_likelihood() == pytest.approx(numpy_log_marginal(model, {"human": Y}), rel=1e-10)


def test_latent_dimension_above_data_dimension():
    Y = paired_views()["robot"]  # 2 columns
    model = SharedGPLVM(latent_dim=3, max_iter=5).fit({"robot": Y}, back_view="robot")
    assert model.X_train.shape == (15, 3)
    assert math.isfinite(model.log_likelihood())


def _nuisance_views(n: int, seed: int) -> dict[str, np.ndarray]:
    """Five human columns driven by a nuisance phase ``u``, one by the phase ``t`` that drives the robot."""
    rng = np.random.default_rng(seed)
    u, t = rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)
    human = np.c_[np.stack([np.sin(2 * u + k) for k in range(5)], 1), t] + 0.01 * rng.standard_normal((n, 6))
    robot = np.c_[30 * t, 10 * t ** 2] + 0.3 * rng.standard_normal((n, 2))
    return {"human": human, "robot": robot}


def test_weighting_the_robot_view_makes_the_latent_space_keep_what_the_robot_needs():
    """With one latent dimension, an unweighted model spends it on the five nuisance columns; a heavier
    robot view makes it encode ``t``, so held-out robot angles are predicted from the human pose."""
    train, test = _nuisance_views(40, 0), _nuisance_views(100, 1)
    errors = {}
    for weight in (1.0, 10.0):
        model = SharedGPLVM(latent_dim=1, max_iter=200, view_weights={"robot": weight}).fit(train, back_view="human")
        mean, _ = model.predict("robot", model.latent({"human": test["human"]}))
        errors[weight] = float(np.sqrt(np.mean((mean - test["robot"]) ** 2)))
        assert model.config()["view_weights"] == {"robot": weight}
    assert errors[10.0] < 0.2 * errors[1.0]


def test_restarts_keep_the_best_optimum_and_start_with_the_plain_fit():
    views = paired_views(25, seed=4)
    single = SharedGPLVM(latent_dim=2, max_iter=30).fit(views, back_view="human")
    several = SharedGPLVM(latent_dim=2, max_iter=30, restarts=3).fit(views, back_view="human")
    with torch.no_grad():
        assert float(several.objective()) <= float(single.objective()) + 1e-9
    assert several.restart_chosen in (0, 1, 2) and several.config()["restarts"] == 3
    # the starts differ: a perturbed start is not the PCA one
    first = SharedGPLVM(latent_dim=2).build(views, "human")._latent_train()
    second = SharedGPLVM(latent_dim=2).build(views, "human", restart=1)._latent_train()
    assert not torch.allclose(first, second)


# ---------------------------------------------------------------------- sampling
def test_samples_are_smooth_joint_draws_around_the_predictive_mean(gplvm):
    model, _ = gplvm
    # a path through the latent space, denser than the training points
    X = model.X_train
    t = np.linspace(0, len(X) - 1, 40)
    path = np.stack([np.interp(t, np.arange(len(X)), X[:, q]) for q in range(X.shape[1])], 1)
    S = 3000
    samples = model.sample("robot", path, n_samples=S, seed=11)
    assert samples.shape == (S, 40, 2)
    mean, var = model.predict("robot", path)
    sd = np.sqrt(var) + 1e-12
    z = (samples.mean(0) - mean) / (sd / np.sqrt(S))
    assert np.abs(z).max() < 5.0
    np.testing.assert_allclose(samples.var(0).mean(0), var.mean(0), rtol=0.15)
    draws = samples - mean[None]
    lag1 = [np.corrcoef(draws[:, k, d], draws[:, k + 1, d])[0, 1]
            for k in range(39) for d in range(2) if var[k, d] > 1e-6 * var.max() and var[k + 1, d] > 1e-6 * var.max()]
    assert len(lag1) > 10
    assert np.median(lag1) > 0.8


def test_sampling_is_seeded(gplvm):
    model, _ = gplvm
    X = model.X_train[:6]
    a = model.sample("robot", X, n_samples=4, seed=5)
    b = model.sample("robot", X, n_samples=4, seed=5)
    c = model.sample("robot", X, n_samples=4, seed=6)
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, c)
    np.testing.assert_array_equal(model.sample("robot", X, n_samples=2), model.sample("robot", X, n_samples=2))


def test_samples_with_noise_spread_more(gplvm):
    model, _ = gplvm
    X = model.X_train
    plain = model.sample("robot", X, n_samples=400, seed=1)
    noisy = model.sample("robot", X, n_samples=400, seed=1, include_noise=True)
    assert noisy.var(0).mean() > plain.var(0).mean()
