"""Small paired data sets and tiny fitted models shared by the model tests (imported by name:
the test folders are not packages, so this module's name is unique across them)."""
from __future__ import annotations

import numpy as np
import torch

from rehabgp.models import BodyPartModel, SharedGPLVM


def paired_views(n: int = 15, seed: int = 0) -> dict[str, np.ndarray]:
    """Two views of one 1-D phase: a 3-D "human" loop and a 2-D "robot" curve, lightly noisy."""
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, 1.0, n)
    human = np.stack([np.sin(2 * np.pi * t), np.cos(2 * np.pi * t), 0.5 * t], 1)
    robot = np.stack([40.0 * np.sin(2 * np.pi * t) - 10.0, 25.0 * t ** 2], 1)
    return {"human": human + 0.02 * rng.standard_normal(human.shape),
            "robot": robot + 0.5 * rng.standard_normal(robot.shape)}


def fitted_gplvm(n: int = 15, max_iter: int = 8, **kwargs) -> tuple[SharedGPLVM, dict[str, np.ndarray]]:
    views = paired_views(n)
    model = SharedGPLVM(latent_dim=2, max_iter=max_iter, **kwargs).fit(views, back_view="human")
    return model, views


def body_part_data(n: int = 20, seed: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """Human features ``(n, 6)`` and robot angles ``(n, 4)``: two independent "arms"."""
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, 1.0, n)
    a, b = np.sin(2 * np.pi * t), np.cos(3 * np.pi * t)
    human = np.stack([a, a ** 2, 0.3 * t, b, b * t, -t], 1) + 0.01 * rng.standard_normal((n, 6))
    robot = np.stack([30 * a, -20 * a ** 2, 45 * b, 10 * b + 5 * t], 1) + 0.3 * rng.standard_normal((n, 4))
    return human, robot


BODY_PARTS = {"left": {"human": [0, 1, 2], "robot": [0, 1]},
              "right": {"human": [3, 4, 5], "robot": [2, 3], "latent_dim": 1}}


def fitted_body_parts(max_iter: int = 6) -> tuple[BodyPartModel, np.ndarray, np.ndarray]:
    human, robot = body_part_data()
    model = BodyPartModel(BODY_PARTS, {"latent_dim": 2, "max_iter": max_iter}, human_view="therapist",
                          robot_view="robot", human_dim=6, robot_names=["a", "b", "c", "d"],
                          human_names=[f"h{i}" for i in range(6)])
    return model.fit(human, robot), human, robot


def objective_differences(model, param, indices, h: float) -> np.ndarray:
    """Central differences of ``model.objective()`` in the flat entries ``indices`` of ``param`` (restored after)."""
    flat = param.data.view(-1)
    numeric = []
    for i in indices:
        old = float(flat[i])
        with torch.no_grad():
            flat[i] = old + h
            up = float(model.objective())
            flat[i] = old - h
            down = float(model.objective())
            flat[i] = old
        numeric.append((up - down) / (2 * h))
    return np.array(numeric)
