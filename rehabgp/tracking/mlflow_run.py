"""Every run logs to MLflow through :func:`tracked_run`.

The default store is a SQLite database in the launch directory, given to MLflow as an
explicit absolute ``sqlite:///`` URI (MLflow 3 deprecates its file store); artifacts
go to ``mlartifacts/`` beside it. Both are overridable (``tracking.uri=...``).
"""
from __future__ import annotations

import json
import os
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Iterator, Mapping

from omegaconf import DictConfig, OmegaConf

from rehabgp.errors import ConfigError

__all__ = ["tracked_run", "flatten_config", "flatten_metrics", "resolve_tracking_uri", "default_tracking_uri", "prepare_experiment",
           "RunLogger"]

DEFAULT_DB_NAME = "mlflow.db"


def default_tracking_uri(base_dir: str | os.PathLike | None = None) -> str:
    base = Path(base_dir or os.getcwd()).resolve()
    return f"sqlite:///{base / DEFAULT_DB_NAME}"


def resolve_tracking_uri(uri: str | None, base_dir: str | os.PathLike | None = None) -> str:
    """An explicit tracking URI: ``None`` gives the default SQLite file; relative sqlite paths become absolute."""
    if not uri:
        return default_tracking_uri(base_dir)
    uri = str(uri)
    if uri.startswith("sqlite:///") and not uri.startswith("sqlite:////"):
        rel = uri[len("sqlite:///"):]
        if not os.path.isabs(rel):
            base = Path(base_dir or os.getcwd()).resolve()
            return f"sqlite:///{(base / rel).resolve()}"
    if "://" not in uri:
        raise ConfigError(f"tracking.uri must be a URI such as sqlite:///path/mlflow.db or http://host:5000, got {uri!r}")
    return uri


def flatten_config(cfg: DictConfig | Mapping[str, Any], prefix: str = "") -> dict[str, str]:
    """``{"a.b.c": "value"}`` from a nested (resolved) config, values as strings for MLflow params."""
    if isinstance(cfg, DictConfig):
        cfg = OmegaConf.to_container(cfg, resolve=True)
    out: dict[str, str] = {}
    for key, value in cfg.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            out.update(flatten_config(value, prefix=f"{name}."))
        else:
            text = json.dumps(value) if isinstance(value, (list, tuple)) else str(value)
            out[name] = text[:6000]
    return out


def flatten_metrics(results: Mapping[str, Any], prefix: str = "") -> dict[str, float]:
    """Numeric leaves of a nested results dict as ``{"a.b": value}``; ``[mean, std]`` pairs become ``.mean``/``.std``."""
    out: dict[str, float] = {}
    for key, value in results.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            out.update(flatten_metrics(value, prefix=f"{name}."))
        elif isinstance(value, (list, tuple)) and len(value) == 2 and all(isinstance(v, (int, float)) for v in value):
            out[f"{name}.mean"], out[f"{name}.std"] = float(value[0]), float(value[1])
        elif isinstance(value, (int, float)) and not isinstance(value, bool):
            out[name] = float(value)
    return out


def _task_overrides() -> list[str] | None:
    """The command-line overrides of the current Hydra job, if any."""
    try:
        from hydra.core.hydra_config import HydraConfig

        return list(HydraConfig.get().overrides.task)
    except Exception:
        return None


def _artifact_root(tracking_uri: str) -> str | None:
    if tracking_uri.startswith("sqlite:///"):
        db = Path(tracking_uri[len("sqlite:///"):])
        return (db.parent / "mlartifacts").as_uri()
    return None


def prepare_experiment(tracking_uri: str, experiment: str) -> str:
    """Create the store and the experiment if needed (before parallel jobs race to do it); return its id."""
    import mlflow
    from mlflow.tracking import MlflowClient

    mlflow.set_tracking_uri(tracking_uri)
    client = MlflowClient(tracking_uri)
    found = client.get_experiment_by_name(experiment)
    if found is not None:
        return found.experiment_id
    try:
        return client.create_experiment(experiment, artifact_location=_artifact_root(tracking_uri))
    except Exception:
        found = client.get_experiment_by_name(experiment)
        if found is None:
            raise
        return found.experiment_id


class RunLogger:
    """What a run logs: metrics, dictionaries, files and figures."""

    def __init__(self, run_id: str):
        self.run_id = run_id

    def metrics(self, values: Mapping[str, float], step: int | None = None) -> None:
        import mlflow

        clean = {k.replace("/", "."): float(v) for k, v in values.items() if v is not None}
        if clean:
            mlflow.log_metrics(clean, step=step)

    def artifact(self, path: str | os.PathLike, artifact_path: str | None = None) -> None:
        import mlflow

        mlflow.log_artifact(str(path), artifact_path=artifact_path)

    def json(self, obj: Any, name: str) -> None:
        import mlflow

        mlflow.log_dict(obj, name)

    def figure(self, fig: Any, name: str) -> None:
        import mlflow

        mlflow.log_figure(fig, name)

    def tags(self, values: Mapping[str, str]) -> None:
        import mlflow

        mlflow.set_tags({k: str(v) for k, v in values.items()})


@contextmanager
def tracked_run(cfg: DictConfig, run_name: str | None = None, base_dir: str | os.PathLike | None = None,
                output_dir: str | os.PathLike | None = None) -> Iterator[RunLogger]:
    """An MLflow run for one Hydra job: the flattened config as params and ``config.yaml`` as artifact.

    Reads ``cfg.tracking`` (``uri``, ``experiment``, ``enabled``). With ``enabled: false`` the run is
    not recorded and the logger's calls do nothing.
    """
    tracking = cfg.get("tracking", {}) or {}
    if not tracking.get("enabled", True):
        yield _NullLogger()
        return
    import mlflow

    uri = resolve_tracking_uri(tracking.get("uri"), base_dir)
    experiment = tracking.get("experiment", "rehabgp")
    experiment_id = prepare_experiment(uri, experiment)
    mlflow.set_tracking_uri(uri)
    with mlflow.start_run(experiment_id=experiment_id, run_name=run_name) as run:
        params = flatten_config(cfg)
        items = list(params.items())
        for i in range(0, len(items), 100):
            mlflow.log_params(dict(items[i:i + 100]))
        overrides = _task_overrides()
        mlflow.set_tag("overrides", " ".join(overrides) if overrides else "(defaults)")
        with tempfile.TemporaryDirectory() as tmp:
            cfg_path = Path(tmp) / "config.yaml"
            cfg_path.write_text(OmegaConf.to_yaml(cfg, resolve=True), encoding="utf-8")
            mlflow.log_artifact(str(cfg_path))
        if output_dir is not None:
            mlflow.set_tag("output_dir", str(output_dir))
        yield RunLogger(run.info.run_id)


class _NullLogger(RunLogger):
    def __init__(self) -> None:
        super().__init__("")

    def metrics(self, values: Mapping[str, float], step: int | None = None) -> None:
        pass

    def artifact(self, path: str | os.PathLike, artifact_path: str | None = None) -> None:
        pass

    def json(self, obj: Any, name: str) -> None:
        pass

    def figure(self, fig: Any, name: str) -> None:
        pass

    def tags(self, values: Mapping[str, str]) -> None:
        pass
