"""What the benchmark sections share: peak memory, load, percentiles, plain tables, the default model fitted on
N benchmark frames and its test error, timed calls, ``--model`` settings."""
from __future__ import annotations

import os
import threading
import time
from typing import Any, Callable

__all__ = ["PeakRSS", "load", "percentiles", "table", "parse_model_args", "settings_text", "fit_parts", "rmse_deg",
           "time_calls"]


class PeakRSS:
    """Peak resident memory growth (MiB) of this process while the block runs (polled every 5 ms), above its
    resident memory at the start (after a garbage collection and ``malloc_trim``)."""

    def __init__(self, interval: float = 0.005):
        self.interval = interval
        self.page = os.sysconf("SC_PAGE_SIZE")

    def _rss(self) -> int:
        with open("/proc/self/statm") as fh:
            return int(fh.read().split()[1]) * self.page

    def __enter__(self) -> "PeakRSS":
        import ctypes
        import gc

        gc.collect()
        try:  # hand memory freed by earlier fits back to the system, so that it is not reused unseen
            ctypes.CDLL("libc.so.6").malloc_trim(0)
        except (OSError, AttributeError):  # not glibc
            pass
        self.base = self._rss()
        self.peak = self.base
        self._stop = threading.Event()

        def poll() -> None:
            while not self._stop.is_set():
                self.peak = max(self.peak, self._rss())
                time.sleep(self.interval)

        self._thread = threading.Thread(target=poll, daemon=True)
        self._thread.start()
        return self

    def __exit__(self, *exc: Any) -> None:
        self._stop.set()
        self._thread.join()
        self.peak = max(self.peak, self._rss())
        self.mib = (self.peak - self.base) / 2 ** 20
        self.total_mib = self.peak / 2 ** 20


def load() -> list[float]:
    return [round(x, 2) for x in os.getloadavg()]


def percentiles(seconds: list[float]) -> dict[str, float]:
    import numpy as np

    ms = np.asarray(seconds) * 1e3
    return {"p50_ms": float(np.percentile(ms, 50)), "p90_ms": float(np.percentile(ms, 90)),
            "p99_ms": float(np.percentile(ms, 99)), "max_ms": float(ms.max()), "mean_ms": float(ms.mean()),
            "n": int(ms.size)}


def table(title: str, rows: list[dict[str, Any]], columns: list[tuple[str, str, str]]) -> str:
    """A plain-text table: ``columns`` are ``(key, header, format)``."""
    cells = [[h for _, h, _ in columns]]
    for row in rows:
        cells.append([("-" if row.get(k) is None else format(row[k], f)) for k, _, f in columns])
    widths = [max(len(r[i]) for r in cells) for i in range(len(columns))]
    lines = [title, "  ".join(c.rjust(w) for c, w in zip(cells[0], widths)),
             "  ".join("-" * w for w in widths)]
    lines += ["  ".join(c.rjust(w) for c, w in zip(r, widths)) for r in cells[1:]]
    return "\n".join(lines)


def parse_model_args(text: str) -> list[dict[str, Any]]:
    """``"default;warm_levels=2,warm_iters=1.0"`` -> ``[{}, {"warm_levels": 2, "warm_iters": 1.0}]``: settings
    separated by ``;``, each ``default`` or ``key=value`` pairs (values read as YAML)."""
    import yaml

    out: list[dict[str, Any]] = []
    for setting in (t.strip() for t in text.split(";") if t.strip()):
        args: dict[str, Any] = {}
        for item in (t.strip() for t in setting.split(",") if t.strip() and t.strip() != "default"):
            key, sep, value = item.partition("=")
            if not sep:
                raise SystemExit(f"--model: expected default or key=value pairs, got {item!r}")
            args[key.strip()] = yaml.safe_load(value)
        out.append(args)
    return out or [{}]


def settings_text(settings: dict[str, Any]) -> str:
    return " ".join(f"{k}={v}" for k, v in settings.items()) or "defaults"


def fit_parts(n: int, inducing: int | None, max_iter: int) -> tuple[Any, dict[str, Any]]:
    from bench_data import body_part_data, trained_model

    H, R = body_part_data(n)
    with PeakRSS() as mem:
        start = time.perf_counter()
        trained = trained_model(H, R, {"inducing": inducing, "max_iter": max_iter})
        seconds = time.perf_counter() - start
    fits = [p.fit_result for p in trained.model.parts.values()]
    evals = sum(f.evaluations for f in fits)
    return trained, {"n": n, "model": "exact" if inducing is None else f"sparse M={inducing}",
                     "max_iter": max_iter, "seconds": seconds, "evaluations": evals,
                     "ms_per_eval": 1e3 * seconds / max(evals, 1), "peak_mib": mem.mib, "load": load()}


def rmse_deg(trained: Any) -> float:
    import numpy as np
    from bench_data import test_data

    Ht, Rt = test_data()
    mean, _ = trained.model.map_to_robot(Ht)
    return float(np.sqrt(((mean - Rt) ** 2).mean()))


def time_calls(fn: Callable[[Any], Any], items: list[Any], repeat: int) -> list[float]:
    """Seconds of each ``fn(item)``, the items ``repeat`` times over."""
    out = []
    clock = time.perf_counter
    for _ in range(repeat):
        for item in items:
            start = clock()
            fn(item)
            out.append(clock() - start)
    return out
