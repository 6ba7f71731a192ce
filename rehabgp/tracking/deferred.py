"""A run logger for a worker process: it records what an experiment logs, the parent replays it.

An MLflow run belongs to the process that opened it (its tracking store, its active-run stack), so
experiments run in forked worker processes (:mod:`rehabgp.concurrency`) log through a
:class:`DeferredLogger`: metrics, dictionaries, tags and files are recorded in order, figures are
saved to a scratch folder the parent owns, and the parent replays every call on the real logger
(:meth:`DeferredLogger.replay`), in the experiment's order, once the worker is done.
"""
from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Mapping

__all__ = ["DeferredLogger"]


class DeferredLogger:
    """Records :class:`~rehabgp.tracking.mlflow_run.RunLogger` calls for :meth:`replay`.

    :param scratch: a folder for the figures (it must outlive the replay: the parent's).
    """

    def __init__(self, scratch: str | os.PathLike):
        self.scratch = Path(scratch)
        self.calls: list[tuple[str, tuple, dict]] = []

    def metrics(self, values: Mapping[str, float], step: int | None = None) -> None:
        self.calls.append(("metrics", (dict(values),), {"step": step}))

    def artifact(self, path: str | os.PathLike, artifact_path: str | None = None) -> None:
        self.calls.append(("artifact", (str(path),), {"artifact_path": artifact_path}))

    def json(self, obj: Any, name: str) -> None:
        self.calls.append(("json", (obj, name), {}))

    def figure(self, fig: Any, name: str) -> None:
        """Saved now (a figure does not cross processes), logged as the file ``name`` names."""
        target = self.scratch / f"{len(self.calls)}" / name
        target.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(target)
        folder = os.path.dirname(name)
        self.calls.append(("artifact", (str(target),), {"artifact_path": folder or None}))

    def tags(self, values: Mapping[str, str]) -> None:
        self.calls.append(("tags", (dict(values),), {}))

    def replay(self, logger: Any) -> None:
        """Make every recorded call on ``logger``, in order."""
        for method, args, kwargs in self.calls:
            getattr(logger, method)(*args, **kwargs)
