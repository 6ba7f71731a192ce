"""Refining latent points of new observations on a view's GP: the back constraint's point as the start.

A back-constrained GP-LVM maps a new frame ``y`` to a latent point through its back constraint
``x0 = h(y)``; the standard inference of the model then refines that point on the view's own GP
(Lawrence & Quinonero-Candela 2006). Two objectives, in the view's standardised units (``mu`` and
``var`` the view's posterior mean and variance, ``D`` its columns, ``noise`` its noise variance):

* ``sse`` (default): ``||y - mu(x)||^2 / (2 noise)``, the squared distance of the GP mean to the frame;
* ``nlpd``: the negative log predictive density, ``||y - mu(x)||^2 / (2 s(x)^2) + D/2 log s(x)^2`` with
  ``s(x)^2 = var(x) + noise``.

Both add a weak Gaussian pull to the back constraint's point,
``anchor / 2 * sum_q ((x_q - x0_q) / sd_q)^2`` with ``sd_q`` the training latent points' spread, so that a
frame where the GP's mean is flat (far from every training pose) stays where its back constraint put it.
On the KERAAL sample's held-out blocks ``sse`` maps better than ``nlpd`` with every sensor (Kinect 16.6
against 19.2 degrees, the back constraint 22.2; ``docs/real_data.md``): a frame the GP's mean cannot
match lowers its ``nlpd`` by moving to where the variance explains its residual, away from the training
points. The pull's default weight, 100, is the largest measured that leaves every sensor's held-out mean
there within 0.02 degrees of a weaker pull's, and brings the synthetic default's test error back to the
back constraint's (at 1, refinement made it 0.017 degrees worse).

Every frame's objective is independent of the others', so the frames are refined together: a
damped Newton step per frame (the Hessian's eigenvalues made positive, the step at most one kernel
lengthscale long) with its own backtracking line search, from one autograd graph of the summed
objective. A frame's result does not depend on which other frames share the batch.
"""
from __future__ import annotations

from typing import Any

import numpy as np
import torch

from rehabgp.errors import ConfigError, DataError
from rehabgp.models.device import to_numpy
from rehabgp.models.inference import finite

__all__ = ["refine_latent", "latent_objective", "DEFAULT_STEPS", "DEFAULT_ANCHOR"]

#: Newton steps per frame by default (most frames stop earlier: no step lowers their objective)
DEFAULT_STEPS = 10
#: weight of the pull to the back constraint's point by default (a Gaussian of 0.1 training spreads around it)
DEFAULT_ANCHOR = 100.0
_HALVINGS = 10  # backtracking halvings of a step before a frame keeps its point
_OBJECTIVES = ("sse", "nlpd")


def _posterior(gp: Any, X: torch.Tensor, variance: bool = True) -> tuple[torch.Tensor, torch.Tensor | None]:
    """Differentiable posterior mean ``(M, D)`` and latent variance ``(M,)`` (``None`` unless ``variance``: the mean
    alone costs no triangular solve) of a conditioned view at ``X``."""
    if variance:
        return gp.predict(X, grad=True)
    support, alpha = gp.mean_support()
    return gp._k(X, support) @ alpha, None


def latent_objective(model: Any, Yt: torch.Tensor, X: torch.Tensor, view: str, objective: str = "sse",
                     X0: torch.Tensor | None = None, anchor: float = 0.0) -> torch.Tensor:
    """``(M,)`` per-frame objectives (see the module docstring) of standardised frames ``Yt`` at latent ``X``."""
    gp = model.views[view]
    mean, var = _posterior(gp, X, variance=objective == "nlpd")
    noise = gp.noise
    sq = ((Yt - mean) ** 2).sum(1)
    if objective == "nlpd":
        s2 = var + noise
        value = 0.5 * sq / s2 + 0.5 * Yt.shape[1] * torch.log(s2)
    else:
        value = 0.5 * sq / noise
    if anchor and X0 is not None:
        sd = model._X_train.std(0).clamp_min(1e-12)
        value = value + 0.5 * anchor * (((X - X0) / sd) ** 2).sum(1)
    return value


def _radius(gp: Any) -> float | None:
    """The longest Newton step: the view kernel's shortest lengthscale (``None``: a kernel without one)."""
    ls = getattr(gp.kernel, "lengthscale", None)
    if ls is None:
        return None
    return float(torch.as_tensor(ls).detach().min())


def _newton_direction(g: torch.Tensor, H: torch.Tensor, radius: float | None) -> torch.Tensor:
    """``(M, Q)`` steps ``-|H|^-1 g`` (eigenvalues by magnitude, floored), each at most ``radius`` long."""
    lam, U = torch.linalg.eigh(0.5 * (H + H.transpose(1, 2)))
    floor = 1e-8 * lam.abs().amax(1, keepdim=True).clamp_min(1.0)
    coef = torch.einsum("mqk,mq->mk", U, g) / lam.abs().clamp_min(floor)
    d = -torch.einsum("mqk,mk->mq", U, coef)
    if radius is not None:
        norm = d.norm(dim=1, keepdim=True)
        d = d * (radius / norm.clamp_min(radius)).clamp(max=1.0)
    return d


