"""How many threads a run uses when ``threads`` is not set: the cores it may run on, shared among a sweep's jobs.

torch's OpenMP threads spin while they wait for each other; when another process holds one of the cores, a
two-thread fit on two cores waits for its descheduled thread at every parallel region (measured: 123 s against
18.9 s with one thread for the same fit beside a CPU-bound job). :func:`passive_wait` asks OpenMP to sleep
rather than spin while waiting (``OMP_WAIT_POLICY=PASSIVE``), which removes most of that loss with the threads
kept (``benchmarks/README.md``, section ``busy``); it only takes effect before torch is first imported, so the
command-line entry points call it first. The thread count itself depends only on the process' CPU affinity
(a SLURM or cgroup allocation, ``taskset``), never on the machine's load: a load average counts the run's
own earlier work and its sibling jobs, and a count that followed it would make a seeded run depend on what
ran before.
"""
from __future__ import annotations

import os
import sys

__all__ = ["available_cores", "auto_threads", "passive_wait"]


def available_cores() -> int:
    """Cores this process may run on (its CPU affinity: a SLURM or cgroup allocation), not the machine's."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):  # not on Linux
        return max(1, os.cpu_count() or 1)


def auto_threads(jobs: int = 1, cores: int | None = None) -> int:
    """The thread count of one of ``jobs`` parallel jobs when the user set none: this process' cores
    (its affinity: all of an allocation's) divided among the jobs, at least one.

    :param jobs: jobs sharing this process' cores (a sweep's ``n_jobs``).
    :param cores: cores this process may run on (default :func:`available_cores`).
    """
    cores = available_cores() if cores is None else int(cores)
    return max(1, cores // max(1, int(jobs)))


def passive_wait() -> bool:
    """Set ``OMP_WAIT_POLICY=PASSIVE`` unless the user chose a policy; whether it can still take effect
    (torch not imported yet)."""
    os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
    return "torch" not in sys.modules
