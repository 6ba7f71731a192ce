"""Scaling of the exact and the sparse three-part model: fit time and held-out error against N, with a plot.

    python benchmarks/scaling.py                      # about 8 minutes on 2 idle cores, one thread
    python benchmarks/scaling.py --quick              # small sizes and few iterations: checks the script (a minute)
    python benchmarks/scaling.py --max-n 100000       # the sparse list continued (x4) up to 100,000 frames
    python benchmarks/scaling.py --plot /tmp/s.png --json s.json
    python benchmarks/scaling.py --exact-n 1000 --sparse-n 1000 --data-seed 1   # another synthetic data set

Each fit is the default three-part model of ``rehabgp-train`` (left arm, right arm, spine; two views per part) on
``N`` paired training frames of the embedded synthetic data set (``bench_data.body_part_data``, as
``benchmarks/run.py``'s scaling and sparse sections), exact or sparse (``model.inducing=M``, by default ``auto``: M chosen from N), with the model's own
settings (``model.max_iter`` included) unless ``--max-iter`` says otherwise. Every fit is timed on the wall clock
in this process with one torch and BLAS thread (``--threads``), wall clock and process CPU time (the fairer clock on
a loaded machine), and scored on the same held-out frames, the
therapist's test repetitions (``bench_data.test_data``): RMSE in degrees over the 13 robot motors.

Prints one JSON document (one row a fit: model, N, M, seconds, iterations, held-out RMSE, load average) and writes
a PNG with two panels, seconds and held-out error against N (log x), exact and sparse lines, to ``--plot``
(default: ``scaling.png`` in the current directory; run outputs are not committed, so not in ``benchmarks/``).
"""
from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from bench_cli import emit_json  # noqa: E402  (scripts beside this one)
from bench_common import fit_parts, load, rmse_deg, table  # noqa: E402

EXACT_N = [250, 500, 1000]
SPARSE_N = [1000, 4000, 16000]
QUICK_EXACT_N, QUICK_SPARSE_N, QUICK_ITERS = [100, 200], [200, 600], 10


def sizes(text: str | None, default: list[int]) -> list[int]:
    """``"250,500"`` -> ``[250, 500]``; ``None`` -> ``default``."""
    if text is None:
        return list(default)
    try:
        out = [int(t) for t in text.split(",") if t.strip()]
    except ValueError:
        raise SystemExit(f"scaling.py: expected comma-separated frame counts, got {text!r}") from None
    if not out or min(out) < 2:
        raise SystemExit(f"scaling.py: expected frame counts of 2 or more, got {text!r}")
    return out


def extend_to(ns: list[int], max_n: int | None) -> list[int]:
    """``ns`` continued by factors of 4 while under ``max_n``, then ``max_n`` itself (nothing where ``None``)."""
    if max_n is None or max_n <= max(ns):
        return ns
    out, n = list(ns), max(ns) * 4
    while n < max_n:
        out.append(n)
        n *= 4
    return out + [max_n]


def inducing_arg(text: str) -> int | str:
    """``--inducing``: a positive number of inducing points per view, or ``auto`` (M chosen from N)."""
    if text == "auto":
        return text
    try:
        m = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive int or 'auto', got {text!r}") from None
    if m < 1:
        raise argparse.ArgumentTypeError(f"expected a positive int or 'auto', got {text!r}")
    return m


def fit_seeded(n: int, inducing: int | str | None, max_iter: int, data_seed: int) -> tuple[Any, dict[str, Any]]:
    """``bench_common.fit_parts`` on the frames of data seed ``data_seed`` (seed 0: ``fit_parts`` itself)."""
    if data_seed == 0:
        return fit_parts(n, inducing, max_iter)
    from bench_data import body_part_data, trained_model
    from bench_common import PeakRSS

    H, R = body_part_data(n, seed=data_seed)
    with PeakRSS() as mem:
        start = time.perf_counter()
        trained = trained_model(H, R, {"inducing": inducing, "max_iter": max_iter})
        seconds = time.perf_counter() - start
    evals = sum(p.fit_result.evaluations for p in trained.model.parts.values())
    return trained, {"seconds": seconds, "evaluations": evals, "ms_per_eval": 1e3 * seconds / max(evals, 1),
                     "peak_mib": mem.mib, "load": load()}


