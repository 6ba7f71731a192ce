"""Helpers of the adaptation tests (imported by the test modules of this folder)."""
from __future__ import annotations

import numpy as np


def robot_rmse(model, features, role, truth):
    from rehabgp.evaluation import resample_to, rmse

    mean, _ = model.map_to_robot(features, role)
    return rmse(mean, resample_to(truth, features.shape[0]))


def snapshot(model, features, role="therapist"):
    """Everything a role predicts for ``features``: latents, robot mean/variance and joint samples."""
    lat = model.latent(features, role)
    mean, var = model.predict_robot(lat)
    return {"latent": {p: x.copy() for p, x in lat.items()}, "mean": mean, "var": var,
            "samples": model.sample_robot(lat, n_samples=3, seed=1)}


def assert_same(a, b):
    for p in a["latent"]:
        np.testing.assert_array_equal(a["latent"][p], b["latent"][p])
    for k in ("mean", "var", "samples"):
        np.testing.assert_array_equal(a[k], b[k])
