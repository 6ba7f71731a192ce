"""``rehabgp-predict``: map a human recording to robot angles and write a pypot Move JSON."""
from __future__ import annotations

import logging
from typing import Any

import numpy as np
from omegaconf import DictConfig

from rehabgp.cli.app import hydra_command, launch_dir, output_dir, resolve_input
from rehabgp.errors import ConfigError
from rehabgp.io import check_output
from rehabgp.tracking import tracked_run
from rehabgp.workflow import configure_threads, load_trained

__all__ = ["run", "main"]

log = logging.getLogger("rehabgp.predict")


def _required(cfg: DictConfig, key: str) -> str:
    value = cfg.get(key)
    if value in (None, "", "???"):
        raise ConfigError(f"{key}=... is required (e.g. rehabgp-predict model_path=model.pt input=rec.txt "
                          "output=move.json)")
    return str(value)


def run(cfg: DictConfig) -> dict[str, Any]:
    """Map ``cfg.input`` through the model at ``cfg.model_path`` and write ``cfg.output``."""
    from rehabgp.data.loaders import load_recording
    from rehabgp.data.move import save_move

    configure_threads(cfg)
    model_path = resolve_input(cfg, _required(cfg, "model_path"))
    input_path = resolve_input(cfg, _required(cfg, "input"))
    out = resolve_input(cfg, _required(cfg, "output"))
    overwrite = bool(cfg.get("overwrite", False))
    check_output(out, overwrite)
    trained = load_trained(model_path)
    role = cfg.get("role") or trained.model.human_view
    if role not in trained.model.roles:
        raise ConfigError(f"role {role!r} is not in the model at {model_path} (it has {trained.model.roles}); "
                          "adapt the model with rehabgp-adapt first")
    with tracked_run(cfg, run_name="predict", base_dir=launch_dir(cfg), output_dir=output_dir(cfg)) as logger:
        recording = load_recording(input_path)
        mean, var = trained.map_recording(recording, role=role)
        spec = trained.robot_space.spec
        low, high = spec.limit_arrays(trained.robot_space.motors)
        clipped = int(((mean < low) | (mean > high)).sum())
        if clipped and cfg.get("clip_to_limits", True):
            log.warning("%d predicted angles beyond the robot's limits were clipped", clipped)
            mean = np.clip(mean, low, high)
        fps = float(cfg.get("fps") or recording.fps)
        save_move(mean, trained.robot_space.motors, out, fps=fps, overwrite=overwrite)
        metrics = {"frames": float(mean.shape[0]), "clipped_angles": float(clipped),
                   "mean_predictive_std_deg": float(np.sqrt(var).mean())}
        logger.metrics(metrics)
        logger.artifact(out)
    print(f"{mean.shape[0]} frames of {len(trained.robot_space.motors)} motors written to {out}")
    return {"output": str(out), **metrics}


main = hydra_command("predict", run, prog="rehabgp-predict")