def heldout_rmse(trained: Any, data_seed: int) -> float:
    """``run.rmse_deg`` on the test frames of data seed ``data_seed``."""
    if data_seed == 0:
        return rmse_deg(trained)
    import numpy as np
    from bench_data import test_data

    Ht, Rt = test_data(data_seed)
    mean, _ = trained.model.map_to_robot(Ht)
    return float(np.sqrt(((mean - Rt) ** 2).mean()))


def scaling_rows(exact_n: list[int], sparse_n: list[int], inducing: int | str, max_iter: int,
                 data_seed: int = 0) -> list[dict[str, Any]]:
    """One fit per size, exact then sparse: each row's seconds, iterations and held-out RMSE (degrees). ``M`` is the
    setting (a number or ``auto``), ``M_used`` the inducing points per view it gave at that N."""
    from bench_data import body_part_data

    rows = []
    for inducing_m, ns in ((None, exact_n), (inducing, sparse_n)):
        for n in ns:
            body_part_data(n, seed=data_seed)  # the frames (cached), so that the CPU time is the fit's as the wall time is
            cpu = time.process_time()
            trained, fit = fit_seeded(n, inducing_m, max_iter, data_seed)
            cpu = time.process_time() - cpu
            fits = [p.fit_result for p in trained.model.parts.values()]
            used = sorted({v.num_inducing for p in trained.model.parts.values() for v in p.views.values()
                           if hasattr(v, "num_inducing")})
            row = {"model": "exact" if inducing_m is None else "sparse", "N": n, "M": inducing_m,
                   "M_used": used[0] if len(used) == 1 else (used or None), "data_seed": data_seed,
                   "max_iter": max_iter, "seconds": round(fit["seconds"], 3), "cpu_seconds": round(cpu, 3),
                   "iterations": sum(f.iterations for f in fits), "evaluations": fit["evaluations"],
                   "ms_per_eval": round(fit["ms_per_eval"], 3),
                   "heldout_rmse_deg": round(heldout_rmse(trained, data_seed), 4),
                   "peak_mib": round(fit["peak_mib"], 1), "load": fit["load"]}
            rows.append(row)
            label = row["model"] if inducing_m is None else f"sparse M={row['M_used']}"
            print(f"  {label} N={n}: {row['seconds']:.1f} s ({row['cpu_seconds']:.1f} s CPU), "
                  f"{row['iterations']} iterations, held-out {row['heldout_rmse_deg']:.3f} deg, load {row['load']}", file=sys.stderr, flush=True)
    return rows


