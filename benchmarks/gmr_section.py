"""Section ``gmr`` of ``run.py`` (not in the default list): the cost of ``rehabgp-imitate``'s GMM/GMR stage, the
component count cross-validated, on synthetic latent paths of the size of six 40 s demonstrations."""
from __future__ import annotations

import argparse
import sys
import time
from typing import Any

from bench_common import load, table


def section_gmr(args: argparse.Namespace) -> dict[str, Any]:
    """The ideal motion of one exercise from six 40 s demonstrations at 30 Hz (``rehabgp-imitate``'s GMM/GMR
    stage, three body parts of 3-D latent paths), the component count cross-validated over 2-20."""
    import importlib

    import numpy as np

    gmr = importlib.import_module("rehabgp.motion.gmr")  # the package exports a function of that name
    rng = np.random.default_rng(0)
    n_demos, frames = (3, 200) if args.quick else (6, 1200)
    candidates = range(2, 6) if args.quick else range(2, 21)

    def demos() -> list[np.ndarray]:
        out = []
        for _ in range(n_demos):  # repetitions of a movement, each with its own amplitude and noise
            t = np.linspace(0.0, 1.0, frames)
            a = 1.0 + 0.1 * rng.standard_normal()
            x = np.stack([a * np.sin(2 * np.pi * t), np.cos(2 * np.pi * t) ** 2, a * t * np.sin(6 * np.pi * t)], 1)
            out.append(x + 0.03 * rng.standard_normal(x.shape))
        return out

    rows = []
    for label, cap in (("default", gmr.CV_MAX_FRAMES), ("every frame", None)):
        parts = 3 if cap is not None else 1  # every frame: one part is enough to show the cost
        start = time.perf_counter()
        counts = []
        for _ in range(parts):
            trajs = demos()
            best, _ = gmr.cross_validated_components(trajs, candidates, max_frames=cap)
            gmr.fit_ideal_motion(trajs, n_components=best, alignment="resample")
            counts.append(best)
        seconds = time.perf_counter() - start
        rows.append({"cv_frames": label, "parts": parts, "demonstrations": n_demos, "frames": frames,
                     "seconds": seconds, "seconds_per_part": seconds / parts, "counts": counts, "load": load()})
        print(f"  gmr {label}: {seconds:.1f} s for {parts} part(s), counts {counts}", file=sys.stderr, flush=True)
    return {"rows": rows, "table": table(
        f"(5) ideal motion of one exercise: {n_demos} demonstrations of {frames} frames, 3-D latent paths, component "
        f"count cross-validated over {candidates.start}-{candidates.stop - 1}",
        rows, [("cv_frames", "CV folds on", "s"), ("parts", "parts", "d"), ("seconds", "seconds", ".1f"),
               ("seconds_per_part", "s per part", ".1f")])}
