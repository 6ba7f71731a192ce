"""rehabgp's exact back-constrained GP-LVM against GPy's ``BCGPLVM`` on identical data and configuration.

One view, an RBF kernel over a ``Q``-dimensional latent space, an RBF back constraint over every training
point with the same fixed bandwidth and a bias, Gaussian noise, L-BFGS from the same initialisation
(rehabgp's PCA latent points, back-constraint weights fitted to them by least squares; kernel variance 1,
lengthscale 1, noise variance 0.1). Both report the final negative log marginal likelihood on the very same
(pre-standardised) numbers. GPy is a benchmark-only dependency (``pip install rehabgp[bench]``).
"""
from __future__ import annotations

import time
from typing import Any

import numpy as np

__all__ = ["rehabgp_init", "fit_rehabgp", "fit_gpy", "gpy_available", "held_out_error"]


def gpy_available() -> str | None:
    """GPy's version, or ``None`` if it cannot be imported."""
    try:
        import GPy  # noqa: F401
    except Exception:  # ImportError, or a binary incompatibility with this numpy
        return None
    return str(GPy.__version__)


def rehabgp_init(Y: np.ndarray, latent_dim: int = 2, **kwargs: Any) -> dict[str, Any]:
    """The initial state rehabgp fits from: back-constraint weights ``W`` and bias ``b``, bandwidth, ``X0``."""
    from rehabgp.models import SharedGPLVM

    m = SharedGPLVM(latent_dim=latent_dim, **kwargs).build({"y": Y}, back_view="y")
    bc = m.back_constraints["y"]
    return {"W": bc.weights.detach().numpy().copy(), "b": bc.bias.detach().numpy().copy(),
            "bandwidth": bc.bandwidth, "X0": m.X_latent_initial if hasattr(m, "X_latent_initial") else None,
            "Ystd": m.views["y"].Y.numpy().copy()}


def fit_rehabgp(Y: np.ndarray, latent_dim: int = 2, max_iter: int = 1000, fused: bool = True,
                **kwargs: Any) -> dict[str, Any]:
    """Fit rehabgp's model; seconds, final NLL, iterations and evaluations."""
    from rehabgp.models import SharedGPLVM

    m = SharedGPLVM(latent_dim=latent_dim, max_iter=max_iter, **kwargs)
    m.fused = fused
    start, cpu = time.perf_counter(), time.process_time()
    m.fit({"y": Y}, back_view="y")
    seconds, cpu = time.perf_counter() - start, time.process_time() - cpu
    fr = m.fit_result
    return {"seconds": seconds, "cpu_seconds": cpu, "nll": -fr.log_likelihood, "iterations": fr.iterations,
            "warm_evaluations": fr.warm_evaluations,
            "evaluations": fr.evaluations, "converged": fr.converged, "model": m}


def fit_gpy(Y: np.ndarray, init: dict[str, Any], latent_dim: int = 2, max_iters: int = 500,
            noise: float = 0.1) -> dict[str, Any]:
    """GPy's ``BCGPLVM`` with a kernel (RBF) back constraint plus a constant, from rehabgp's initialisation."""
    import GPy

    Ys = init["Ystd"]
    D = Ys.shape[1]
    kmap = GPy.mappings.Kernel(D, latent_dim, Ys.copy(), GPy.kern.RBF(D, variance=1.0, lengthscale=init["bandwidth"]))
    kmap.A[:] = init["W"]
    cmap = GPy.mappings.Constant(D, latent_dim, value=init["b"].copy())
    mapping = GPy.mappings.Additive(kmap, cmap)
    kern = GPy.kern.RBF(latent_dim, variance=1.0, lengthscale=1.0)
    m = GPy.models.BCGPLVM(Ys, latent_dim, kernel=kern, mapping=mapping)
    m.likelihood.variance[:] = noise
    evals = [0]
    inner = m._objective_grads

    def counted(x):
        evals[0] += 1
        return inner(x)

    m._objective_grads = counted
    start_nll = float(-m.log_likelihood())
    start, cpu = time.perf_counter(), time.process_time()
    m.optimize("lbfgsb", max_iters=int(max_iters), messages=False)
    seconds, cpu = time.perf_counter() - start, time.process_time() - cpu
    return {"seconds": seconds, "cpu_seconds": cpu, "nll": float(-m.log_likelihood()), "evaluations": evals[0], "start_nll": start_nll,
            "model": m}


def held_out_error(fit: dict[str, Any], Y_test: np.ndarray) -> float:
    """Reconstruction error of held-out rows through the fitted back constraint and the GP mean (either
    library's fit): RMSE over the rows' spread about their mean (0: perfect, 1: no better than the mean).

    A lower training objective is not a better model by itself: the back constraint has a weight per training
    point and no prior, so the objective can keep falling by fitting the training rows more tightly; this
    figure says what the fit does on rows it has not seen."""
    m = fit["model"]
    if hasattr(m, "mapping"):  # GPy's BCGPLVM: X = mapping(Y), then the GP's posterior mean
        mean = np.asarray(m.predict(np.asarray(m.mapping.f(Y_test)))[0])
    else:
        mean = np.asarray(m.predict("y", m.latent({"y": Y_test}))[0])
    spread = np.sqrt(((Y_test - Y_test.mean(0)) ** 2).mean())
    return float(np.sqrt(((mean - Y_test) ** 2).mean()) / spread)
