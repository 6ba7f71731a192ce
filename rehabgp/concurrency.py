"""Independent experiments of one run, side by side in worker processes.

The demo's experiments (imitation, transfer, assessment) each read the trained model and write
their own results; most of their time is small-array numpy (mixtures, DTW, figures) that one
core runs at a time, so on a machine of several cores they run concurrently in forked worker
processes, each with its share of the threads. A fork shares the trained model as it is, with
nothing to serialise; each worker logs through a :class:`~rehabgp.tracking.deferred.DeferredLogger`
that the parent replays, in the experiments' order, on the run's logger. Every experiment
computes exactly what it computes alone (its seeds are its own), so the results do not depend on
the number of workers. Where ``fork`` is not available (Windows, macOS' default) they run one
after the other.
"""
from __future__ import annotations

import multiprocessing
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from typing import Any, Callable, Iterator, Mapping

__all__ = ["can_fork", "run_experiments", "fork_map", "part_workers"]

#: the experiments a worker runs, set in the parent before the fork (a fork inherits it; nothing is pickled)
_JOBS: dict[str, Callable[..., Any]] = {}
_ARGS: tuple = ()


def can_fork() -> bool:
    """Whether worker processes can be forked here (Linux)."""
    return sys.platform.startswith("linux") and "fork" in multiprocessing.get_all_start_methods()


def part_workers(n_parts: int, threads: int) -> int:
    """How many body parts to work on at once on ``threads`` threads: every part where they number at most twice
    the threads (with fewer threads than parts, ``threads`` parts at a time leave cores idle in the last round:
    three parts on two threads, one each, fitted in 65 s against 84 s, their mixtures in 11.2 s against 13.3 s),
    else ``threads``; one thread, one part at a time."""
    return n_parts if 1 < threads and n_parts <= 2 * threads else threads


#: the function and items :func:`fork_map`'s workers read (set before the fork, like ``_JOBS``)
_MAP: tuple = ()


def _map_one(index: int) -> Any:
    from threadpoolctl import threadpool_limits

    if "torch" in sys.modules:  # torch's own pool too: a fork's OpenMP team of the parent's size never starts
        sys.modules["torch"].set_num_threads(1)
    fn, items = _MAP
    with threadpool_limits(1):  # each worker one core: the workers are the parallelism
        return fn(items[index])


def fork_map(fn: Callable[[Any], Any], items: list[Any], workers: int) -> list[Any]:
    """``[fn(item) for item in items]``, the items in up to ``workers`` forked processes (one BLAS thread each).

    The forks inherit ``fn`` and the items as they are (nothing pickled on the way in; the results are);
    with one worker, one item or no fork here, in this process. The results are those of the loop, in order.
    """
    global _MAP
    workers = min(len(items), max(1, int(workers)))
    if workers <= 1 or not can_fork():
        return [fn(item) for item in items]
    _MAP = (fn, list(items))
    try:
        with ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("fork")) as pool:
            return list(pool.map(_map_one, range(len(items))))
    finally:
        _MAP = ()


def _work(name: str, threads: int, scratch: str) -> tuple[Any, Any, float, Any]:
    import torch
    from threadpoolctl import threadpool_limits

    from rehabgp.tracking.deferred import DeferredLogger

    torch.set_num_threads(threads)
    logger = DeferredLogger(scratch)
    start = time.perf_counter()
    cfg, trained, source, out_dir = _ARGS
    with threadpool_limits(threads):  # numpy's BLAS too: the workers share the run's cores
        part, table = _JOBS[name](cfg, trained, source, logger=logger, out_dir=out_dir)
    return part, table, time.perf_counter() - start, logger  # its calls, for the parent to replay


def run_experiments(experiments: Mapping[str, Callable[..., Any]], cfg: Any, trained: Any, source: Any,
                    logger: Any, out_dir: Any, threads: int) -> Iterator[tuple[str, Any, Any, float]]:
    """Run each experiment ``(cfg, trained, source, logger=, out_dir=) -> (results, table)``; yield
    ``(name, results, table, seconds)`` in the given order.

    :param threads: the run's threads: as many workers (at most one per experiment), each with
        ``threads // workers`` threads; ``1`` (or no fork here): one after the other, in this process.
    """
    global _JOBS, _ARGS
    workers = min(len(experiments), max(1, int(threads)))
    if workers <= 1 or not can_fork():
        for name, evaluate in experiments.items():
            start = time.perf_counter()
            part, table = evaluate(cfg, trained, source, logger=logger, out_dir=out_dir)
            yield name, part, table, time.perf_counter() - start
        return
    _JOBS, _ARGS = dict(experiments), (cfg, trained, source, out_dir)
    per = max(1, int(threads) // workers)
    try:
        with tempfile.TemporaryDirectory(prefix="rehabgp-figures-") as scratch, \
                ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("fork")) as pool:
            futures = {name: pool.submit(_work, name, per, scratch) for name in experiments}
            try:
                for name, future in futures.items():  # in order: the first experiment's error is raised
                    part, table, seconds, deferred = future.result()
                    deferred.replay(logger)
                    yield name, part, table, seconds
            except BaseException:
                for future in futures.values():
                    future.cancel()
                raise
    finally:
        _JOBS, _ARGS = {}, ()
