"""``rehabgp-train``: fit the body-part model, write ``model.pt``, log the run."""
from __future__ import annotations

import json
import logging
from typing import Any

from omegaconf import DictConfig

from rehabgp.cli.app import hydra_command
from rehabgp.paths import launch_dir, output_dir

__all__ = ["run", "main"]

log = logging.getLogger("rehabgp.train")


def run(cfg: DictConfig) -> dict[str, Any]:
    """Train on ``cfg.data`` and save the model; returns the training metrics and the model path."""
    from rehabgp.io import check_output, check_suffix
    from rehabgp.tracking import tracked_run
    from rehabgp.workflow import resolve_output, train, training_source

    out = check_suffix(resolve_output(cfg, cfg.output), ".pt", "a model file")
    overwrite = bool(cfg.overwrite)
    check_output(out, overwrite)
    source = training_source(cfg)  # bad data is said before the run opens
    with tracked_run(cfg, run_name="train", base_dir=launch_dir(cfg), output_dir=output_dir(cfg)) as logger:
        trained, metrics, _ = train(cfg, source=source)
        trained.save(out, overwrite=overwrite)
        logger.metrics(metrics)
        logger.artifact(out)
        logger.json(metrics, "train_metrics.json")
    print(f"model written to {out}")
    print(json.dumps({k: round(v, 4) for k, v in metrics.items()}, indent=1))
    return {"model_path": str(out), **metrics}


main = hydra_command("train", run, prog="rehabgp-train")
