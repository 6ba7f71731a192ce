"""Training of a :class:`~rehabgp.models.gplvm.SharedGPLVM`: the optimisers, the warm start and the stopping rule.

As in ``pyro.contrib.gp.util.train``, the loop lives outside the model: :func:`optimise` takes a built
model, runs SciPy's L-BFGS-B over its parameters (or torch's L-BFGS or Adam), first on subsets of the
frames (the warm start), and records its history and trace on the model.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np
import torch

from rehabgp.models.device import to_numpy
from rehabgp.models.fused import workspace
from rehabgp.models.linalg import guarded_loss
from rehabgp.models.progress import FitProgress

__all__ = ["FitResult", "optimise", "warm_frames", "warm_stages", "subset_objective", "fit_lbfgsb",
           "sparse_warm_frames", "exact_warm_start", "WARM_START_MIN", "SPARSE_WARM_MAX", "STOP_WINDOW"]

#: a fractional warm start is skipped below this many frames (small fits are cheap anyway)
WARM_START_MIN = 200
#: a sparse model's fractional warm start fits the exact model on at most this many frames
SPARSE_WARM_MAX = 500
#: iterations over which the objective's relative change is compared with ``tol`` (see ``SharedGPLVM``)
STOP_WINDOW = 10


@dataclass
class FitResult:
    """What a fit did: final joint log likelihood, optimiser iterations, function evaluations, seconds."""

    log_likelihood: float
    iterations: int
    evaluations: int
    seconds: float
    converged: bool
    #: evaluations of the warm start on a subsample of the frames (see ``SharedGPLVM(warm_start=...)``)
    warm_evaluations: int = 0


def optimise(model: Any, iters: int, progress: bool | str | Callable[[int, float], None], restart: int = 0
             ) -> tuple[int, int, bool, int]:
    """One optimisation of ``model`` from its current (built) state (the training loop outside the model).

    :return: ``(iterations, evaluations, converged, warm-start evaluations)``.
    """
    import time

    model._fit_start = time.perf_counter()
    model.history = []
    #: ``(seconds, evaluations, objective)`` after each L-BFGS-B iteration
    model.trace: list[tuple[float, int, float]] = []
    evaluations = 0
    bar: FitProgress | None = None
    report: Callable[[int, float], None] | None = None
    if callable(progress):
        report = progress
    elif progress:
        label = progress if isinstance(progress, str) else "fit"
        if model.restarts > 1:
            label = f"{label} (start {restart + 1}/{model.restarts})"
        bar = FitProgress([label], iters, label="")
        bar.start(label)

        def report(n: int, nll: float) -> None:
            bar.update(label, n, nll)
    params = [p for p in model.parameters() if p.requires_grad]
    converged = False
    n_iter = 0
    warm_evals = 0
    blocks = workspace()  # every evaluation's N x N blocks written into the last one's (rehabgp.models.fused)
    blocks.__enter__()
    try:
        if model.optimizer == "lbfgs":
            n = int(model._Yback.shape[0])
            for n_warm in warm_stages(model):
                idx = torch.linspace(0, n - 1, n_warm).round().long().to(model._Yback.device)
                _, stage_evals, _ = fit_lbfgsb(model, params, max(1, int(iters * model.warm_iters)), None,
                                                     subset_objective(model, idx))
                warm_evals += stage_evals
            n_iter, evaluations, converged = fit_lbfgsb(model, params, iters, report)
        elif model.optimizer == "torch_lbfgs":
            opt = torch.optim.LBFGS(params, lr=model.lr, max_iter=iters, max_eval=int(iters * 1.5) + 10,
                                    tolerance_grad=1e-6, tolerance_change=model.tol, history_size=50,
                                    line_search_fn="strong_wolfe")

            def closure() -> torch.Tensor:
                nonlocal evaluations
                opt.zero_grad()
                evaluations += 1
                return guarded_loss(model.objective, params)

            chunk = 10 if report is not None else iters
            done = 0
            prev = None
            while done < iters:
                step = min(chunk, iters - done)
                opt.param_groups[0]["max_iter"] = step
                opt.param_groups[0]["max_eval"] = int(step * 1.5) + 5
                loss = float(opt.step(closure).detach())
                state = opt.state[opt._params[0]]
                taken = int(state.get("n_iter", 0)) - n_iter
                n_iter = int(state.get("n_iter", 0))
                done += step
                model.history.append(loss)
                if report is not None:
                    report(step, loss)
                if taken < step or (prev is not None and abs(prev - loss) <= model.tol * max(1.0, abs(loss))):
                    converged = True
                    break
                prev = loss
        else:
            opt = torch.optim.Adam(params, lr=model.lr)
            prev = None
            for i in range(iters):
                opt.zero_grad()
                loss = model.objective()
                loss.backward()
                opt.step()
                evaluations += 1
                n_iter = i + 1
                value = float(loss.detach())
                model.history.append(value)
                if report is not None:
                    report(1, value)
                if prev is not None and abs(prev - value) <= model.tol * max(1.0, abs(value)):
                    converged = True
                    break
                prev = value
    finally:
        blocks.__exit__(None, None, None)
        if bar is not None:
            bar.finish(bar.parts[0])
            bar.close()
    return n_iter, evaluations, converged, warm_evals

def warm_frames(model: Any) -> int:
    """Frames of the (last) warm-start stage (0: none)."""
    n = int(model._Yback.shape[0])
    ws = model.warm_start
    if ws is None or model.is_sparse:  # a sparse evaluation costs O(N) anyway
        return 0
    k = int(round(ws * n)) if isinstance(ws, float) else int(ws)
    if isinstance(ws, float) and k < WARM_START_MIN:
        return 0
    return k if 2 <= k <= n // 2 else 0

def warm_stages(model: Any) -> list[int]:
    """Frames of each warm-start stage, smallest first: the last one halved while at least
    :data:`WARM_START_MIN` frames remain, up to ``warm_levels`` stages."""
    k = warm_frames(model)
    stages = [k] if k else []
    while stages and len(stages) < model.warm_levels and stages[0] // 2 >= WARM_START_MIN:
        stages.insert(0, stages[0] // 2)
    return stages

def sparse_warm_frames(model: Any, n: int) -> int:
    """Frames of a sparse model's exact warm start on ``n`` frames (0: none): ``warm_start``'s fraction of
    ``n`` capped at :data:`SPARSE_WARM_MAX` (none under :data:`WARM_START_MIN`, as for the exact model), or its
    number of frames (at most ``n / 2``: an exact fit costs the cube of its frames)."""
    ws = model.warm_start
    if ws is None or not model.is_sparse:
        return 0
    if isinstance(ws, float):
        k = min(int(round(ws * n)), SPARSE_WARM_MAX)
        return k if k >= WARM_START_MIN else 0
    k = min(int(ws), n // 2)
    return k if k >= max(2, model.latent_dim + 1) else 0


def exact_warm_start(model: Any, views: dict[str, Any], back_view: str, iters: int) -> tuple[torch.Tensor, Any, int]:
    """The start of a sparse fit: the exact model fitted on evenly spaced frames.

    A sparse bound started from PCA settles in a worse optimum than the exact model's (the inducing inputs
    and the latent layout learn each other); an exact fit on a few hundred frames is cheap and finds the
    layout. Returns the latent points of *every* frame through that fit's back constraint (for the sparse
    model's back constraint and k-means inducing inputs), the exact model (whose kernel hyperparameters and
    noises carry over) and its evaluations.

    :param views: ``{name: (N, D) array}`` as given to ``fit``; ``iters``: the fit's iteration budget (the warm
        start takes ``warm_iters`` of it).
    """
    n = len(next(iter(views.values())))
    idx = np.linspace(0, n - 1, sparse_warm_frames(model, n)).round().astype(int)
    config = dict(model.config(), inducing=None, back_centres=None, restarts=1, warm_start=0.5,
                  max_exact_frames=None)
    exact = type(model)(**config)
    exact.fit({name: np.asarray(v, dtype=np.float64)[idx] for name, v in views.items()}, back_view,
              max_iter=max(1, int(iters * model.warm_iters)))
    X = torch.as_tensor(exact.latent({back_view: np.asarray(views[back_view], dtype=np.float64)}),
                        dtype=torch.float64, device=model.device)
    evaluations = exact.fit_result.evaluations + exact.fit_result.warm_evaluations
    return X, exact, evaluations


def subset_objective(model: Any, idx: torch.Tensor) -> Any:
    """The objective on the frames ``idx`` only (the back constraint keeps every centre)."""
    bc = model.back_constraints[model.back_view]
    phi = model._train_features()[idx]
    views = list(model.views.values())
    Ys = [v.Y[idx] for v in views]

    def objective() -> torch.Tensor:
        X = torch.addmm(bc.bias, phi, bc.weights)
        total = model._joint_log_marginal(X, Ys, weighted=True)
        for v in views:
            total = total + v.log_prior()
        return -total

    return objective

def fit_lbfgsb(model: Any, params: list[torch.Tensor], iters: int, report: Any, objective: Any = None
              ) -> tuple[int, int, bool]:
    """SciPy's L-BFGS-B over the flattened parameters; ``(iterations, evaluations, converged)``."""
    trace = objective is None
    objective = objective or model.objective
    import time

    from scipy.optimize import minimize

    sizes = [p.numel() for p in params]
    x0 = np.concatenate([to_numpy(p.reshape(-1)) for p in params]).astype(np.float64)
    flat_grad = np.empty_like(x0)
    count = [0]
    last = [math.inf]

    def assign(x: np.ndarray) -> None:
        with torch.no_grad():
            offset = 0
            for p, n in zip(params, sizes):
                p.copy_(torch.from_numpy(x[offset:offset + n]).view_as(p))
                offset += n

    def fun(x: np.ndarray) -> tuple[float, np.ndarray]:
        assign(x)
        for p in params:
            p.grad = None
        count[0] += 1
        loss = float(guarded_loss(objective, params))
        offset = 0
        for p, n in zip(params, sizes):
            if p.grad is None:
                flat_grad[offset:offset + n] = 0.0
            else:
                flat_grad[offset:offset + n] = to_numpy(p.grad.reshape(-1))
            offset += n
        last[0] = loss
        return loss, flat_grad.copy()

    accepted: list[float] = []
    stopped = [False]

    def callback(xk: np.ndarray) -> None:
        accepted.append(last[0])
        w = STOP_WINDOW
        if len(accepted) > w and accepted[-w - 1] - accepted[-1] <= w * model.tol * max(abs(accepted[-1]), 1.0):
            stopped[0] = True
        if trace:
            model.history.append(last[0])
            model.trace.append((time.perf_counter() - model._fit_start, count[0], last[0]))
            if report is not None:
                report(1, last[0])
        if stopped[0]:
            raise StopIteration

    res = minimize(fun, x0, jac=True, method="L-BFGS-B", callback=callback,
                   options={"maxiter": int(iters), "maxfun": int(iters * 1.5) + 10, "maxcor": 50,
                            "ftol": 0.0, "gtol": 1e-6})
    assign(np.asarray(res.x, dtype=np.float64))
    model.fit_message = (f"CONVERGENCE: objective changed by at most {STOP_WINDOW} x tol over the last "
                        f"{STOP_WINDOW} iterations" if stopped[0] else str(res.message))
    return int(res.nit), count[0], bool(res.status == 0 or stopped[0])
