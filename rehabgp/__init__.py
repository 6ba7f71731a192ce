"""rehabgp: shared back-constrained GP-LVMs for robot coaches in physical rehabilitation.

Implements and extends Devanne & Nguyen, "Generating Shared Latent Variables for Robots to
Imitate Human Movements and Understand their Physical Limitations" (ECCV Workshops 2018).
"""
__version__ = "0.1.0"

from rehabgp.errors import RehabgpError  # noqa: E402
from rehabgp.models import BodyPartModel, SharedGPLVM  # noqa: E402

__all__ = ["SharedGPLVM", "BodyPartModel", "RehabgpError", "__version__"]
