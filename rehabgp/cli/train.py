"""``rehabgp-train``: fit the body-part model, write ``model.pt``, log the run."""
from __future__ import annotations

import json
import logging
import sys
import threading
from typing import Any, Callable

from omegaconf import DictConfig

from rehabgp.cli.app import hydra_command
from rehabgp.paths import launch_dir, output_dir

__all__ = ["run", "main"]

log = logging.getLogger("rehabgp.train")

#: Python's thread switch interval (seconds) while the tracking store opens beside the fit: the fitting threads
#: take the interpreter lock between their torch calls, and at the default 5 ms each call would wait that long
#: behind the import and migrations of the store
OVERLAP_SWITCH_INTERVAL = 2e-4


class _Background:
    """``fn(*args)`` in a daemon thread, started at once; :meth:`result` waits for it and raises its error.

    The fit's threads and the tracking store's setup (importing MLflow, creating its database) share the
    process while both run, at a short thread switch interval (:data:`OVERLAP_SWITCH_INTERVAL`), restored by
    :meth:`result`. What the fit computes does not change: each part's arithmetic is its own thread's.
    """

    def __init__(self, fn: Callable[..., Any], *args: Any):
        self._value: Any = None
        self._error: BaseException | None = None
        self._interval = sys.getswitchinterval()
        sys.setswitchinterval(min(self._interval, OVERLAP_SWITCH_INTERVAL))
        self._thread = threading.Thread(target=self._run, args=(fn, args), name="train", daemon=True)
        self._thread.start()

    def _run(self, fn: Callable[..., Any], args: tuple) -> None:
        try:
            self._value = fn(*args)
        except BaseException as exc:  # re-raised by result(), in the caller's thread
            self._error = exc

    def restore(self) -> None:
        """The switch interval back to what it was (at once where the run fails before the fit is awaited)."""
        sys.setswitchinterval(self._interval)

    def result(self) -> Any:
        self.restore()
        self._thread.join()
        if self._error is not None:
            raise self._error
        return self._value


def run(cfg: DictConfig) -> dict[str, Any]:
    """Train on ``cfg.data`` and save the model; returns the training metrics and the model path.

    The fit starts before the MLflow run opens (the store's import and, on a new database, its migrations take
    seconds) and is awaited inside it, so that a failed fit still ends the run as failed.
    """
    from rehabgp.io import check_output
    from rehabgp.tracking import tracked_run
    from rehabgp.workflow import resolve_output, train

    out = resolve_output(cfg, cfg.output)
    overwrite = bool(cfg.overwrite)
    check_output(out, overwrite)
    fitting = _Background(train, cfg)
    try:
        with tracked_run(cfg, run_name="train", base_dir=launch_dir(cfg), output_dir=output_dir(cfg)) as logger:
            trained, metrics, _ = fitting.result()
            trained.save(out, overwrite=overwrite)
            logger.metrics(metrics)
            logger.artifact(out)
            logger.json(metrics, "train_metrics.json")
    finally:
        fitting.restore()
    print(f"model written to {out}")
    print(json.dumps({k: round(v, 4) for k, v in metrics.items()}, indent=1))
    return {"model_path": str(out), **metrics}


main = hydra_command("train", run, prog="rehabgp-train")
