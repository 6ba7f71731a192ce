"""The shared back-constrained GP-LVM (Shon et al. 2006; Lawrence & Quinonero-Candela 2006).

Latent points ``X`` (``N x Q``) are shared by every view; ``X = h(Y_b; W)`` is an RBF
back constraint over the training points of one view (the human one by default).
Each view ``v`` has its own GP mapping ``f_v ~ GP(0, k_v(X, X'))`` with its own kernel
hyperparameters and noise. ``W`` and all hyperparameters maximise the joint log
marginal likelihood ``sum_v log N(Y_v | 0, K_v(X) + s_v^2 I)`` (plus log priors, if any).
Data are standardised per column; everything runs in float64.
"""
from __future__ import annotations

import logging
import math
from typing import Any, Callable, Mapping

import torch
from pyro.contrib.gp.parameterized import Parameterized
from torch import nn

from rehabgp.errors import ConfigError, DataError, NumericalError
from rehabgp.models.backconstraint import RBFBackConstraint, median_bandwidth
from rehabgp.models.device import resolve_device
from rehabgp.models.gplvm_data import paired_views, view_scales
from rehabgp.models.gplvm_settings import (check_choices, check_counts, check_restarts, check_view_weights,
                                             check_warm_start, inducing_of_fit)
from rehabgp.models.gplvm_state import GPLVMState
from rehabgp.models.kernels import kernel_spec, make_kernel, prior_spec
from rehabgp.models.inference import LatentInference
from rehabgp.models.initialisation import pca_latent
from rehabgp.models.objective import JointObjective
from rehabgp.models.persistence import ModelFile
from rehabgp.models.sparse import SparseGPView, inducing_points, kmeans
from rehabgp.models.training import FitResult, exact_warm_start, optimise, sparse_warm_frames
from rehabgp.models.views import GPView

__all__ = ["GPView", "SparseGPView", "SharedGPLVM", "FitResult"]

log = logging.getLogger(__name__)

#: default number of back-constraint centres of the sparse model (k-means of the back-view data)
SPARSE_BACK_CENTRES = 256
#: relative ridge of the sparse model's back-constraint least squares onto a warm start's latent points. The
#: default ``1e-3`` (a PCA start: a rough target) missed the exact warm start's layout by 4-10 % of its spread
#: on the benchmark's 1,000 frames and cost the sparse fit most of its held-out accuracy; at ``1e-9`` it
#: follows it to about 0.1 %
SPARSE_WARM_RIDGE = 1e-9


