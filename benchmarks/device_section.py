"""Section ``device`` of ``run.py``: an exact and a sparse fit on the CPU and, where torch sees a GPU, on cuda."""
from __future__ import annotations

import argparse
import platform
import sys
import time
from typing import Any

from bench_common import load, table

__all__ = ["section_device"]


def section_device(args: argparse.Namespace) -> dict[str, Any]:
    """An exact and a sparse fit of one shared model (human and robot views of the benchmark frames, Q = 3) on the
    CPU and on cuda where torch sees a GPU (else a row ``{"skipped": "no CUDA device"}``): the same iterations
    (``tol = 0``), seconds (the default warm start included), evaluations (``ms_per_eval``: the seconds over the
    full ones), the final NLL and the largest difference of cuda's predicted robot angles from the CPU's, in
    degrees."""
    import numpy as np
    import torch
    from bench_data import body_part_data

    from rehabgp.models import SharedGPLVM

    iters = 10 if args.quick else args.device_iters
    cases = [("exact", 200 if args.quick else args.device_n, None),
             ("sparse", 1000 if args.quick else args.device_sparse_n, args.inducing)]
    devices = ["cpu"] + (["cuda"] if torch.cuda.is_available() else [])
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as fh:
            cpu = next(line.split(":", 1)[1].strip() for line in fh if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    gpu = torch.cuda.get_device_name(0) if torch.cuda.is_available() else None
    if gpu is not None:  # the CUDA context and kernels' first loads are not the fit's
        H, R = body_part_data(100)
        SharedGPLVM(latent_dim=3, max_iter=2, device="cuda").fit({"human": H, "robot": R})
    rows = []
    for model, n, inducing in cases:
        H, R = body_part_data(n)
        Ht = H[::7] + 0.01
        reference = None
        for device in devices:
            m = SharedGPLVM(latent_dim=3, max_iter=iters, tol=0.0, inducing=inducing, device=device)
            start = time.perf_counter()
            m.fit({"human": H, "robot": R})
            seconds = time.perf_counter() - start
            mean = m.predict("robot", m.latent({"human": Ht}))[0]
            row = {"model": model if inducing is None else f"sparse M={inducing}", "n": n, "device": device,
                   "card": gpu if device == "cuda" else cpu, "iterations": m.fit_result.iterations,
                   "evaluations": m.fit_result.evaluations, "warm_evaluations": m.fit_result.warm_evaluations,
                   "seconds": seconds, "ms_per_eval": 1e3 * seconds / max(m.fit_result.evaluations, 1),
                   "nll": -m.fit_result.log_likelihood, "load": load()}
            if reference is None:
                reference = (mean, seconds)
            else:
                row["max_abs_diff_deg"] = float(np.abs(mean - reference[0]).max())
                row["speedup_vs_cpu"] = reference[1] / seconds
            rows.append(row)
            print(f"  device {device} {row['model']} n={n}: {seconds:.1f} s, {row['evaluations']} evaluations",
                  file=sys.stderr, flush=True)
        if gpu is None:
            rows.append({"model": rows[-1]["model"], "n": n, "device": "cuda", "skipped": "no CUDA device"})
    return {"rows": rows, "gpu": gpu, "table": table(
        f"(7) device: one shared model (human and robot views, Q = 3), {iters} L-BFGS iterations (tol 0), "
        f"cpu{' and cuda (' + gpu + ')' if gpu else '; cuda skipped: no CUDA device'}",
        rows, [("model", "model", "s"), ("n", "N", "d"), ("device", "device", "s"), ("seconds", "seconds", ".1f"),
               ("evaluations", "evals", "d"), ("ms_per_eval", "ms/eval", ".1f"), ("nll", "NLL", ".1f"),
               ("speedup_vs_cpu", "vs cpu", ".1f"), ("max_abs_diff_deg", "|cuda - cpu| deg", ".1e"),
               ("skipped", "skipped", "s")])}
