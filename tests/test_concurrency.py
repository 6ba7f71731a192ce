"""Experiments side by side in forked workers: the same results, tables and logged calls as one after the other."""
from __future__ import annotations

import os

import numpy as np
import pytest

from rehabgp.concurrency import can_fork, fork_map, part_workers, run_experiments
from rehabgp.tracking.deferred import DeferredLogger

pytestmark = pytest.mark.skipif(not can_fork(), reason="worker processes are forked on Linux only")


class Recorder:
    """A logger that keeps what it is given (the run's logger, in the parent)."""

    def __init__(self):
        self.calls = []

    def metrics(self, values, step=None):
        self.calls.append(("metrics", dict(values)))

    def artifact(self, path, artifact_path=None):
        with open(path, "rb") as f:
            head = f.read(8)
        self.calls.append(("artifact", os.path.basename(path), artifact_path, head))

    def json(self, obj, name):
        self.calls.append(("json", obj, name))

    def figure(self, fig, name):
        self.calls.append(("figure", name))

    def tags(self, values):
        self.calls.append(("tags", dict(values)))


def _spectral(cfg, trained, source, logger=None, out_dir=None):
    rng = np.random.default_rng(cfg["seed"])
    value = float(np.linalg.eigvalsh(rng.standard_normal((60, 60)) @ rng.standard_normal((60, 60)).T).max())
    logger.metrics({"spectral.top": value, "pid": os.getpid()})
    logger.json({"top": value}, "spectral.json")
    return {"spectral": value, "pid": os.getpid()}, f"spectral {value:.6f}"


def _plotted(cfg, trained, source, logger=None, out_dir=None):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    ax.plot(np.arange(5) * trained)
    logger.figure(fig, "figures/line.png")
    plt.close(fig)
    logger.tags({"plotted": "yes"})
    return {"plotted": trained, "pid": os.getpid()}, "plotted"


def _failing(cfg, trained, source, logger=None, out_dir=None):
    raise ValueError("this experiment fails on purpose")


EXPERIMENTS = {"spectral": _spectral, "plotted": _plotted}


def _run(threads):
    logger = Recorder()
    out = list(run_experiments(EXPERIMENTS, {"seed": 3}, 2.0, None, logger, None, threads=threads))
    return out, logger


def test_workers_give_what_one_process_gives_in_order():
    alone, alone_log = _run(threads=1)
    side, side_log = _run(threads=2)
    assert [o[0] for o in side] == ["spectral", "plotted"]
    assert [o[2] for o in side] == [o[2] for o in alone]  # the tables
    assert side[0][1]["spectral"] == alone[0][1]["spectral"]
    assert all(seconds >= 0 for *_, seconds in side)
    # the parent replays the worker's calls in order: metrics, json, then the figure as a PNG file in figures/
    kinds = [c[0] for c in side_log.calls]
    assert kinds == ["metrics", "json", "artifact", "tags"]
    assert side_log.calls[2][1:3] == ("line.png", "figures") and side_log.calls[2][3].startswith(b"\x89PNG")
    assert side_log.calls[0][1]["spectral.top"] == alone_log.calls[0][1]["spectral.top"]
    assert [c[0] for c in alone_log.calls] == ["metrics", "json", "figure", "tags"]


def test_the_work_runs_in_other_processes():
    side, _ = _run(threads=2)
    assert {o[1]["pid"] for o in side}.isdisjoint({os.getpid()})


def test_an_experiments_error_reaches_the_parent():
    with pytest.raises(ValueError, match="fails on purpose"):
        list(run_experiments({"ok": _spectral, "bad": _failing}, {"seed": 0}, 1.0, None, Recorder(), None,
                             threads=2))


def test_deferred_logger_replays_in_order(tmp_path):
    deferred = DeferredLogger(tmp_path)
    deferred.metrics({"a": 1.0}, step=2)
    deferred.artifact(__file__, "code")
    target = Recorder()
    deferred.replay(target)
    assert target.calls[0] == ("metrics", {"a": 1.0})
    assert target.calls[1][1:3] == ("test_concurrency.py", "code")


def test_fork_map_returns_the_loop_s_results_in_order():
    """Items in forked workers (closures and unpicklable state inherited), results in the items' order."""
    offset = {"value": 10}  # read by the workers through the fork, never pickled
    items = [np.arange(k + 1.0) for k in range(5)]

    def work(x):
        return float((x ** 2).sum()) + offset["value"], os.getpid()

    out = fork_map(work, items, workers=2)
    assert [v for v, _ in out] == [float((x ** 2).sum()) + 10 for x in items]
    assert {pid for _, pid in out} != {os.getpid()}  # they ran elsewhere
    assert [v for v, _ in fork_map(work, items, workers=1)] == [v for v, _ in out]
    assert {pid for _, pid in fork_map(work, items, workers=1)} == {os.getpid()}  # one worker: in this process


def test_every_part_at_once_where_the_parts_fit_in_twice_the_threads():
    assert [part_workers(3, t) for t in (1, 2, 3, 4)] == [1, 3, 3, 3]
    assert part_workers(5, 2) == 2 and part_workers(4, 2) == 4