class SharedGPLVM(GPLVMState, LatentInference, JointObjective, ModelFile, Parameterized):
    """A shared GP-LVM whose latent points come from an RBF back constraint.

    >>> m = SharedGPLVM(latent_dim=2, kernel="rbf")
    >>> m.fit({"human": Y, "robot": Z}, back_view="human", max_iter=500)   # doctest: +SKIP
    >>> X = m.latent({"human": Y_new}); mean, var = m.predict("robot", X)  # doctest: +SKIP

    :param latent_dim: ``Q``, the latent dimension.
    :param kernel: kernel name (``rbf``, ``matern32``, ``matern52``, ``rq``), a mapping of
        :func:`~rehabgp.models.kernels.make_kernel` arguments, or a partial of it.
    :param noise: initial noise variance of every view (standardised units).
    :param noise_prior: optional prior on each view's noise variance.
    :param bandwidth: back-constraint RBF bandwidth; ``None``: ``bandwidth_scale`` x the median
        pairwise distance of the standardised back-view data.
    :param bandwidth_scale: factor on the median heuristic.
    :param optimizer: ``lbfgs`` (default: SciPy's L-BFGS-B, 50 correction pairs, Moré-Thuente line search),
        ``torch_lbfgs`` (``torch.optim.LBFGS`` with a strong Wolfe line search) or ``adam``.
    :param max_iter: optimiser iterations.
    :param lr: learning rate (Adam) or initial step (``torch_lbfgs``).
    :param tol: the optimiser stops when the objective fell by at most ``tol x max(|f|, 1)`` per iteration on
        average over the last :data:`~rehabgp.models.training.STOP_WINDOW` iterations (L-BFGS-B: also when the largest gradient
        entry is under ``1e-6``). A window, not one iteration: L-BFGS often makes one small step in a
        long descent, and SciPy's one-step ``ftol`` stopped there, far from the optimum.
    :param init: latent initialisation: ``pca`` of the concatenated standardised views, or ``pca_back``.
    :param seed: random seed (used by initialisation tie-breaks and sampling).
    :param inducing: ``None`` for the exact model; an int ``M`` for the sparse variant: each view a
        :class:`~rehabgp.models.sparse.SparseGPView` with ``M`` inducing inputs learned in the latent space
        (initialised by k-means of the initial latent points: with the warm start, those of every frame through
        the exact warm-start model's back constraint), and the back constraint over
        ``max(M, 256)`` centres (k-means of the back-view data) unless ``back_centres`` says otherwise;
        ``"auto"``: ``M`` chosen from the number of frames ``N`` at each fit
        (:func:`~rehabgp.models.sparse.inducing_points`: ``N M^2`` kept near a fixed budget, 192 at 1,000 frames,
        96 at 4,000, at least 64 and at most 256).
    :param max_exact_frames: with ``inducing=None``, a fit on more frames than this is the sparse model with
        ``inducing="auto"`` instead (a warning says so; the model file records it): the exact model's evaluation
        costs ``O(N^3)`` and holds ``N x N`` matrices (tens of minutes a fit on two cores past 2,000 frames, 800 MB
        a matrix at 10,000), where the sparse one at 4,000 frames was as accurate held out as the exact one at
        1,000 (``benchmarks/README.md``). ``None``: exact whatever ``N``.
    :param back_centres: number of back-constraint centres: ``None`` for every training point (exact model)
        or ``max(inducing, 256)`` (sparse model: its cost is ``N x centres``, linear in ``N``); an int picks
        that many k-means centres of the back-view data.
    :param warm_start: exact model with L-BFGS-B only: first fit on a subsample of evenly spaced frames for up
        to half the iterations (the back constraint keeps all its centres, so the parameters carry over; an exact
        evaluation on ``n`` of ``N`` frames costs ``(n / N)^3`` of a full one), then on all frames from
        there. A float in ``(0, 1)`` is the fraction of the frames (default ``0.5``; only where that is at
        least :data:`~rehabgp.models.training.WARM_START_MIN` frames), an int a number of frames (at most ``N / 2``), ``None`` none.
        On the benchmark data it reaches a given objective in about half the full evaluations.
        Sparse model: first the exact model on that many evenly spaced frames (a fraction capped at
        :data:`~rehabgp.models.training.SPARSE_WARM_MAX`), for ``warm_iters`` of the iterations; its kernel
        hyperparameters and noises, and every frame's latent point through its back constraint (hence the
        k-means inducing inputs), start the sparse fit; the sparse back constraint is fitted to those latent points
        with a small ridge (:data:`SPARSE_WARM_RIDGE`), so that it starts from the warm start's layout.
    :param warm_levels: warm-start stages: the last on ``warm_start``'s frames, each earlier one on half the frames
        of the next (while at least :data:`~rehabgp.models.training.WARM_START_MIN`), smallest first.
    :param warm_iters: each warm-start stage's iteration budget, as a fraction of ``max_iter``.
    :param standardise: ``"view"``: centre each column and divide a whole view by one scale (its
        columns keep their relative sizes, so low-motion, noise-dominated columns are not blown up);
        ``"column"``: divide each column by its own standard deviation.
    :param view_weights: ``{view: w}``, a factor on that view's log marginal in the training objective
        (others 1), e.g. ``{"robot": 8}`` so that a few robot motors shape the latent space as much as
        many human features; :meth:`log_likelihood` stays the plain, unweighted sum.
    :param restarts: optimisations from different starts (the PCA one, then PCA plus a seeded random
        mix of the leading principal components); the lowest objective is kept (``restart_chosen``).
    :param restart_scale: size of that mix, relative to the unit-variance PCA start.
    :param device: where the fit and prediction run, float64 throughout: ``cpu`` (default), ``cuda``, ``cuda:N``,
        or ``auto`` (cuda where torch sees a GPU); :mod:`rehabgp.models.device`. Arrays in and out stay numpy; the
        numpy path for a few points stays on the CPU; a saved model loads on the CPU (:meth:`to_device` moves it).
    """

    #: use the fused objective (:mod:`rehabgp.models.fused`) where every view's kernel allows it
    fused: bool = True

    def __init__(self, latent_dim: int = 2, kernel: Any = "rbf", noise: float = 0.1, noise_prior: Any = None,
                 bandwidth: float | None = None, bandwidth_scale: float = 1.0, optimizer: str = "lbfgs",
                 max_iter: int = 500, lr: float = 1.0, tol: float = 1e-7, init: str = "pca", seed: int = 0,
                 inducing: int | str | None = None, standardise: str = "view", back_centres: int | None = None,
                 warm_start: int | float | None = 0.5, view_weights: Mapping[str, float] | None = None,
                 restarts: int = 1, restart_scale: float = 0.5, warm_levels: int = 1, warm_iters: float = 0.5,
                 device: str = "cpu", max_exact_frames: int | None = 2000):
        super().__init__()
        #: the ``torch.device`` every tensor of the model lives on (``auto`` resolved)
        self.device = resolve_device(device)
        check_choices(latent_dim=latent_dim, optimizer=optimizer, standardise=standardise, init=init,
                      max_iter=max_iter, noise=noise)
        self.latent_dim = int(latent_dim)
        self.kernel_config = kernel_spec(kernel)
        make_kernel(input_dim=self.latent_dim, **self.kernel_config)  # fail early on a bad kernel
        self.noise_init = float(noise)
        self.noise_prior_config = prior_spec(noise_prior)
        self.bandwidth = None if bandwidth is None else float(bandwidth)
        self.bandwidth_scale = float(bandwidth_scale)
        self.optimizer = optimizer
        self.max_iter = int(max_iter)
        self.lr = float(lr)
        self.tol = float(tol)
        self.init = init
        self.seed = int(seed)
        check_counts(inducing=inducing, back_centres=back_centres, max_exact_frames=max_exact_frames)
        self.inducing = None if inducing is None else inducing if inducing == "auto" else int(inducing)
        #: the inducing setting of the current fit: ``inducing``, or ``"auto"`` where a fit switched past
        #: ``max_exact_frames`` (the configured ``inducing`` stays as given, so a refit on fewer frames is exact)
        self.fit_inducing = self.inducing
        self.back_centres = None if back_centres is None else int(back_centres)
        self.max_exact_frames = None if max_exact_frames is None else int(max_exact_frames)
        check_warm_start(warm_start, warm_levels, warm_iters)
        self.warm_start = warm_start
        self.warm_levels, self.warm_iters = int(warm_levels), float(warm_iters)
        self.view_weights = check_view_weights(view_weights)
        check_restarts(restarts, restart_scale)
        self.restarts, self.restart_scale = int(restarts), float(restart_scale)
        #: the restart whose optimum was kept (0 without restarts)
        self.restart_chosen = 0
        self.standardise = standardise
        self.views = nn.ModuleDict()
        self.back_constraints = nn.ModuleDict()
        self.back_view: str | None = None
        self.view_names: list[str] = []
        self._means: dict[str, torch.Tensor] = {}
        self._stds: dict[str, torch.Tensor] = {}
        self.fit_result: FitResult | None = None
        self.history: list[float] = []
        self.trace: list[tuple[float, int, float]] = []

    # ------------------------------------------------------------------ configuration
    def config(self) -> dict[str, Any]:
        """The constructor arguments (JSON-serialisable), as stored in a model file."""
        return {"latent_dim": self.latent_dim, "kernel": self.kernel_config, "noise": self.noise_init,
                "noise_prior": self.noise_prior_config, "bandwidth": self.bandwidth,
                "bandwidth_scale": self.bandwidth_scale, "optimizer": self.optimizer, "max_iter": self.max_iter,
                "lr": self.lr, "tol": self.tol, "init": self.init, "seed": self.seed, "inducing": self.inducing,
                "standardise": self.standardise, "back_centres": self.back_centres,
                "warm_start": self.warm_start, "warm_levels": self.warm_levels, "warm_iters": self.warm_iters,
                "view_weights": dict(self.view_weights), "restarts": self.restarts,
                "restart_scale": self.restart_scale, "device": str(self.device),
                "max_exact_frames": self.max_exact_frames}

    @property
    def is_fitted(self) -> bool:
        return self.back_view is not None

    def _check_fitted(self) -> None:
        if not self.is_fitted:
            raise ConfigError("the model is not fitted: call fit() or load() first")

    # ------------------------------------------------------------------ data handling
    def _standardise(self, name: str, Y: torch.Tensor) -> torch.Tensor:
        return (Y - self._means[name]) / self._stds[name]

    # ------------------------------------------------------------------ fitting
    def build(self, views: Mapping[str, Any], back_view: str, restart: int = 0,
              initial_latent: torch.Tensor | None = None) -> "SharedGPLVM":
        """Set up standardisation, views and back constraint for ``views`` without optimising.

        :param restart: ``0`` starts from PCA; ``r > 0`` from PCA plus the ``r``-th seeded mix of leading components.
        :param initial_latent: ``(N, Q)`` latent points to start from instead (e.g. a warm start's).
        """
        data = paired_views(views, self.latent_dim, self.device)
        if back_view not in data:
            raise ConfigError(f"back_view {back_view!r} is not one of the views {sorted(data)}")
        unknown = sorted(set(self.view_weights) - set(data))
        if unknown:
            raise ConfigError(f"view_weights names {unknown}, which are not views of this model {sorted(data)}")
        torch.manual_seed(self.seed)
        self.view_names = list(data)
        self.back_view = back_view
        self._means = {k: v.mean(0) for k, v in data.items()}
        self._stds = {k: view_scales(v, self.standardise) for k, v in data.items()}
        self._small_std, self._small_bc = {}, {}  # numpy copies for small batches (see latent, predict)
        std_data = {k: self._standardise(k, v) for k, v in data.items()}
        if initial_latent is None:
            X0 = pca_latent(std_data, self.latent_dim, self.seed, self.view_weights,
                            back_view if self.init == "pca_back" else None, restart, self.restart_scale)
        else:
            X0 = initial_latent
        Yb = std_data[back_view]
        if Yb.shape[0] > 1 and bool((Yb == Yb[:1]).all()):
            raise DataError(f"view {back_view!r}: every frame is the same, so the back constraint has nothing to "
                            "tell frames apart by (a sensor that tracked no movement?)")
        self.register_buffer("_Yback", Yb)
        bandwidth = self.bandwidth or self.bandwidth_scale * median_bandwidth(Yb)
        n_centres = self.back_centres
        m = inducing_points(Yb.shape[0], self.fit_inducing)
        if n_centres is None and m is not None:
            n_centres = max(m, SPARSE_BACK_CENTRES)
        centres = Yb if n_centres is None or n_centres >= Yb.shape[0] else kmeans(Yb, n_centres, seed=self.seed)
        bc = RBFBackConstraint(centres, self.latent_dim, bandwidth)
        if self.is_sparse and initial_latent is not None:
            # follow the warm start's layout closely (see SPARSE_WARM_RIDGE); the PCA start keeps its ridge
            bc.initialise(Yb, X0, ridge=SPARSE_WARM_RIDGE)
        else:
            bc.initialise(Yb, X0)
        self.back_constraints = nn.ModuleDict({back_view: bc})
        self._phi_cache = None
        Z0 = None if m is None else kmeans(X0, m, seed=self.seed + 1)
        views_mod = nn.ModuleDict()
        for name, Y in std_data.items():
            kernel = make_kernel(input_dim=self.latent_dim, **self.kernel_config)
            views_mod[name] = self._make_view(name, Y, kernel, Z0)
        self.views = views_mod
        return self

    def _make_view(self, name: str, Y: torch.Tensor, kernel: nn.Module, Z: torch.Tensor | None) -> nn.Module:
        kernel = kernel.to(self.device)
        if self.fit_inducing is None:
            return GPView(name, Y, kernel, noise=self.noise_init, noise_prior=self.noise_prior_config)
        return SparseGPView(name, Y, kernel, Z, noise=self.noise_init, noise_prior=self.noise_prior_config)

    @property
    def is_sparse(self) -> bool:
        """Whether the current fit (or the next one's build) is the sparse model."""
        return self.fit_inducing is not None

    def fit(self, views: Mapping[str, Any], back_view: str = "human", max_iter: int | None = None,
            progress: bool | str | Callable[[int, float], None] = False) -> "SharedGPLVM":
        """Learn the back-constraint weights and every view's hyperparameters.

        :param views: ``{name: (N, D_v) array}``, rows paired across views.
        :param back_view: the view the back constraint reads (the human one).
        :param max_iter: optimiser iterations (default: the constructor's).
        :param progress: show a progress bar (a string is used as its label), or a callable
            ``report(iterations, nll)`` called after each step (e.g. a part of a :class:`FitProgress`).
        """
        import copy
        import time

        if max_iter is not None:
            check_choices(self.latent_dim, self.optimizer, self.standardise, self.init, max_iter=max_iter,
                          noise=self.noise_init)
        iters = self.max_iter if max_iter is None else int(max_iter)
        n_frames = len(next(iter(views.values()), ()))
        self.fit_inducing = inducing_of_fit(self.inducing, self.max_exact_frames, n_frames)
        start = time.perf_counter()
        best: tuple | None = None
        for restart in range(self.restarts):
            exact, initial, exact_evals = None, None, 0
            if restart == 0 and sparse_warm_frames(self, len(next(iter(views.values()), ()))):
                initial, exact, exact_evals = exact_warm_start(self, dict(views), back_view, iters)
            self.build(views, back_view, restart=restart, initial_latent=initial)
            if exact is not None:
                self._adopt_hyperparameters(exact)
            outcome = optimise(self, iters, progress, restart)
            outcome = outcome[:3] + (outcome[3] + exact_evals,)
            with torch.no_grad():
                value = float(self.objective())
            if self.restarts == 1:
                break
            if best is None or (math.isfinite(value) and not value >= best[0]):
                best = (value, copy.deepcopy(self.state_dict()), outcome, list(self.history), list(self.trace), restart)
        if best is not None:
            self.load_state_dict(best[1])
            outcome, self.history, self.trace, self.restart_chosen = best[2], best[3], best[4], best[5]
        n_iter, evaluations, converged, warm_evals = outcome
        self._condition()
        ll = self.log_likelihood()
        if not math.isfinite(ll):
            raise NumericalError("the fitted log likelihood is not finite; try another initialisation or more noise")
        self.fit_result = FitResult(ll, n_iter, evaluations, time.perf_counter() - start, converged, warm_evals)
        return self

    def _adopt_hyperparameters(self, other: "SharedGPLVM") -> None:
        """Each view's kernel hyperparameters and noise from ``other`` (same views and kernels)."""
        with torch.no_grad():
            for name, view in self.views.items():
                view.kernel.load_state_dict(other.views[name].kernel.state_dict())
                view.noise_unconstrained.copy_(other.views[name].noise_unconstrained)

    def _condition(self) -> None:
        with torch.no_grad():
            X = self._latent_train()
        for view in self.views.values():
            view.condition(X)
        self._X_train = X.detach()

    def to_device(self, device: str = "cpu") -> "SharedGPLVM":
        """Move the model (fitted or not) to ``device`` (see the ``device`` argument), in place; returns it."""
        self.device = resolve_device(device)
        self.to(self.device)
        self._means = {k: v.to(self.device) for k, v in self._means.items()}
        self._stds = {k: v.to(self.device) for k, v in self._stds.items()}
        self._phi_cache, self._small_std, self._small_bc = None, {}, {}
        if self.is_fitted:
            self._condition()  # the prediction caches, factorised again on the device
        return self
