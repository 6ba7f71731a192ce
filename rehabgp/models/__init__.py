"""Models: the shared back-constrained GP-LVM and its body-part composition."""
from rehabgp.models.backconstraint import RBFBackConstraint
from rehabgp.models.body_parts import BodyPartModel, resolve_parts
from rehabgp.models.gplvm import FitResult, GPView, SharedGPLVM
from rehabgp.models.gpr import GPRegressor
from rehabgp.models.kernels import make_kernel
from rehabgp.models.persistence import load_model, save_model

__all__ = ["SharedGPLVM", "GPRegressor", "GPView", "FitResult", "RBFBackConstraint", "BodyPartModel", "resolve_parts",
           "make_kernel", "save_model", "load_model"]
