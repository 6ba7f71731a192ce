"""The thread policy when ``threads`` is not set: the affinity's cores, shared among a sweep's jobs."""
from __future__ import annotations

import os
import subprocess
import sys

import pytest

from rehabgp.threadpolicy import auto_threads, available_cores


def test_available_cores_follows_the_process_affinity():
    if not hasattr(os, "sched_getaffinity"):
        pytest.skip("no CPU affinity on this platform")
    assert available_cores() == len(os.sched_getaffinity(0))
    assert 1 <= available_cores() <= (os.cpu_count() or 1)


def test_the_threads_are_the_affinity_cores_shared_among_a_sweeps_jobs():
    assert auto_threads(cores=8) == 8
    assert auto_threads(jobs=2, cores=8) == 4
    assert auto_threads(jobs=3, cores=4) == 1
    assert auto_threads(jobs=5, cores=2) == 1  # never fewer than one


def test_the_thread_count_does_not_follow_the_machine_load():
    # the load average counts the run's own earlier work: a count that followed it would change between
    # the folds of one run and between the jobs of one sweep
    assert auto_threads() == available_cores()


def test_the_defaults_read_this_process():
    assert 1 <= auto_threads() <= available_cores() <= (os.cpu_count() or 1)


def test_the_passive_wait_policy_is_set_for_a_process_that_has_not_loaded_torch():
    env = {k: v for k, v in os.environ.items() if k != "OMP_WAIT_POLICY"}
    code = ("import os, sys; from rehabgp.threadpolicy import passive_wait; ok = passive_wait(); "
            "import torch; print(ok, os.environ['OMP_WAIT_POLICY'])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True)
    assert out.stdout.split() == ["True", "PASSIVE"]
    kept = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                          env={**env, "OMP_WAIT_POLICY": "ACTIVE"})
    assert kept.stdout.split() == ["True", "ACTIVE"]  # a user's choice is kept
