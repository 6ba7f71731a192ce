"""rehabgp: shared back-constrained GP-LVMs for robot coaches in physical rehabilitation.

Implements and extends Devanne & Nguyen, "Generating Shared Latent Variables for Robots to
Imitate Human Movements and Understand their Physical Limitations" (ECCV Workshops 2018).
"""
from __future__ import annotations

from typing import Any

__version__ = "0.1.0"

from rehabgp.errors import RehabgpError  # noqa: E402

__all__ = ["SharedGPLVM", "BodyPartModel", "RehabgpError", "__version__"]


def __getattr__(name: str) -> Any:
    # the models import torch (seconds): loaded on first use, so that the commands answer --help at once
    if name in ("SharedGPLVM", "BodyPartModel"):
        from rehabgp import models

        return getattr(models, name)
    raise AttributeError(f"module 'rehabgp' has no attribute {name!r}")
