"""The ideal motion: GMM over (time, latent) points, GMR, and temporal alignment."""
from rehabgp.motion.alignment import align_demonstrations, dtw, dtw_align, resample
from rehabgp.motion.gmm import GaussianMixture
from rehabgp.motion.gmr import (GaussianMixtureRegression, IdealMotion, cross_validated_components,
                                fit_ideal_motion, gmr)
from rehabgp.motion.ideal import IdealRobotMotion, ideal_robot_motion

__all__ = [
    "GaussianMixture",
    "GaussianMixtureRegression",
    "gmr",
    "IdealMotion",
    "fit_ideal_motion",
    "cross_validated_components",
    "resample",
    "dtw",
    "dtw_align",
    "align_demonstrations",
    "IdealRobotMotion",
    "ideal_robot_motion",
]
