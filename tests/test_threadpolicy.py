"""The thread policy when ``threads`` is not set: an allocation's cores, else the cores the load leaves free."""
from __future__ import annotations

import os
import subprocess
import sys

from rehabgp.threadpolicy import auto_threads, available_cores


def test_a_shared_machine_gives_the_cores_the_load_leaves_free():
    assert auto_threads(cores=8, machine=8, load=0.2) == 8
    assert auto_threads(cores=8, machine=8, load=5.4) == 3  # 2.6 cores free, rounded
    assert auto_threads(cores=2, machine=2, load=7.0) == 1  # never fewer than one
    assert auto_threads(jobs=2, cores=8, machine=8, load=0.0) == 4  # a sweep's jobs share the cores


def test_an_allocation_uses_its_cores_whatever_the_machine_load():
    assert auto_threads(cores=4, machine=64, load=60.0) == 4
    assert auto_threads(jobs=3, cores=4, machine=64, load=60.0) == 1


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
