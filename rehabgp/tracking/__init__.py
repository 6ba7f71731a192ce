"""MLflow tracking: one helper for every run (config as params, metrics, artifacts)."""
from rehabgp.tracking.mlflow_run import (default_tracking_uri, flatten_config, prepare_experiment, resolve_tracking_uri,
                                         tracked_run)

__all__ = ["tracked_run", "flatten_config", "resolve_tracking_uri", "default_tracking_uri", "prepare_experiment"]
