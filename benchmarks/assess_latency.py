"""How long assessing a recording takes once the model is loaded and the assessor calibrated.

    python benchmarks/assess_latency.py --model outputs/.../model.pt          # a model trained on the default
    python benchmarks/assess_latency.py --seconds 30 --repeats 5 threads=1     # trains one first (minutes)

The recording is ``--seconds`` long: repetitions of ``--exercise`` from the labelled assessment set
laid end to end (one of them with an error). Reported: loading the model, calibrating the assessor
(the reference and the demonstrations left out one at a time: once per exercise and model), and the
assessment of the recording (encoding, frame scores, verdict, segments and error), median and
maximum over ``--repeats`` runs, with the strategy and the machine's load. Prints one JSON document.
"""
from __future__ import annotations

import os
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_cli import demo_config_parser, emit_json  # noqa: E402  (a script beside this one)
from bench_data import end_to_end  # noqa: E402

__all__ = ["measure", "main"]


def _recording(exercise: str, seconds: float, seed: int) -> Any:
    from rehabgp.data.synthetic_assessment import error_repetitions

    reps = error_repetitions(exercise, "correct", 8, seed=seed)
    reps.insert(1, error_repetitions(exercise, "arms_not_raised" if exercise != "ELK" else "arm_not_tilted", 1,
                                     seed=seed)[0])
    return end_to_end(reps, seconds)


def measure(model_path: str | None, seconds: float, repeats: int, exercise: str, seed: int,
            overrides: list[str]) -> dict[str, Any]:
    """Time the assessment of one ``seconds``-long recording; the JSON document as a dict."""
    from hydra import compose, initialize_config_module

    from rehabgp.assessment import fitted_assessor
    from rehabgp.schema import register
    from rehabgp.workflow import configure_threads, load_trained, train

    register("demo")
    with initialize_config_module("rehabgp_conf", version_base="1.3"):
        cfg = compose("demo", overrides=[f"seed={seed}", "progress=false", "tracking.enabled=false", *overrides])
    configure_threads(cfg)
    with tempfile.TemporaryDirectory(prefix="assess_latency_") as scratch:
        if model_path is None:  # a model of the demo's config, saved and loaded as a user's would be, then removed
            trained, _, _ = train(cfg)
            model_path = str(Path(scratch) / "model.pt")
            trained.save(model_path, overwrite=True)
        start = time.perf_counter()
        trained = load_trained(model_path)
        load_s = time.perf_counter() - start
    start = time.perf_counter()
    assessor = fitted_assessor(trained, exercise, cfg.assessment)
    calibrate_s = time.perf_counter() - start
    recording = _recording(exercise, seconds, seed)
    times, result = [], None
    for _ in range(max(1, repeats)):
        start = time.perf_counter()
        result = assessor.assess(trained.human_space.encode(recording))
        times.append(time.perf_counter() - start)
    return {"strategy": assessor.strategy.name, "exercise": exercise, "recording_s": recording.n_frames / recording.fps,
            "frames": recording.n_frames, "load_model_s": round(load_s, 4), "calibrate_s": round(calibrate_s, 4),
            "assess_s": {"median": round(float(np.median(times)), 4), "max": round(float(np.max(times)), 4),
                         "repeats": len(times)},
            "under_1s": bool(np.median(times) < 1.0), "label": result.label,
            "segments": len(result.segments), "load_average": list(os.getloadavg())}


def main(argv: list[str] | None = None) -> int:
    parser = demo_config_parser(__doc__.splitlines()[0])
    parser.add_argument("--model", default=None, help="a model file (default: train the demo config's model)")
    parser.add_argument("--seconds", type=float, default=30.0)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--exercise", default="CTK")
    args = parser.parse_args(argv)
    return emit_json("assess_latency", lambda: measure(args.model, args.seconds, args.repeats, args.exercise,
                                                       args.seed, list(args.overrides)), args.json)


if __name__ == "__main__":
    sys.exit(main())
