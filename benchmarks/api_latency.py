"""Section ``api`` of ``run.py``: the documented Python API one frame at a time, with the predictive variance.

Rows: each body part's ``SharedGPLVM.latent`` then ``predict`` (one model, ``N`` training frames), and the
three-part ``BodyPartModel.map_to_robot``, on the numpy path with the fast variance (the default), with the exact
variance (``rehabgp.models.variance.VARIANCE_TOL = 0``: what the numpy path did before) and on the torch path
(``SMALL_BATCH = 0``), all timed in one run, one BLAS thread; wall and thread-CPU percentiles, and the largest
variance difference from the torch path in standardised units against the documented bound.
"""
from __future__ import annotations

import sys
import time
from typing import Any, Callable

import numpy as np


def _clocks(fn: Callable[[Any], Any], items: list[Any]) -> tuple[list[float], list[float]]:
    """Wall and thread-CPU seconds of ``fn(item)`` for each item."""
    wall, cpu = [], []
    for item in items:
        w, c = time.perf_counter(), time.thread_time()
        fn(item)
        cpu.append(time.thread_time() - c)
        wall.append(time.perf_counter() - w)
    return wall, cpu


def _variant(name: str, tol: float | None, small: int | None) -> Any:
    """A context setting the variance tolerance and the small-batch size for one variant."""
    import contextlib

    import rehabgp.models.inference as inference
    import rehabgp.models.variance as variance

    @contextlib.contextmanager
    def ctx():
        before = variance.VARIANCE_TOL, inference.SMALL_BATCH
        variance.VARIANCE_TOL = before[0] if tol is None else tol
        inference.SMALL_BATCH = before[1] if small is None else small
        try:
            yield name
        finally:
            variance.VARIANCE_TOL, inference.SMALL_BATCH = before
    return ctx()


def section_api(args: Any, keep: dict[str, Any]) -> dict[str, Any]:
    from threadpoolctl import threadpool_limits

    import rehabgp.models.variance as variance
    from bench_data import test_data
    from bench_common import fit_parts, load, percentiles, table

    n = 300 if args.quick else args.latency_n
    if "exact_latency_model" in keep and keep["exact_latency_model"][1] == n:
        trained = keep["exact_latency_model"][0]
    else:
        trained = fit_parts(n, None, 10 if args.quick else args.scaling_iters)[0]
    model = trained.model
    H = test_data()[0]
    frames = list(H[:: max(1, len(H) // 300)][:300]) * (1 if args.quick else 3)
    rows, reference = [], {}
    variants = [("fast variance", None, None), ("exact variance", 0.0, None), ("torch path", None, 0)]
    with threadpool_limits(1):
        for label, tol, small in variants:
            with _variant(label, tol, small):
                for part in model.parts.values():
                    part.views[model.robot_view]._small = None  # the factor is rebuilt under this tolerance
                start = time.perf_counter()
                model.map_to_robot(H[:1])
                build = time.perf_counter() - start
                targets = [(name, lambda h, p=part, c=model.part_specs[name]["human"]:
                            p.predict(model.robot_view, p.latent({model.human_view: h[None, c]})))
                           for name, part in model.parts.items()]
                targets.append(("map_to_robot", lambda h: model.map_to_robot(h[None])))
                for name, fn in targets:
                    items = frames if small is None else frames[:100]
                    wall, cpu = _clocks(fn, items)
                    w, c = percentiles(wall), percentiles(cpu)
                    rows.append({"call": name, "variant": label, "n_train": n, "p50_ms": w["p50_ms"],
                                 "p99_ms": w["p99_ms"], "cpu_p50_ms": c["p50_ms"], "cpu_p99_ms": c["p99_ms"],
                                 "first_call_s": build, "frames": len(items), "load": load()})
                reference[label] = model.map_to_robot(H[:32])[1]
        for part in model.parts.values():
            part.views[model.robot_view]._small = None
    scale = np.concatenate([model.parts[name]._stds[model.robot_view].numpy() ** 2 for name in model.part_specs])
    order = np.concatenate([model.part_specs[name]["robot"] for name in model.part_specs])
    signal = np.concatenate([[float(model.parts[name].views[model.robot_view].kernel.variance.detach())]
                             * len(model.part_specs[name]["robot"]) for name in model.part_specs])
    err = (np.abs(reference["fast variance"] - reference["torch path"])[:, order] / scale).max(0) / signal
    quads = {name: part.views[model.robot_view]._small_batch_arrays()["quad"] for name, part in model.parts.items()}
    ranks = {name: quad.rank for name, quad in quads.items()}
    first = {name: quad.first for name, quad in quads.items()}  # the eigenvectors every point reads
    out = {"rows": rows, "ranks": ranks, "first_tier": first, "variance_tol": variance.VARIANCE_TOL,
           "max_variance_error_over_signal": float(err.max()), "within_tol": bool(err.max() <= variance.VARIANCE_TOL)}
    print(f"  api: ranks {ranks}, largest variance error {err.max():.2e} x signal variance", file=sys.stderr)
    out["table"] = table(
        f"(3b) documented API, one frame with its variance, N = {n} (ranks kept {ranks}, first tier {first}; "
        f"largest variance error "
        f"{err.max():.1e} x the signal variance, tolerance {variance.VARIANCE_TOL:g})",
        rows, [("call", "call", "s"), ("variant", "variant", "s"), ("p50_ms", "p50 ms", ".3f"),
               ("p99_ms", "p99 ms", ".3f"), ("cpu_p50_ms", "CPU p50 ms", ".3f"), ("cpu_p99_ms", "CPU p99 ms", ".3f"),
               ("first_call_s", "first call s", ".2f")])
    return out
