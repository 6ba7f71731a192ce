"""Kernels by name, built on :mod:`pyro.contrib.gp.kernels`."""
from __future__ import annotations

import functools
import inspect
from collections.abc import Mapping
from typing import Any

import torch
from pyro.contrib.gp import kernels as gpk
from pyro.nn.module import PyroParam
from torch.distributions import constraints

from rehabgp.errors import ConfigError

__all__ = ["KERNELS", "make_kernel", "kernel_spec", "constraint_spec", "prior_spec", "make_prior",
           "hyper_log_prior", "reads_all_inputs"]

KERNELS: dict[str, type[gpk.Kernel]] = {
    "rbf": gpk.RBF,
    "matern32": gpk.Matern32,
    "matern52": gpk.Matern52,
    "rq": gpk.RationalQuadratic,
    "rational_quadratic": gpk.RationalQuadratic,
}


def reads_all_inputs(kernel: Any) -> bool:
    """Whether a Pyro kernel reads every input column, in order (no ``active_dims`` subset)."""
    dims = getattr(kernel, "active_dims", None)
    if dims is None:
        return True
    try:
        return list(dims) == list(range(kernel.input_dim))
    except TypeError:
        return False


def make_kernel(name: str = "rbf", input_dim: int = 2, variance: float = 1.0, lengthscale: float = 1.0,
                ard: bool = False, scale_mixture: float = 1.0,
                variance_constraint: Any = None, lengthscale_constraint: Any = None,
                variance_prior: Any = None, lengthscale_prior: Any = None) -> gpk.Kernel:
    """A Pyro stationary kernel over the latent space, in float64.

    :param name: ``rbf``, ``matern32``, ``matern52`` or ``rq`` (rational quadratic).
    :param input_dim: latent dimension.
    :param variance: initial signal variance.
    :param lengthscale: initial lengthscale.
    :param ard: one lengthscale per latent dimension.
    :param scale_mixture: initial ``alpha`` of the rational quadratic kernel.
    :param variance_constraint: a ``torch.distributions.constraints`` object (default positive).
    :param lengthscale_constraint: likewise for the lengthscale.
    :param variance_prior: a distribution (or ``{"name": "LogNormal", "args": [0, 1]}``) for MAP fitting.
    :param lengthscale_prior: likewise for the lengthscale.
    """
    key = str(name).lower()
    if key not in KERNELS:
        raise ConfigError(f"unknown kernel {name!r}; choose one of {sorted(set(KERNELS) - {'rational_quadratic'})}")
    ls = torch.full((input_dim,) if ard else (), float(lengthscale), dtype=torch.float64)
    kwargs: dict[str, Any] = dict(input_dim=input_dim, variance=torch.tensor(float(variance), dtype=torch.float64),
                                  lengthscale=ls)
    if KERNELS[key] is gpk.RationalQuadratic:
        kwargs["scale_mixture"] = torch.tensor(float(scale_mixture), dtype=torch.float64)
    kernel = KERNELS[key](**kwargs)
    for param, value in (("variance", variance_constraint), ("lengthscale", lengthscale_constraint)):
        if value is not None:
            _constrain(kernel, param, _constraint(value))
    kernel.priors = {}
    for param, prior in (("variance", variance_prior), ("lengthscale", lengthscale_prior)):
        if prior is not None:
            kernel.priors[param] = make_prior(prior)
    return kernel.double()


def _constrain(kernel: gpk.Kernel, param: str, constraint: constraints.Constraint) -> None:
    """Re-register ``kernel.<param>`` as a ``PyroParam`` under ``constraint``.

    Pyro keeps a parameter's constraint in its ``PyroParam``; an attribute named ``<param>_constraint``
    would be ignored. The initial value must lie inside the constraint's support.
    """
    value = getattr(kernel, param).detach().clone()
    inside = bool(constraint.check(value).all())
    if isinstance(constraint, constraints.interval):  # on a bound the unconstrained value is -inf: stuck there
        inside = inside and bool(((value > constraint.lower_bound) & (value < constraint.upper_bound)).all())
    if not inside:
        raise ConfigError(f"{param}_constraint {constraint_spec(constraint)}: the initial {param} {value.tolist()} "
                          "lies outside it or on its bound")
    setattr(kernel, param, PyroParam(value, constraint))


_CONSTRAINT_FORMS = "use 'positive', {greater_than: x} or {interval: [a, b]}"


