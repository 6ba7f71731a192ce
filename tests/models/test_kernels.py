"""Kernels by name: their matrices against the closed forms, and each one fitting a small case."""
from __future__ import annotations

import functools
import math

import numpy as np
import pytest
import torch
from gp_helpers import paired_views

from rehabgp.errors import ConfigError
from rehabgp.models import SharedGPLVM
from rehabgp.models.kernels import kernel_spec, make_kernel, make_prior


def closed_form(name: str, X: np.ndarray, variance: float, lengthscale: float, alpha: float = 1.0) -> np.ndarray:
    r2 = ((X[:, None] - X[None]) ** 2).sum(-1) / lengthscale ** 2
    r = np.sqrt(r2)
    if name == "rbf":
        return variance * np.exp(-0.5 * r2)
    if name == "matern32":
        return variance * (1 + math.sqrt(3) * r) * np.exp(-math.sqrt(3) * r)
    if name == "matern52":
        return variance * (1 + math.sqrt(5) * r + 5.0 / 3.0 * r2) * np.exp(-math.sqrt(5) * r)
    if name == "rq":
        return variance * (1 + 0.5 * r2 / alpha) ** (-alpha)
    raise AssertionError(name)


@pytest.mark.parametrize("name", ["rbf", "matern32", "matern52", "rq"])
def test_kernel_matrix_equals_closed_form(name):
    X = np.random.default_rng(0).standard_normal((7, 2))
    kernel = make_kernel(name, input_dim=2, variance=1.7, lengthscale=0.8, scale_mixture=2.5)
    K = kernel(torch.as_tensor(X)).detach().numpy()
    assert K.dtype == np.float64
    np.testing.assert_allclose(K, closed_form(name, X, 1.7, 0.8, 2.5), rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize("name", ["rbf", "matern32", "matern52", "rq"])
def test_every_kernel_fits_a_small_case(name):
    views = paired_views(12)
    model = SharedGPLVM(latent_dim=2, kernel=name, max_iter=6).fit(views)
    assert math.isfinite(model.log_likelihood())
    mean, var = model.predict("robot", model.X_train)
    assert mean.shape == (12, 2) and np.all(np.isfinite(var))
    assert type(model.views["robot"].kernel).__name__ == type(make_kernel(name)).__name__
    assert model.config()["kernel"]["name"] == name


def test_unknown_kernel_is_a_config_error():
    with pytest.raises(ConfigError, match="unknown kernel 'laplace'"):
        make_kernel("laplace")
    with pytest.raises(ConfigError):
        SharedGPLVM(kernel={"name": "laplace"})


def test_kernel_names_are_case_insensitive_and_rq_has_an_alias():
    assert type(make_kernel("RBF")).__name__ == "RBF"
    assert type(make_kernel("rational_quadratic")).__name__ == "RationalQuadratic"


def test_ard_gives_one_lengthscale_per_latent_dimension():
    kernel = make_kernel("matern52", input_dim=3, ard=True, lengthscale=0.5)
    assert tuple(kernel.lengthscale.shape) == (3,)
    model = SharedGPLVM(latent_dim=2, kernel={"name": "rbf", "ard": True}, max_iter=4).fit(paired_views())
    assert tuple(model.views["human"].kernel.lengthscale.shape) == (2,)


def test_kernel_spec_forms():
    assert kernel_spec(None) == {"name": "rbf"}
    assert kernel_spec("rq") == {"name": "rq"}
    assert kernel_spec({"name": "matern32", "lengthscale": 2.0, "_target_": "x"}) == {"name": "matern32",
                                                                                     "lengthscale": 2.0}
    assert kernel_spec(functools.partial(make_kernel, variance=2.0)) == {"name": "rbf", "variance": 2.0}
    with pytest.raises(ConfigError):
        kernel_spec(1.5)


def test_constraints_and_priors():
    kernel = make_kernel("rbf", lengthscale=2.0, lengthscale_constraint={"interval": [0.1, 5.0]},
                         variance_constraint={"greater_than": 0.01},
                         lengthscale_prior={"name": "LogNormal", "args": [0.0, 1.0]})
    assert float(kernel.lengthscale.detach()) == pytest.approx(2.0)
    assert "lengthscale" in kernel.priors
    # the constraints hold wherever an optimiser takes the unconstrained parameters
    with torch.no_grad():
        for _, unconstrained in kernel.named_parameters():
            unconstrained.fill_(-50.0)
    assert 0.1 <= float(kernel.lengthscale.detach()) < 0.11
    assert float(kernel.variance.detach()) >= 0.01
    with torch.no_grad():
        for _, unconstrained in kernel.named_parameters():
            unconstrained.fill_(50.0)
    assert float(kernel.lengthscale.detach()) <= 5.0
    with pytest.raises(ConfigError, match="lengthscale_constraint"):
        make_kernel("rbf", lengthscale=1.0, lengthscale_constraint={"greater_than": 2.0})
    with pytest.raises(ConfigError):
        make_kernel("rbf", variance_constraint="negative")
    with pytest.raises(ConfigError):
        make_prior({"name": "NoSuchDistribution"})
    with pytest.raises(ConfigError):
        make_prior(3.0)


def test_priors_enter_the_objective():
    views = paired_views()
    plain = SharedGPLVM(max_iter=3).build(views, "human")
    prior = SharedGPLVM(max_iter=3, kernel={"name": "rbf", "variance_prior": {"name": "LogNormal", "args": [0, 1]}},
                        noise_prior={"name": "Gamma", "args": [2.0, 10.0]}).build(views, "human")
    with torch.no_grad():
        diff = float(prior.objective()) - float(plain.objective())
        f64 = functools.partial(torch.tensor, dtype=torch.float64)
        expected = 0.0
        for view in prior.views.values():
            expected -= float(torch.distributions.LogNormal(f64(0.0), f64(1.0)).log_prob(view.kernel.variance))
            expected -= float(torch.distributions.Gamma(f64(2.0), f64(10.0)).log_prob(view.noise))
    assert diff == pytest.approx(expected, rel=1e-9)


def test_a_lengthscale_constraint_holds_through_a_fit_and_a_model_file(tmp_path):
    views = paired_views()
    floor = 5.0  # far above what these data would choose
    model = SharedGPLVM(max_iter=30, kernel={"name": "rbf", "lengthscale": 6.0,
                                             "lengthscale_constraint": {"greater_than": floor}})
    model.fit(views, "human")
    free = SharedGPLVM(max_iter=30, kernel={"name": "rbf", "lengthscale": 6.0}).fit(views, "human")
    for name in views:
        assert float(model.views[name].kernel.lengthscale.detach()) >= floor
    assert min(float(free.views[n].kernel.lengthscale.detach()) for n in views) < floor
    path = tmp_path / "constrained.pt"
    model.save(path)
    loaded = SharedGPLVM.load(path)
    X = model.latent({"human": views["human"][:5]})
    np.testing.assert_allclose(loaded.predict("robot", X)[0], model.predict("robot", X)[0], atol=1e-10)


def test_constraints_from_config_nodes_and_objects_are_stored_plainly(tmp_path):
    from omegaconf import OmegaConf
    from torch.distributions import constraints

    from rehabgp.models.kernels import constraint_spec

    node = OmegaConf.create({"name": "rbf", "lengthscale": 2.0, "lengthscale_constraint": {"interval": [0.5, 5.0]},
                             "variance_constraint": {"greater_than": 0.01}})
    kernel = make_kernel(input_dim=2, **node)  # DictConfig values, as hydra.utils.instantiate passes them
    assert float(kernel.lengthscale.detach()) == pytest.approx(2.0)
    spec = kernel_spec(node)
    assert spec["lengthscale_constraint"] == {"interval": [0.5, 5.0]} and type(spec["lengthscale_constraint"]) is dict
    assert constraint_spec(constraints.greater_than(0.3)) == {"greater_than": 0.3}
    assert constraint_spec(constraints.interval(0.1, 2.0)) == {"interval": [0.1, 2.0]}
    assert constraint_spec(constraints.positive) == {"greater_than": 0.0}
    with pytest.raises(ConfigError, match="cannot be stored"):
        constraint_spec(constraints.simplex)
    # a constraint object survives a model file: it is stored in its plain form
    views = paired_views()
    model = SharedGPLVM(max_iter=5, kernel={"name": "matern52",
                                            "variance_constraint": constraints.greater_than(0.5)}).fit(views, "human")
    assert model.config()["kernel"]["variance_constraint"] == {"greater_than": 0.5}
    model.save(tmp_path / "m.pt")
    loaded = SharedGPLVM.load(tmp_path / "m.pt")
    for name in views:
        assert float(loaded.views[name].kernel.variance.detach()) == pytest.approx(
            float(model.views[name].kernel.variance.detach()))


@pytest.mark.parametrize("constraint,match", [({"interval": [1.0, 10.0]}, "on its bound"),
                                              ({"interval": [5.0, 1.0]}, "lower bound"),
                                              ({"interval": [1.0]}, "two bounds"),
                                              ({"less_than": 3.0}, "unknown constraint")])
def test_bad_constraints_are_config_errors(constraint, match):
    with pytest.raises(ConfigError, match=match):
        make_kernel("rbf", variance=1.0, variance_constraint=constraint)


def test_prior_objects_are_stored_as_name_and_arguments(tmp_path):
    import pyro.distributions as dist

    from rehabgp.models.kernels import prior_spec

    assert prior_spec(dist.Gamma(2.0, 10.0)) == {"name": "Gamma", "args": [2.0, 10.0]}
    assert prior_spec({"name": "LogNormal", "args": [0, 1]}) == {"name": "LogNormal", "args": [0, 1]}
    assert prior_spec(None) is None
    with pytest.raises(ConfigError, match="cannot be stored"):
        prior_spec(dist.MultivariateNormal(torch.zeros(2), torch.eye(2)))
    views = paired_views()
    model = SharedGPLVM(max_iter=5, kernel={"name": "rbf", "lengthscale_prior": dist.LogNormal(0.0, 1.0)},
                        noise_prior=dist.Gamma(2.0, 10.0)).fit(views, "human")
    assert model.config()["noise_prior"] == {"name": "Gamma", "args": [2.0, 10.0]}
    model.save(tmp_path / "m.pt")
    loaded = SharedGPLVM.load(tmp_path / "m.pt")
    with torch.no_grad():
        assert float(loaded.objective()) == pytest.approx(float(model.objective()), rel=1e-10)