def shared_n_gap(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Where both models were fitted on the same N: the sparse model's held-out error over the exact one's."""
    exact = {r["N"]: r for r in rows if r["model"] == "exact"}
    return [{"N": r["N"], "M": r["M"], "M_used": r["M_used"], "exact_rmse_deg": exact[r["N"]]["heldout_rmse_deg"],
             "sparse_rmse_deg": r["heldout_rmse_deg"],
             "sparse_over_exact": round(r["heldout_rmse_deg"] / exact[r["N"]]["heldout_rmse_deg"], 4)}
            for r in rows if r["model"] == "sparse" and r["N"] in exact]


def plot(rows: list[dict[str, Any]], path: Path, title: str) -> None:
    """Two panels, seconds and held-out RMSE against N (log x; seconds log y), a line per model."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax_t, ax_e) = plt.subplots(1, 2, figsize=(10, 4))
    for model, style in (("exact", "o-"), ("sparse", "s-")):
        mine = sorted((r for r in rows if r["model"] == model), key=lambda r: r["N"])
        if not mine:
            continue
        label = model if model == "exact" else f"sparse M={mine[0]['M']}"
        if model == "sparse" and mine[0]["M"] == "auto":
            label += " (" + ", ".join(str(r["M_used"]) for r in mine) + ")"
        ns = [r["N"] for r in mine]
        line, = ax_t.plot(ns, [r["seconds"] for r in mine], style, label=f"{label}, wall")
        ax_t.plot(ns, [r["cpu_seconds"] for r in mine], style[0] + "--", color=line.get_color(),
                  mfc="none", label=f"{label}, CPU")
        ax_e.plot(ns, [r["heldout_rmse_deg"] for r in mine], style, label=label)
    ax_t.set(xscale="log", yscale="log", xlabel="N (training frames)", ylabel="fit time (s): wall, and process CPU")
    ax_e.set(xscale="log", xlabel="N (training frames)", ylabel="held-out RMSE (deg, 13 motors)")
    for ax in (ax_t, ax_e):
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true",
                        help=f"exact N {QUICK_EXACT_N}, sparse N {QUICK_SPARSE_N}, {QUICK_ITERS} iterations: "
                             "checks the script, not the figures")
    parser.add_argument("--exact-n", default=None, help=f"N of the exact fits (default {EXACT_N})")
    parser.add_argument("--sparse-n", default=None, help=f"N of the sparse fits (default {SPARSE_N})")
    parser.add_argument("--max-n", type=int, default=None,
                        help="continue the sparse list by factors of 4 up to this N (e.g. 100000)")
    parser.add_argument("--inducing", type=inducing_arg, default="auto",
                        help="M, the sparse model's inducing points per view, or auto (the default: chosen from N, "
                             "rehabgp.models.sparse.inducing_points)")
    parser.add_argument("--data-seed", type=int, default=0,
                        help="seed of the synthetic data set (training and held-out frames; default 0)")
    parser.add_argument("--max-iter", type=int, default=None,
                        help="L-BFGS iterations per part (default: the model's own model.max_iter)")
    parser.add_argument("--threads", type=int, default=1, help="torch and BLAS threads (default 1)")
    parser.add_argument("--plot", type=Path, default=Path("scaling.png"),
                        help="where to write the PNG (default: scaling.png in the current directory)")
    parser.add_argument("--json", type=Path, default=None, help="also write the JSON document here")
    args = parser.parse_args(argv)

    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):  # libraries loaded from now on
        os.environ[var] = str(args.threads)
    import numpy as np
    import torch
    from threadpoolctl import threadpool_info

    from bench_cli import limit_threads
    from bench_data import compose_config

    limit_threads(args.threads)
    exact_n = QUICK_EXACT_N if args.quick else sizes(args.exact_n, EXACT_N)
    sparse_n = extend_to(QUICK_SPARSE_N if args.quick else sizes(args.sparse_n, SPARSE_N), args.max_n)
    max_iter = QUICK_ITERS if args.quick else (args.max_iter or int(compose_config("train").model.max_iter))
    result: dict[str, Any] = {
        "machine": {"cpus": os.cpu_count(), "threads": args.threads, "platform": platform.platform(),
                    "processor": platform.processor(), "python": platform.python_version(),
                    "torch": torch.__version__, "numpy": np.__version__,
                    "blas_threads": sorted({lib["num_threads"] for lib in threadpool_info()})},
        "quick": args.quick, "max_iter": max_iter, "inducing": args.inducing, "data_seed": args.data_seed,
        "load_start": load()}

    def compute() -> dict[str, Any]:
        started = time.perf_counter()
        rows = scaling_rows(exact_n, sparse_n, args.inducing, max_iter, args.data_seed)
        result.update(rows=rows, shared_n=shared_n_gap(rows), load_end=load(),
                      seconds=round(time.perf_counter() - started, 1), plot=str(args.plot))
        plot(rows, args.plot, f"default three-part model, {max_iter} L-BFGS iterations per part, {args.threads} "
                              f"thread(s); load {result['load_start']} -> {result['load_end']}")
        print(table(f"fit time and held-out error against N ({max_iter} iterations per part, {args.threads} "
                    "thread(s))", rows,
                    [("model", "model", "s"), ("N", "N", "d"), ("M_used", "M", "d"), ("seconds", "seconds", ".1f"),
                     ("cpu_seconds", "CPU s", ".1f"), ("iterations", "iterations", "d"), ("ms_per_eval", "ms/eval", ".1f"),
                     ("heldout_rmse_deg", "held-out RMSE deg", ".3f")]), file=sys.stderr)
        print(f"plot: {args.plot}", file=sys.stderr)
        return result

    return emit_json("scaling.py", compute, args.json)


if __name__ == "__main__":
    sys.exit(main())
