"""``rehabgp-compare``: a table of the runs of an experiment, read from the tracking store.

    rehabgp-compare                                   # every run, newest first, the metrics they have
    rehabgp-compare command=demo sort=imitation.mean.nrmse
    rehabgp-compare command=train metrics=[log_likelihood,train_seconds] status=FINISHED

Each row shows the run, its command (the first word of the run's name), its MLflow status
(``FINISHED``, ``FAILED``, ``RUNNING``), its overrides and metrics. ``metrics: null`` picks the
columns from the runs listed: each command's ``headline`` metrics (:class:`rehabgp.schema.Compare`) that
one of them has, else the metrics most of them have.
"""
from __future__ import annotations

from collections import Counter
from pathlib import Path
from typing import Any, Mapping, Sequence

from omegaconf import DictConfig

from rehabgp.cli.app import hydra_command
from rehabgp.paths import launch_dir
from rehabgp.errors import ConfigError

__all__ = ["run", "main", "compare_runs", "pick_metrics"]

#: columns picked at most when ``metrics`` is not given
MAX_AUTO_METRICS = 6
#: the commands that log runs (the first word of a run's name)
COMMANDS = ("adapt", "assess", "demo", "imitate", "keraal", "predict", "replay", "train")
#: MLflow's run statuses
STATUSES = ("FINISHED", "FAILED", "RUNNING", "SCHEDULED", "KILLED")


def _check_filters(command: str | None, status: str | None, seen: Sequence[str] = ()) -> None:
    """Refuse a ``command`` or ``status`` no run can have (a typo would list no runs and look like an answer);
    ``seen``: the commands of the runs in the store (a plugin's own command among them)."""
    known = list(dict.fromkeys([*COMMANDS, *seen]))
    if command and command not in known:
        raise ConfigError(f"command={command}: no command logs runs of that name; the commands are "
                          f"{', '.join(known)}")
    if status and str(status).upper() not in STATUSES:
        raise ConfigError(f"status={status}: expected one of {', '.join(STATUSES)}")


def _command(run_name: str | None) -> str:
    return (run_name or "").split(" ", 1)[0]


def compare_runs(tracking_uri: str, experiment: str, metrics: list[str] | None = None, sort: str | None = None,
                 descending: bool = False, limit: int = 100, command: str | None = None,
                 status: str | None = None, headline: Mapping[str, Sequence[str]] | None = None
                 ) -> tuple[list[dict[str, Any]], list[str]]:
    """One dict per run (newest first, filtered by ``command`` and ``status``) and the metric columns.

    :raises ConfigError: an unknown ``command`` or ``status``, or a ``sort`` metric none of the runs has.
    """
    from mlflow.tracking import MlflowClient

    _check_filters(None, status)

    client = MlflowClient(tracking_uri)
    exp = client.get_experiment_by_name(experiment)
    if exp is None:
        raise ConfigError(f"no experiment {experiment!r} in {tracking_uri}")
    runs = client.search_runs([exp.experiment_id], max_results=int(limit) if not (command or status) else 50000,
                              order_by=["attributes.start_time DESC"])
    _check_filters(command, status, [_command(r.info.run_name) for r in runs] if command else ())
    runs = [r for r in runs if (not command or _command(r.info.run_name) == command)
            and (not status or r.info.status == str(status).upper())][:int(limit)]
    columns = list(metrics) if metrics else pick_metrics(runs, headline or {})
    if sort and runs and not any(sort in r.data.metrics for r in runs):
        have = sorted({k for r in runs for k in r.data.metrics})
        raise ConfigError(f"sort={sort}: none of the runs listed has that metric; they have "
                          f"{', '.join(have[:12]) or 'none'}" + (" ..." if len(have) > 12 else ""))
    if sort and sort not in columns:
        columns.append(sort)
    rows = []
    for r in runs:
        row = {"run_id": r.info.run_id[:8], "name": r.info.run_name, "command": _command(r.info.run_name),
               "status": r.info.status, "overrides": r.data.tags.get("overrides", "")}
        for m in columns:
            row[m] = r.data.metrics.get(m)
        rows.append(row)
    if sort:
        present = [r for r in rows if r[sort] is not None]
        missing = [r for r in rows if r[sort] is None]
        rows = sorted(present, key=lambda r: r[sort], reverse=descending) + missing
    return rows, columns


def pick_metrics(runs: Sequence[Any], headline: Mapping[str, Sequence[str]]) -> list[str]:
    """The columns for ``runs``: their commands' headline metrics they have, else their most common metrics."""
    have = Counter(k for r in runs for k in r.data.metrics)
    commands = list(dict.fromkeys(_command(r.info.run_name) for r in runs))
    each = max(2, MAX_AUTO_METRICS // max(len(commands), 1))  # every command listed gets columns
    picked: list[str] = []
    for cmd in commands:
        named = [m for m in headline.get(cmd, []) if have[m]]
        if not named:
            mine = Counter(k for r in runs if _command(r.info.run_name) == cmd for k in r.data.metrics)
            named = [m for m, _ in sorted(mine.items(), key=lambda kv: (-kv[1], kv[0]))]
        picked += [m for m in named if m not in picked][:each]
    return picked


def run(cfg: DictConfig) -> list[dict[str, Any]]:
    from rehabgp.evaluation.tables import format_table
    from rehabgp.tracking.mlflow_run import resolve_tracking_uri
    from rehabgp.workflow import container

    command = cfg.command or cfg.run_name
    _check_filters(None, cfg.status)  # a typo is said, also where the store is still empty
    uri = resolve_tracking_uri(cfg.tracking.uri, launch_dir(cfg))
    if uri.startswith("sqlite:///") and not Path(uri[len("sqlite:///"):]).is_file():  # opening it would create it
        print(f"Runs of experiment {cfg.tracking.experiment!r} in {uri}: no runs (no command has logged one here)")
        return []
    rows, metrics = compare_runs(uri, str(cfg.tracking.experiment), container(cfg.metrics), cfg.sort,
                                 bool(cfg.descending), int(cfg.limit), command, cfg.status,
                                 container(cfg.headline) or {})
    which = " ".join(f"{k}={v}" for k, v in (("command", command), ("status", cfg.status)) if v)
    title = f"Runs of experiment {cfg.tracking.experiment!r}" + (f" ({which})" if which else "") + f" in {uri}"
    if not rows:
        print(f"{title}: no runs")
        return rows
    header = ["run", "command", "status", "overrides"] + metrics
    body = [[r["run_id"], r["command"], r["status"], r["overrides"]] +
            [("-" if r[m] is None else float(r[m])) for m in metrics] for r in rows]
    print(format_table(header, body, title=title))
    return rows


main = hydra_command("compare", run, prog="rehabgp-compare")