def constraint_spec(value: Any) -> Any:
    """A constraint in its plain form (``"positive"``, ``{"greater_than": x}``, ``{"interval": [a, b]}``),
    as configs and model files hold it; ``None`` stays ``None``."""
    if value is None or value == "positive":
        return value
    if isinstance(value, constraints.Constraint):
        if isinstance(value, constraints.greater_than):
            return {"greater_than": float(value.lower_bound)}
        if isinstance(value, constraints.interval):
            return {"interval": [float(value.lower_bound), float(value.upper_bound)]}
        raise ConfigError(f"constraint {value} cannot be stored in a config or model file; {_CONSTRAINT_FORMS}")
    if isinstance(value, Mapping) and len(value) == 1:
        if "greater_than" in value:
            return {"greater_than": float(value["greater_than"])}
        if "interval" in value:
            try:
                low, high = (float(b) for b in value["interval"])
            except (TypeError, ValueError) as exc:
                raise ConfigError(f"an interval constraint needs two bounds, got {value!r}") from exc
            if not low < high:
                raise ConfigError(f"an interval constraint needs its lower bound under its upper one, got {value!r}")
            return {"interval": [low, high]}
    raise ConfigError(f"unknown constraint {value!r}; {_CONSTRAINT_FORMS}")


def _constraint(value: Any) -> constraints.Constraint:
    """The constraint a plain form (or a storable constraint object) stands for."""
    spec = constraint_spec(value)
    if spec == "positive":
        return constraints.positive
    if "greater_than" in spec:
        return constraints.greater_than(spec["greater_than"])
    return constraints.interval(*spec["interval"])


def prior_spec(value: Any) -> Any:
    """A prior in its plain form ``{"name": ..., "args": [...]}``, as configs and model files hold it.

    A distribution object becomes its class name and constructor arguments (scalar ones only);
    ``None`` stays ``None``; config nodes become plain containers.
    """
    value = _plain(value)
    if value is None or not isinstance(value, torch.distributions.Distribution):
        return value
    cls = type(value)
    names = [p.name for p in inspect.signature(cls.__init__).parameters.values()
             if p.name not in ("self", "validate_args") and p.kind is p.POSITIONAL_OR_KEYWORD]
    try:
        args = [float(getattr(value, name)) for name in names]
    except (AttributeError, TypeError, ValueError, RuntimeError) as exc:
        raise ConfigError(f"prior {value} cannot be stored in a config or model file; give it as "
                          "{name: LogNormal, args: [0.0, 1.0]}") from exc
    return {"name": cls.__name__, "args": args}


def make_prior(value: Any) -> torch.distributions.Distribution:
    """A prior from a distribution or ``{"name": "Gamma", "args": [2.0, 1.0]}``."""
    if isinstance(value, torch.distributions.Distribution):
        return value
    try:
        name = value["name"]
        args = [torch.tensor(float(a), dtype=torch.float64) for a in value.get("args", [])]
    except (TypeError, KeyError) as exc:
        raise ConfigError(f"a prior is a distribution or {{name: LogNormal, args: [0.0, 1.0]}}, got {value!r}") from exc
    import pyro.distributions as dist

    if not hasattr(dist, name):
        raise ConfigError(f"unknown prior distribution {name!r}")
    return getattr(dist, name)(*args)


def kernel_spec(kernel: Any) -> dict[str, Any]:
    """A plain dict describing a kernel choice: from a name, a dict or a ``functools.partial(make_kernel, ...)``.

    Nested config nodes become plain containers and constraints their plain form, so that the spec is
    JSON as a model file stores it and builds the same kernel when read back.
    """
    if kernel is None:
        return {"name": "rbf"}
    if isinstance(kernel, str):
        return {"name": kernel}
    if isinstance(kernel, functools.partial):
        spec = dict(kernel.keywords)
    elif hasattr(kernel, "items"):
        spec = {str(k): v for k, v in dict(kernel).items() if not str(k).startswith("_")}
    else:
        raise ConfigError(f"kernel must be a name, a mapping or a partial of make_kernel, got {type(kernel).__name__}")
    spec = {k: _plain(v) for k, v in spec.items()}
    for key in ("variance_constraint", "lengthscale_constraint"):
        if key in spec:
            spec[key] = constraint_spec(spec[key])
    for key in ("variance_prior", "lengthscale_prior"):
        if key in spec:
            spec[key] = prior_spec(spec[key])
    spec.setdefault("name", "rbf")
    return spec


def _plain(value: Any) -> Any:
    """OmegaConf nodes as plain dicts and lists (everything else unchanged)."""
    from omegaconf import DictConfig, ListConfig, OmegaConf

    if isinstance(value, (DictConfig, ListConfig)):
        return OmegaConf.to_container(value, resolve=True)
    return value


def hyper_log_prior(kernel: Any, noise: torch.Tensor, noise_prior: Any = None) -> torch.Tensor:
    """Sum of the log priors of a kernel's hyperparameters (``kernel.priors``) and of the noise variance."""
    total = torch.zeros((), dtype=torch.float64, device=noise.device)
    for param, prior in getattr(kernel, "priors", {}).items():
        total = total + prior.log_prob(getattr(kernel, param)).sum()
    if noise_prior is not None:
        total = total + noise_prior.log_prob(noise).sum()
    return total
