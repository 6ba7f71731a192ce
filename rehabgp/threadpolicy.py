"""How many threads a run uses when ``threads`` is not set: the cores it may run on, less those other jobs keep busy.

torch's OpenMP threads spin while they wait for each other; when another process holds one of the cores, a
two-thread fit on two cores waits for its descheduled thread at every parallel region (measured: 123 s against
18.9 s with one thread for the same fit beside a CPU-bound job). So without an explicit ``threads``:

* a process whose CPU affinity is a subset of the machine (a SLURM or cgroup allocation, ``taskset``) owns those
  cores: it uses all of them;
* a process that may run anywhere uses the cores the 1-minute load average leaves free (at least one).

:func:`passive_wait` asks OpenMP to sleep rather than spin while waiting (``OMP_WAIT_POLICY=PASSIVE``); it only
takes effect before torch is first imported, so the command-line entry points call it first.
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


def auto_threads(jobs: int = 1, cores: int | None = None, machine: int | None = None,
                 load: float | None = None) -> int:
    """The thread count of one of ``jobs`` parallel jobs when the user set none.

    :param jobs: jobs sharing this process' cores (a sweep's ``n_jobs``).
    :param cores: cores this process may run on (default :func:`available_cores`).
    :param machine: the machine's cores (default ``os.cpu_count()``).
    :param load: the 1-minute load average (default ``os.getloadavg()[0]``; ignored for an allocation).
    """
    cores = available_cores() if cores is None else int(cores)
    machine = (os.cpu_count() or cores) if machine is None else int(machine)
    share = max(1, cores // max(1, int(jobs)))
    if cores < machine:  # an allocation: the cores are this job's
        return share
    if load is None:
        try:
            load = os.getloadavg()[0]
        except (AttributeError, OSError):  # not on Unix: no load to read
            return share
    free = int(machine - float(load) + 0.5)
    return max(1, min(share, free))


def passive_wait() -> bool:
    """Set ``OMP_WAIT_POLICY=PASSIVE`` unless the user chose a policy; whether it can still take effect
    (torch not imported yet)."""
    os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
    return "torch" not in sys.modules
