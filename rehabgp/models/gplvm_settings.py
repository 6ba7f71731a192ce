"""The checks of :class:`~rehabgp.models.gplvm.SharedGPLVM`'s arguments: each refuses a bad value in one
:class:`~rehabgp.errors.ConfigError` naming the argument and what it accepts."""
from __future__ import annotations

import logging
import math
import numbers
from typing import Any, Mapping

from rehabgp.errors import ConfigError

log = logging.getLogger("rehabgp.models.gplvm")

__all__ = ["check_choices", "check_counts", "check_warm_start", "check_restarts", "check_view_weights",
           "inducing_of_fit"]


def _whole(value: Any) -> bool:
    """An integer (a bool is not one; numpy integers are)."""
    return isinstance(value, numbers.Integral) and not isinstance(value, bool)


def check_choices(latent_dim: Any, optimizer: Any, standardise: Any, init: Any, max_iter: Any = 1,
                  noise: Any = 0.1) -> None:
    """The latent dimension (an integer ``>= 1``), the iteration cap (an integer ``>= 1``), the initial noise
    variance (a positive number) and the named choices."""
    try:
        good_noise = not isinstance(noise, bool) and math.isfinite(float(noise)) and float(noise) > 0
    except (TypeError, ValueError):
        good_noise = False
    if not good_noise:
        raise ConfigError(f"noise (the initial noise variance) must be a positive number, got {noise!r}")
    if not _whole(latent_dim) or latent_dim < 1:
        raise ConfigError(f"latent_dim must be an integer >= 1, got {latent_dim!r}")
    if not _whole(max_iter) or max_iter < 1:
        raise ConfigError(f"max_iter must be an integer >= 1, got {max_iter!r}")
    if optimizer not in ("lbfgs", "torch_lbfgs", "adam"):
        raise ConfigError(f"optimizer must be 'lbfgs', 'torch_lbfgs' or 'adam', got {optimizer!r}")
    if standardise not in ("view", "column"):
        raise ConfigError(f"standardise must be 'view' or 'column', got {standardise!r}")
    if init not in ("pca", "pca_back"):
        raise ConfigError(f"init must be 'pca' or 'pca_back', got {init!r}")


def check_counts(inducing: Any, back_centres: Any, max_exact_frames: Any) -> None:
    """The sizes: inducing points (``None``, ``"auto"`` or a positive int), back-constraint centres and the
    exact model's largest number of frames (``None`` or a positive int)."""
    if inducing is not None and inducing != "auto":
        try:
            bad = isinstance(inducing, bool) or int(inducing) < 1
        except (TypeError, ValueError):
            bad = True
        if bad:
            raise ConfigError(f"inducing must be null (exact model), a positive number of inducing points or "
                              f"'auto', got {inducing!r}")
    if back_centres is not None and (isinstance(back_centres, bool) or int(back_centres) < 1):
        raise ConfigError(f"back_centres must be null or a positive int, got {back_centres!r}")
    if max_exact_frames is not None and (isinstance(max_exact_frames, bool) or int(max_exact_frames) < 1):
        raise ConfigError(f"max_exact_frames must be null or a positive int, got {max_exact_frames!r}")


def check_warm_start(warm_start: Any, warm_levels: Any, warm_iters: Any) -> None:
    """The warm start: ``None``, a fraction in (0, 1) or a number of frames >= 2; its levels and share of the
    iterations."""
    if warm_start is not None:
        bad = isinstance(warm_start, bool) or not isinstance(warm_start, (int, float))
        if bad or (isinstance(warm_start, float) and not 0.0 < warm_start < 1.0) or (
                isinstance(warm_start, int) and warm_start < 2):
            raise ConfigError(f"warm_start must be null, a fraction in (0, 1) or a number of frames >= 2, "
                              f"got {warm_start!r}")
    if isinstance(warm_levels, bool) or not isinstance(warm_levels, int) or warm_levels < 1:
        raise ConfigError(f"warm_levels must be a positive int, got {warm_levels!r}")
    if not 0.0 < float(warm_iters) <= 1.0:
        raise ConfigError(f"warm_iters must be a fraction in (0, 1], got {warm_iters!r}")


def check_restarts(restarts: Any, restart_scale: Any) -> None:
    """Restarts: a positive int; their scale ``>= 0``."""
    if isinstance(restarts, bool) or not isinstance(restarts, int) or restarts < 1:
        raise ConfigError(f"restarts must be a positive int, got {restarts!r}")
    if not float(restart_scale) >= 0.0:
        raise ConfigError(f"restart_scale must be >= 0, got {restart_scale!r}")


def check_view_weights(view_weights: Mapping[str, float] | None) -> dict[str, float]:
    """``{view: weight}`` with positive finite weights (``ConfigError`` otherwise)."""
    if view_weights is None:
        return {}
    if not isinstance(view_weights, Mapping):
        raise ConfigError(f"view_weights must be a mapping {{view name: weight}}, got {view_weights!r}")
    out: dict[str, float] = {}
    for name, weight in view_weights.items():
        bad = isinstance(weight, bool) or not isinstance(weight, (int, float))
        if bad or not math.isfinite(float(weight)) or float(weight) <= 0.0:
            raise ConfigError(f"view_weights[{name!r}] must be a positive number, got {weight!r}")
        out[str(name)] = float(weight)
    return out


def inducing_of_fit(inducing: int | str | None, max_exact_frames: int | None, n_frames: int) -> int | str | None:
    """The inducing setting a fit on ``n_frames`` uses: ``inducing``, or ``"auto"`` (with a warning) where the exact
    model was asked for on more than ``max_exact_frames`` frames: its evaluations cost ``N^3`` and its ``N x N``
    matrices ``N^2`` (800 MB each at 10,000 frames)."""
    if inducing is not None or max_exact_frames is None or n_frames <= max_exact_frames:
        return inducing
    from rehabgp.models.sparse import inducing_points

    log.warning("%d training frames is more than max_exact_frames=%d: fitting the sparse model "
                "(inducing=auto, %d inducing points) instead of the exact one; max_exact_frames=null keeps "
                "the exact model", n_frames, max_exact_frames, inducing_points(n_frames, "auto"))
    return "auto"
