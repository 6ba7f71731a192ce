"""Section ``busy`` of ``run.py``: the N = 600 single-view fit beside a CPU-bound neighbour process.

Each variant runs in a fresh process (the OpenMP wait policy is read when torch loads), while one neighbour
process spins on a core: torch's default threads and wait policy, one thread, two threads with the passive wait
policy, and rehabgp's policy (:func:`rehabgp.threadpolicy.auto_threads` with the passive wait). Reported: wall
and CPU seconds of the fit, its evaluations, and the threads used.

    python benchmarks/busy_neighbour.py --child auto 30     # one variant, one JSON line (what the section runs)
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
VARIANTS = ("default", "1 thread", "2 threads passive", "policy")


def child(variant: str, iters: int) -> dict[str, Any]:
    """Fit in this process under ``variant`` (set before torch is imported) and return the timings."""
    if variant in ("2 threads passive", "policy"):
        from rehabgp.threadpolicy import passive_wait

        passive_wait()
    import torch

    from rehabgp.threadpolicy import auto_threads

    threads = {"default": torch.get_num_threads(), "1 thread": 1, "2 threads passive": 2,
               "policy": auto_threads()}[variant]
    torch.set_num_threads(threads)
    from threadpoolctl import threadpool_limits

    threadpool_limits(threads)
    sys.path.insert(0, str(HERE))
    from bench_data import tanh_curves

    from rehabgp.models import SharedGPLVM

    Y = tanh_curves(600)
    wall, cpu = time.perf_counter(), time.process_time()
    model = SharedGPLVM(latent_dim=2, kernel="rbf").fit({"human": Y}, back_view="human", max_iter=iters)
    return {"variant": variant, "threads": threads, "wait_policy": os.environ.get("OMP_WAIT_POLICY", "default"),
            "seconds": time.perf_counter() - wall, "cpu_seconds": time.process_time() - cpu,
            "evaluations": model.fit_result.evaluations, "load": [round(x, 2) for x in os.getloadavg()]}


def section_busy(args: Any) -> dict[str, Any]:
    from bench_common import table

    iters = 5 if args.quick else args.busy_iters
    neighbour = subprocess.Popen([sys.executable, "-c", "while True: pass"])
    rows = []
    try:
        time.sleep(1.0)
        for variant in VARIANTS:
            env = {k: v for k, v in os.environ.items() if k not in ("OMP_NUM_THREADS", "OMP_WAIT_POLICY")}
            done = subprocess.run([sys.executable, str(Path(__file__)), "--child", variant, str(iters)],
                                  capture_output=True, text=True, env=env, check=True)
            rows.append(json.loads(done.stdout.strip().splitlines()[-1]))
            print(f"  busy {variant}: {rows[-1]['seconds']:.1f} s, {rows[-1]['threads']} threads", file=sys.stderr,
                  flush=True)
    finally:
        neighbour.kill()
        neighbour.wait()
    return {"rows": rows, "iters": iters, "table": table(
        f"(6) the N = 600 single-view fit ({iters} iterations) beside one CPU-bound neighbour process",
        rows, [("variant", "variant", "s"), ("threads", "threads", "d"), ("wait_policy", "OMP wait", "s"),
               ("seconds", "seconds", ".1f"), ("cpu_seconds", "CPU s", ".1f"), ("evaluations", "evals", "d")])}


if __name__ == "__main__":
    if len(sys.argv) == 4 and sys.argv[1] == "--child":
        print(json.dumps(child(sys.argv[2], int(sys.argv[3]))))
    else:
        sys.exit("usage: busy_neighbour.py --child VARIANT ITERS (the section runs it: run.py --sections busy)")
