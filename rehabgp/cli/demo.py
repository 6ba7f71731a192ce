"""``rehabgp-demo``: the main job on the embedded default, end to end.

Trains the three-part model on the therapist, then runs each experiment listed in
``cfg.experiments`` (registered in :mod:`rehabgp.experiment_registry`; side by side in worker
processes where the run has several threads, :mod:`rehabgp.concurrency`), prints their tables in
order and writes every result into ``results.json`` in the run directory, logged to MLflow, with
each stage's seconds (``stage_seconds``).
"""
from __future__ import annotations

import time
from typing import Any

from omegaconf import DictConfig

from rehabgp.cli.app import hydra_command
from rehabgp.paths import launch_dir, output_dir
from rehabgp.experiment_registry import load_experiment

__all__ = ["run", "main"]


def run(cfg: DictConfig) -> dict[str, Any]:
    """Train, evaluate every configured experiment, write ``results.json``; return the results."""
    import torch

    from rehabgp.concurrency import run_experiments
    from rehabgp.io import atomic_write_text, check_output, json_text
    from rehabgp.tracking import tracked_run
    from rehabgp.tracking.mlflow_run import flatten_metrics
    from rehabgp.workflow import resolve_output, train, training_source

    experiments = {name: load_experiment(name) for name in cfg.experiments}  # unknown names fail before training
    out_dir = output_dir(cfg)
    results_path = out_dir / "results.json"
    model_path = check_output(resolve_output(cfg, cfg.output), bool(cfg.overwrite))
    start = time.perf_counter()
    source = training_source(cfg)  # bad data is said before the run opens
    with tracked_run(cfg, run_name="demo", base_dir=launch_dir(cfg), output_dir=out_dir) as logger:
        trained, train_metrics, source = train(cfg, source=source)
        trained.save(model_path, overwrite=bool(cfg.overwrite))
        logger.artifact(model_path)  # as rehabgp-train logs it: the run holds the model its tables came from
        logger.metrics({f"train.{k}": v for k, v in train_metrics.items()})
        results: dict[str, Any] = {"train": train_metrics}
        stages = {"train": time.perf_counter() - start}  # data, fit and model file
        for name, part, table, seconds in run_experiments(experiments, cfg, trained, source, logger, out_dir,
                                                          threads=torch.get_num_threads()):
            stages[name] = seconds
            results.update({k: v for k, v in part.items() if not k.startswith("_")})
            print(table)
            print()
        results["seconds"] = time.perf_counter() - start
        results["stage_seconds"] = stages
        atomic_write_text(results_path, json_text(results), overwrite=True)
        logger.metrics(flatten_metrics({k: v for k, v in results.items() if k != "train"}))
        logger.metrics({"seconds": results["seconds"]})
        logger.artifact(results_path)
    breakdown = ", ".join(f"{k} {v:.0f}" for k, v in stages.items())
    print(f"results written to {results_path} ({results['seconds']:.0f} s: {breakdown})")
    return results


main = hydra_command("demo", run, prog="rehabgp-demo")
