"""The training views of :class:`~rehabgp.models.gplvm.SharedGPLVM`: checked, paired and given their scales."""
from __future__ import annotations

from typing import Any, Mapping

import numpy as np
import torch

from rehabgp.errors import DataError

__all__ = ["paired_views", "view_scales"]


def paired_views(views: Mapping[str, Any], latent_dim: int, device: torch.device) -> dict[str, torch.Tensor]:
    """``{name: (N, D) float64 tensor}`` on ``device``, or a :class:`~rehabgp.errors.DataError` naming the view.

    :param views: ``{name: array-like}``, rows paired across views.
    :param latent_dim: the model's ``Q``: a fit needs at least ``max(3, Q + 1)`` frames.
    """
    if not views:
        raise DataError("fit needs at least one view")
    out: dict[str, torch.Tensor] = {}
    n = None
    for name, Y in views.items():
        try:
            arr = np.asarray(Y, dtype=np.float64)
        except (TypeError, ValueError):
            raise DataError(f"view {name!r}: expected an (N, D) array of numbers, got {type(Y).__name__} "
                            "that is not one (text, or rows of different lengths)") from None
        if arr.ndim != 2 or arr.shape[1] == 0:
            raise DataError(f"view {name!r}: expected an (N, D) array with D >= 1, got shape {arr.shape}")
        if not np.all(np.isfinite(arr)):
            raise DataError(f"view {name!r}: holds NaN or inf values")
        if n is None:
            n = arr.shape[0]
        elif arr.shape[0] != n:
            raise DataError(f"view {name!r}: {arr.shape[0]} rows, other views have {n} (rows must be paired)")
        out[name] = torch.as_tensor(arr, device=device)
    if n is not None and n < max(3, latent_dim + 1):
        raise DataError(f"need at least {max(3, latent_dim + 1)} paired frames to fit, got {n}")
    return out


def view_scales(Y: torch.Tensor, standardise: str) -> torch.Tensor:
    """Each column's scale ``(D,)``: its standard deviation (``"column"``) or the view's root mean variance
    (``"view"``); a constant column keeps scale 1 (so it is centred, not blown up)."""
    std = Y.std(0)
    if standardise == "view":
        std = torch.full_like(std, float(torch.sqrt((std ** 2).mean())))
    return torch.where(std > 1e-8 * (1.0 + Y.abs().max()), std, torch.ones_like(std))
