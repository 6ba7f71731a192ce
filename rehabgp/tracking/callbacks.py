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
        tracking = config.get("tracking") or {}
        if not tracking.get("enabled", True):
            return
        base = config.hydra.runtime.cwd
        prepare_experiment(resolve_tracking_uri(tracking.get("uri"), base), tracking.get("experiment", "rehabgp"))

    def on_multirun_start(self, config: DictConfig, **kwargs: Any) -> None:
        self._prepare(config)
