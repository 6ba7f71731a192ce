"""Hydra callbacks for tracking."""
from __future__ import annotations

from typing import Any

from hydra.experimental.callback import Callback
from omegaconf import DictConfig

from rehabgp.tracking.mlflow_run import prepare_experiment, resolve_tracking_uri

__all__ = ["PrepareTracking"]


class PrepareTracking(Callback):
    """Create the MLflow store and experiment once, before a sweep's jobs start in parallel.

    Parallel jobs that race to create the tables of one SQLite file fail; this runs in
    the launching process first.
    """

    def _prepare(self, config: DictConfig) -> None:
        tracking = config.get("tracking")  # a command without tracking has no store to prepare
        if tracking is None or not tracking.enabled:
            return
        prepare_experiment(resolve_tracking_uri(tracking.uri, config.hydra.runtime.cwd), str(tracking.experiment))

    def on_multirun_start(self, config: DictConfig, **kwargs: Any) -> None:
        self._prepare(config)