def refine_latent(model: Any, Y: Any, X0: Any, view: str | None = None, steps: int = DEFAULT_STEPS,
                  objective: str = "sse", anchor: float = DEFAULT_ANCHOR, tol: float = 1e-6) -> np.ndarray:
    """Latent points of frames ``Y`` refined on ``view``'s GP of a fitted :class:`~rehabgp.models.SharedGPLVM`.

    :param Y: ``(M, D)`` frames of ``view`` in data units (the features its back constraint reads).
    :param X0: ``(M, Q)`` starting latent points, e.g. ``model.latent({view: Y})``.
    :param view: the observation view (default the model's back view; a patient's constraint reads the
        therapist's view: :meth:`~rehabgp.models.SharedGPLVM.back_data_view`).
    :param steps: Newton steps at most per frame (``0``: ``X0`` unchanged).
    :param objective: ``sse`` (the GP mean's squared distance to the frame, over the noise variance) or
        ``nlpd`` (the negative log predictive density, variance and noise included).
    :param anchor: weight of the pull to ``X0`` (``0``: none).
    :param tol: a frame stops when its step lowers its objective by less than ``tol x max(1, |f|)``.
    :return: ``(M, Q)`` refined latent points.
    """
    if objective not in _OBJECTIVES:
        raise ConfigError(f"refine objective must be one of {list(_OBJECTIVES)}, got {objective!r}")
    if isinstance(steps, bool) or int(steps) < 0:
        raise ConfigError(f"refine steps must be a non-negative int, got {steps!r}")
    if not float(anchor) >= 0.0:
        raise ConfigError(f"refine anchor must be >= 0, got {anchor!r}")
    model._check_fitted()
    view = view or model.back_view
    if view not in model.views:
        raise ConfigError(f"no view {view!r}; have {model.view_names}")
    Yn = np.asarray(Y, dtype=np.float64)
    start = np.array(X0, dtype=np.float64, copy=True)
    if Yn.ndim != 2 or Yn.shape[1] != model.views[view].dim:
        raise DataError(f"view {view!r}: expected (M, {model.views[view].dim}) features, got shape {Yn.shape}")
    if start.shape != (Yn.shape[0], model.latent_dim):
        raise DataError(f"starting latent points must be ({Yn.shape[0]}, {model.latent_dim}), got {start.shape}")
    finite(Yn, f"view {view!r}")
    finite(start, "starting latent points")
    if int(steps) == 0 or Yn.shape[0] == 0:
        return start
    device = model.device
    Yt = model._standardise(view, torch.as_tensor(Yn, device=device))
    X0t = torch.as_tensor(start, device=device)
    X = X0t.clone()
    radius = _radius(model.views[view])

    def f(Xs: torch.Tensor, rows: torch.Tensor | slice = slice(None)) -> torch.Tensor:
        return latent_objective(model, Yt[rows], Xs, view, objective, X0t[rows], float(anchor))

    active = torch.ones(X.shape[0], dtype=torch.bool, device=device)
    for _ in range(int(steps)):
        rows = active.nonzero().squeeze(1)
        if rows.numel() == 0:
            break
        Xa = X[rows].clone().requires_grad_(True)
        value = f(Xa, rows)
        (g,) = torch.autograd.grad(value.sum(), Xa, create_graph=True)
        H = torch.stack([torch.autograd.grad(g[:, q].sum(), Xa, retain_graph=q + 1 < g.shape[1])[0]
                         for q in range(g.shape[1])], 1)
        with torch.no_grad():
            value, g, H = value.detach(), g.detach(), H.detach()
            d = _newton_direction(g, H, radius)
            slope = (g * d).sum(1)
            step = torch.ones_like(value)
            pending = torch.ones_like(value, dtype=torch.bool)
            new_value = value.clone()
            for _ in range(_HALVINGS):  # per-frame Armijo backtracking, on the frames still searching
                idx = pending.nonzero().squeeze(1)
                if idx.numel() == 0:
                    break
                trial = f(Xa[idx] + step[idx, None] * d[idx], rows[idx])
                ok = trial <= value[idx] + 1e-4 * step[idx] * slope[idx]
                new_value[idx[ok]] = trial[ok]
                pending[idx[ok]] = False
                step[idx[~ok]] *= 0.5
            moved = ~pending
            X[rows[moved]] = Xa[moved] + step[moved, None] * d[moved]
            small = (value - new_value) <= tol * value.abs().clamp_min(1.0)
            active[rows[pending | small]] = False
    return to_numpy(X)
