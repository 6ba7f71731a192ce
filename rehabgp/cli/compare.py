"""``rehabgp-compare``: a table of the runs of an experiment, read from the tracking store."""
from __future__ import annotations

from typing import Any

from omegaconf import DictConfig

from rehabgp.cli.app import hydra_command, launch_dir
from rehabgp.errors import ConfigError
from rehabgp.evaluation.tables import format_table
from rehabgp.tracking.mlflow_run import resolve_tracking_uri

__all__ = ["run", "main", "compare_runs"]


def compare_runs(tracking_uri: str, experiment: str, metrics: list[str], sort: str | None = None,
                 descending: bool = False, limit: int = 100, run_name: str | None = None) -> list[dict[str, Any]]:
    """One dict per finished run: run id, name, overrides and the requested metrics."""
    from mlflow.tracking import MlflowClient

    client = MlflowClient(tracking_uri)
    exp = client.get_experiment_by_name(experiment)
    if exp is None:
        raise ConfigError(f"no experiment {experiment!r} in {tracking_uri}")
    runs = client.search_runs([exp.experiment_id], max_results=int(limit), order_by=["attributes.start_time DESC"])
    rows = []
    for r in runs:
        if run_name and r.info.run_name != run_name:
            continue
        row = {"run_id": r.info.run_id[:8], "name": r.info.run_name, "status": r.info.status,
               "overrides": r.data.tags.get("overrides", "")}
        for m in metrics:
            row[m] = r.data.metrics.get(m)
        rows.append(row)
    if sort:
        if sort not in metrics:
            raise ConfigError(f"sort={sort!r} is not one of the listed metrics {metrics}")
        present = [r for r in rows if r[sort] is not None]
        missing = [r for r in rows if r[sort] is None]
        rows = sorted(present, key=lambda r: r[sort], reverse=descending) + missing
    return rows


def run(cfg: DictConfig) -> list[dict[str, Any]]:
    uri = resolve_tracking_uri(cfg.tracking.get("uri"), launch_dir(cfg))
    metrics = list(cfg.metrics)
    rows = compare_runs(uri, str(cfg.tracking.experiment), metrics, cfg.get("sort"), bool(cfg.get("descending")),
                        int(cfg.get("limit", 100)), cfg.get("run_name"))
    header = ["run", "name", "overrides"] + metrics
    body = [[r["run_id"], r["name"], r["overrides"]] + [("-" if r[m] is None else float(r[m])) for m in metrics]
            for r in rows]
    print(format_table(header, body, title=f"Runs of experiment {cfg.tracking.experiment!r} ({uri})"))
    return rows


main = hydra_command("compare", run, prog="rehabgp-compare")
