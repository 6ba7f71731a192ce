"""rehabgp's benchmark suite: prints a table per section and one JSON document.

    python benchmarks/run.py                      # everything (about 10-15 minutes on 2 idle cores)
    python benchmarks/run.py --quick              # small sizes, a minute: checks the suite itself
    python benchmarks/run.py --sections gpy       # one section: gpy, scaling, sparse, latency
    python benchmarks/run.py --sections device    # cpu against cuda (where torch sees a GPU)
    python benchmarks/run.py --json results.json  # also write the JSON to a file

Sections (see benchmarks/README.md):

* ``gpy``: training time and final negative log marginal likelihood of rehabgp's exact model against
  GPy's ``BCGPLVM`` on identical data and configuration, both in this process one after the other;
* ``scaling``: training time against N for the exact and the sparse three-part model;
* ``sparse``: the sparse model on 20,000 frames with the default settings, and its prediction error
  against the exact model's where both fit;
* ``latency``: single-frame and batch inference (human frame -> robot angles, three-part model);
* ``api``: the documented API (``latent`` + ``predict``, ``map_to_robot``) one frame with its variance, fast
  variance against exact and the torch path (``benchmarks/api_latency.py``);
* ``device``: an exact and a sparse fit (one shared model, human and robot views) on the CPU and, where torch sees
  a GPU, on cuda (``SharedGPLVM(device=...)``): seconds, evaluations and the largest difference of the predictions;
* ``busy`` (not in the default list): the N = 600 single-view fit beside a CPU-bound neighbour, under each
  thread policy (``benchmarks/busy_neighbour.py``);
* peak memory (RSS growth during each fit) is reported by every section.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from api_latency import section_api  # noqa: E402
from bench_common import (PeakRSS, fit_parts, load, parse_model_args, percentiles, rmse_deg,  # noqa: E402
                          settings_text, table, time_calls)
from busy_neighbour import section_busy  # noqa: E402
from device_section import section_device  # noqa: E402
from gmr_section import section_gmr  # noqa: E402


# ---------------------------------------------------------------------- sections
def section_gpy(args: argparse.Namespace) -> dict[str, Any]:
    from bench_data import single_view, single_view_held_out, tanh_curves, tanh_curves_held_out
    from gpy_compare import fit_gpy, fit_rehabgp, gpy_available, held_out_error, rehabgp_init

    version = gpy_available()
    sizes = [150, 300] if args.quick else [int(n) for n in args.gpy_sizes.split(",")]
    iters = 60 if args.quick else args.gpy_iters
    ours_iters = 30 if args.quick else args.max_iter
    # each data set's training rows and held-out rows
    datasets = {"keraal": (single_view, single_view_held_out), "tanh_curves": (tanh_curves, tanh_curves_held_out)}
    names = [d.strip() for d in args.gpy_data.split(",") if d.strip()]
    unknown = sorted(set(names) - set(datasets))
    if unknown:
        raise SystemExit(f"--gpy-data: unknown data set(s) {unknown}; choose from {sorted(datasets)}")
    model_args = parse_model_args(args.model)
    out: dict[str, Any] = {"gpy_version": version, "gpy_iterations": iters, "rehabgp_iterations": ours_iters,
                           "rehabgp_settings": model_args, "latent_dim": 2, "dim": 49, "rows": []}
    # warm-up: first calls import and initialise both libraries (not part of a fit's time)
    warm = single_view(60)
    fit_rehabgp(warm, max_iter=3)
    if version:
        fit_gpy(warm, rehabgp_init(warm), max_iters=3)
    for data in names:
        for n in sizes:
            Y, Y_test = (make(n) for make in datasets[data])
            gp: dict[str, Any] = {}
            gp_mib = None
            if version:
                with PeakRSS() as mem:
                    gp = fit_gpy(Y, rehabgp_init(Y), max_iters=iters)
                gp_mib = mem.mib
                gp_held_out = held_out_error(gp, Y_test)
            for settings in model_args:
                row: dict[str, Any] = {"data": data, "n": n, "settings": settings_text(settings), "load_before": load()}
                with PeakRSS() as mem:
                    ours = fit_rehabgp(Y, **{"max_iter": ours_iters, **settings})  # --model may set max_iter
                row.update({"rehabgp_s": ours["seconds"], "rehabgp_cpu_s": ours["cpu_seconds"],
                            "rehabgp_nll": ours["nll"], "rehabgp_evals": ours["evaluations"],
                            "rehabgp_warm_evals": ours["warm_evaluations"], "rehabgp_iters": ours["iterations"],
                            "rehabgp_peak_mib": mem.mib, "rehabgp_held_out": held_out_error(ours, Y_test)})
                if args.autograd:
                    plain = fit_rehabgp(Y, max_iter=iters, fused=False, warm_start=None)
                    row.update({"autograd_s": plain["seconds"], "autograd_nll": plain["nll"]})
                if gp:
                    row.update({"gpy_s": gp["seconds"], "gpy_cpu_s": gp["cpu_seconds"], "gpy_nll": gp["nll"],
                                "gpy_evals": gp["evaluations"], "gpy_start_nll": gp["start_nll"], "gpy_peak_mib": gp_mib,
                                "gpy_held_out": gp_held_out,
                                "speedup": gp["seconds"] / ours["seconds"],
                                "cpu_speedup": gp["cpu_seconds"] / ours["cpu_seconds"],
                                "better_or_equal": ours["nll"] <= gp["nll"] + 1e-6 * abs(gp["nll"])})
                    hit = next(((t, e) for t, e, f in ours["model"].trace if f <= gp["nll"]), None)
                    if hit is not None:
                        # the trace clocks wall time; its CPU share is the fit's CPU-to-wall ratio (one thread)
                        cpu_hit = hit[0] * ours["cpu_seconds"] / ours["seconds"]
                        row.update({"rehabgp_s_to_gpy_nll": hit[0], "rehabgp_evals_to_gpy_nll": hit[1],
                                    "speedup_to_gpy_nll": gp["seconds"] / hit[0],
                                    "cpu_speedup_to_gpy_nll": gp["cpu_seconds"] / cpu_hit})
                row["load_after"] = load()
                out["rows"].append(row)
                print(f"  gpy {data} n={n} {row['settings']}: rehabgp {row['rehabgp_s']:.1f} s nll "
                      f"{row['rehabgp_nll']:.1f}; gpy {row.get('gpy_s', float('nan')):.1f} s nll "
                      f"{row.get('gpy_nll', float('nan')):.1f}", file=sys.stderr, flush=True)
    out["table"] = table(
        f"(1) exact model vs GPy {version or '(not installed)'} BCGPLVM: one view, D=49, Q=2, RBF kernel, RBF back "
        f"constraint (same bandwidth), L-BFGS-B from the same initialisation; GPy {iters} iterations, rehabgp "
        f"{ours_iters} iterations; CPU: process time (one thread each)",
        out["rows"],
        [("data", "data", "s"), ("n", "N", "d"), ("settings", "rehabgp settings", "s"),
         ("rehabgp_s", "rehabgp s", ".1f"),
         ("rehabgp_evals", "evals", "d"), ("rehabgp_warm_evals", "warm evals", "d"),
         ("rehabgp_nll", "rehabgp NLL", ".1f"), ("gpy_s", "GPy s", ".1f"), ("gpy_evals", "GPy evals", "d"),
         ("gpy_nll", "GPy NLL", ".1f"), ("rehabgp_held_out", "rehabgp held-out", ".4f"),
         ("gpy_held_out", "GPy held-out", ".4f"), ("speedup", "speedup", ".1f"), ("cpu_speedup", "CPU speedup", ".1f"),
         ("rehabgp_s_to_gpy_nll", "s to GPy NLL", ".1f"), ("speedup_to_gpy_nll", "speedup to GPy NLL", ".1f"),
         ("cpu_speedup_to_gpy_nll", "CPU speedup to GPy NLL", ".1f"),
         ("rehabgp_peak_mib", "rehabgp MiB", ".0f"), ("gpy_peak_mib", "GPy MiB", ".0f")])
    return out


def section_scaling(args: argparse.Namespace, keep: dict[str, Any]) -> dict[str, Any]:
    exact_sizes = [100, 200] if args.quick else [250, 500, 1000, 2000]
    sparse_sizes = [500, 1000] if args.quick else [1000, 2000, 5000, 10000, 20000]
    iters = 10 if args.quick else args.scaling_iters
    rows = []
    for n in exact_sizes:
        trained, row = fit_parts(n, None, iters)
        rows.append(row)
        keep["exact_latency_model"] = (trained, n, iters)
        print(f"  scaling exact n={n}: {row['seconds']:.1f} s", file=sys.stderr, flush=True)
    for n in sparse_sizes:
        trained, row = fit_parts(n, args.inducing, iters)
        rows.append(row)
        print(f"  scaling sparse n={n}: {row['seconds']:.1f} s", file=sys.stderr, flush=True)
    return {"rows": rows, "table": table(
        f"(2) training time against N, three-part model (two views per part), {iters} L-BFGS iterations per part",
        rows, [("model", "model", "s"), ("n", "N", "d"), ("seconds", "seconds", ".1f"),
               ("evaluations", "evals", "d"), ("ms_per_eval", "ms/eval", ".1f"), ("peak_mib", "peak MiB", ".0f")])}


def section_sparse(args: argparse.Namespace, keep: dict[str, Any]) -> dict[str, Any]:
    big = 2000 if args.quick else args.sparse_n
    both = 300 if args.quick else args.compare_n
    iters = 30 if args.quick else args.max_iter
    rows = []
    exact, row = fit_parts(both, None, iters)
    row["rmse_deg"] = rmse_deg(exact)
    rows.append(row)
    print(f"  sparse: exact n={both} {row['seconds']:.1f} s rmse {row['rmse_deg']:.2f}", file=sys.stderr, flush=True)
    small, row = fit_parts(both, args.inducing, iters)
    row["rmse_deg"] = rmse_deg(small)
    row["rmse_vs_exact"] = row["rmse_deg"] / rows[0]["rmse_deg"]
    rows.append(row)
    print(f"  sparse: sparse n={both} {row['seconds']:.1f} s rmse {row['rmse_deg']:.2f}", file=sys.stderr, flush=True)
    trained, row = fit_parts(big, args.inducing, iters)
    row["rmse_deg"] = rmse_deg(trained)
    row["rmse_vs_exact"] = row["rmse_deg"] / rows[0]["rmse_deg"]
    row["under_2_min"] = row["seconds"] < 120.0
    rows.append(row)
    keep["sparse_latency_model"] = (trained, big, iters)
    print(f"  sparse: sparse n={big} {row['seconds']:.1f} s rmse {row['rmse_deg']:.2f}", file=sys.stderr, flush=True)
    return {"rows": rows, "table": table(
        f"(2b) sparse model (VFE, M={args.inducing} inducing points, max(M, 256) back-constraint centres per part), "
        f"{iters} iterations; test RMSE on the therapist's held-out repetitions",
        rows, [("model", "model", "s"), ("n", "N", "d"), ("seconds", "seconds", ".1f"),
               ("evaluations", "evals", "d"), ("rmse_deg", "test RMSE deg", ".2f"),
               ("rmse_vs_exact", "vs exact", ".3f"), ("peak_mib", "peak MiB", ".0f")])}


def section_latency(args: argparse.Namespace, keep: dict[str, Any]) -> dict[str, Any]:
    import numpy as np
    from threadpoolctl import threadpool_limits

    from bench_data import test_frames
    from rehabgp.data.kinect import parse_kinect_frame
    from rehabgp.data.recording import Recording
    from rehabgp.models.fastpredict import StreamingPredictor
    from rehabgp.spaces.kinect import KINECT_V2_JOINTS

    models = []
    n_lat = 300 if args.quick else args.latency_n
    if "exact_latency_model" in keep and keep["exact_latency_model"][1] == n_lat:
        models.append(("exact",) + keep["exact_latency_model"])
    else:
        trained, row = fit_parts(n_lat, None, 10 if args.quick else args.scaling_iters)
        models.append(("exact", trained, n_lat, row["max_iter"]))
        keep["exact_latency_model"] = (trained, n_lat, row["max_iter"])  # the api section times the same model
    if "sparse_latency_model" in keep:
        models.append(("sparse M=%d" % args.inducing,) + keep["sparse_latency_model"])
    recs, lines = test_frames()
    frames = [f for rec in recs for f in rec]
    repeat = 1 if args.quick else 3
    rows = []
    with threadpool_limits(1):  # one frame is a few small products: BLAS threads only add latency
        for name, trained, n, iters in models:
            sp = StreamingPredictor(trained, scale=0.5)
            for f in frames[:200]:  # warm-up
                sp.predict_frame(f)
            single = percentiles(time_calls(sp.predict_frame, frames, repeat))
            line_to_angles = percentiles(time_calls(lambda ln: sp.predict_frame(parse_kinect_frame(ln)), lines,
                                                     repeat))
            H = trained.human_space.encode(Recording(recs[0][:300], 30.0, list(KINECT_V2_JOINTS), kind="skeleton"),
                                           scale=0.5)
            batch_np = percentiles(time_calls(sp.predict_batch, [H] * 20, 1))
            rec300 = Recording(recs[0][:300], 30.0, list(KINECT_V2_JOINTS), kind="skeleton")
            batch_torch = percentiles(time_calls(trained.map_recording, [rec300] * 5, 1))
            # the documented API, one frame of features at a time: latent points, then mean and variance per part
            import rehabgp.models.inference as inference

            api = percentiles(time_calls(lambda h: trained.model.map_to_robot(h[None]), list(H) * repeat, 1))
            small, inference.SMALL_BATCH = inference.SMALL_BATCH, 0
            try:
                api_torch = percentiles(time_calls(lambda h: trained.model.map_to_robot(h[None]), list(H[:100]), 1))
            finally:
                inference.SMALL_BATCH = small
            ref, _ = trained.model.map_to_robot(H)
            low, high = trained.robot_space.spec.limit_arrays(trained.robot_space.motors)
            agree = float(np.abs(sp.predict_batch(H) - np.clip(ref, low, high)).max())
            rows.append({"model": name, "n_train": n, "train_iters": iters, "frame_p50_ms": single["p50_ms"],
                         "frame_p99_ms": single["p99_ms"], "frame_max_ms": single["max_ms"],
                         "line_p99_ms": line_to_angles["p99_ms"], "frames_timed": single["n"],
                         "batch300_ms": batch_np["p50_ms"], "batch300_torch_ms": batch_torch["p50_ms"],
                         "max_abs_diff_deg": agree, "p99_under_1ms": single["p99_ms"] < 1.0,
                         "api_frame_p50_ms": api["p50_ms"], "api_frame_p99_ms": api["p99_ms"],
                         "api_torch_frame_p50_ms": api_torch["p50_ms"], "api_torch_frame_p99_ms": api_torch["p99_ms"],
                         "load": load()})
            print(f"  latency {name}: p50 {single['p50_ms']:.3f} ms p99 {single['p99_ms']:.3f} ms",
                  file=sys.stderr, flush=True)
    return {"rows": rows, "table": table(
        "(3) inference latency, human frame -> 13 robot angles, three-part model (numpy single-frame path, 1 thread)",
        rows, [("model", "model", "s"), ("n_train", "N train", "d"), ("frame_p50_ms", "frame p50 ms", ".3f"),
               ("frame_p99_ms", "frame p99 ms", ".3f"), ("frame_max_ms", "frame max ms", ".2f"),
               ("line_p99_ms", "line->angles p99 ms", ".3f"), ("batch300_ms", "300 frames ms", ".2f"),
               ("batch300_torch_ms", "300 frames (torch path) ms", ".1f"),
               ("max_abs_diff_deg", "|fast - model| deg", ".1e"),
               ("api_frame_p50_ms", "API frame+var p50 ms", ".3f"), ("api_frame_p99_ms", "API p99 ms", ".3f"),
               ("api_torch_frame_p99_ms", "API torch path p99 ms", ".3f")])}


# ---------------------------------------------------------------------- main
def main(argv: list[str] | None = None) -> dict[str, Any]:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="small sizes (checks the suite, not the figures)")
    parser.add_argument("--sections", default="gpy,scaling,sparse,latency,api,device")
    parser.add_argument("--threads", type=int, default=None, help="torch and BLAS threads (default: all cores)")
    parser.add_argument("--gpy-iters", type=int, default=500, help="GPy's L-BFGS-B iterations")
    parser.add_argument("--gpy-sizes", default="600,1200", help="N of the GPy comparison")
    parser.add_argument("--model", default="default", help="SharedGPLVM settings of the GPy comparison, separated by "
                        "';', e.g. 'default;warm_levels=2,warm_iters=1.0'")
    parser.add_argument("--gpy-data", default="keraal,tanh_curves",
                        help="data sets of the GPy comparison: keraal (the embedded KERAAL-like frames), tanh_curves")
    parser.add_argument("--autograd", action="store_true", help="also time the plain autograd objective")
    parser.add_argument("--scaling-iters", type=int, default=50)
    parser.add_argument("--max-iter", type=int, default=200, help="rehabgp's iterations (the default model.max_iter)")
    parser.add_argument("--inducing", type=int, default=64)
    parser.add_argument("--sparse-n", type=int, default=20000)
    parser.add_argument("--compare-n", type=int, default=1000, help="N where exact and sparse are compared")
    parser.add_argument("--latency-n", type=int, default=2000)
    parser.add_argument("--busy-iters", type=int, default=30, help="L-BFGS iterations of the busy-neighbour fits")
    parser.add_argument("--device-n", type=int, default=1000, help="N of the device section's exact fit")
    parser.add_argument("--device-sparse-n", type=int, default=5000, help="N of the device section's sparse fit")
    parser.add_argument("--device-iters", type=int, default=50, help="L-BFGS iterations of the device section's fits")
    parser.add_argument("--json", type=Path, default=None)
    args = parser.parse_args(argv)

    import numpy as np
    import torch

    from bench_cli import limit_threads

    threads = args.threads or os.cpu_count() or 1
    limit_threads(threads)
    sections = [s.strip() for s in args.sections.split(",") if s.strip()]
    result: dict[str, Any] = {
        "machine": {"cpus": os.cpu_count(), "threads": threads, "platform": platform.platform(),
                    "processor": platform.processor(), "python": platform.python_version(),
                    "torch": torch.__version__, "numpy": np.__version__},
        "load_start": load(), "quick": args.quick, "sections": {}}
    keep: dict[str, Any] = {}
    started = time.perf_counter()
    runners = {"gpy": lambda: section_gpy(args), "scaling": lambda: section_scaling(args, keep),
               "sparse": lambda: section_sparse(args, keep), "latency": lambda: section_latency(args, keep),
               "gmr": lambda: section_gmr(args), "api": lambda: section_api(args, keep),
               "busy": lambda: section_busy(args), "device": lambda: section_device(args)}
    for name in sections:
        if name not in runners:
            parser.error(f"unknown section {name!r}; choose from {sorted(runners)}")
        print(f"[{name}] load {load()}", file=sys.stderr, flush=True)
        result["sections"][name] = runners[name]()
    result["load_end"] = load()
    result["seconds"] = time.perf_counter() - started
    print()
    print(f"machine: {threads} threads on {os.cpu_count()} cores; load average at start {result['load_start']}, "
          f"at end {result['load_end']}")
    for name in sections:
        print()
        print(result["sections"][name]["table"])
    print()
    doc = json.dumps({k: v for k, v in result.items()}, indent=2, default=str)
    print(doc)
    if args.json:
        args.json.write_text(doc + "\n", encoding="utf-8")
    return result


if __name__ == "__main__":
    main()
