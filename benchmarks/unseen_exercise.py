"""How the human-to-robot map holds on an exercise the model never saw: each exercise left out in turn.

    python benchmarks/unseen_exercise.py                                   # seed 0, the default model
    python benchmarks/unseen_exercise.py --exercise RTK body_parts=paper model.latent_dim=2
    python benchmarks/unseen_exercise.py --seed 1 --json unseen1.json threads=1

For each left-out exercise the demo config's model is trained on the other exercises only
(``data.exercises``); the left-out exercise's correct repetitions of the model's human view are then
mapped frame by frame (human -> latent -> robot) and compared with the robot angles paired with them:
RMSE in degrees over each body part's motors, beside the frame-wise GP regression of ``mean_demo``
(every human feature to every motor, fitted on the same training frames). Table 1 imitates exercises
the model was trained on; this measures what a ``body_parts`` choice costs on movements outside the
training set (a new exercise, a patient's own variant). Prints one JSON document.
"""
from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_cli import demo_config_parser, emit_json  # noqa: E402  (a script beside this one)

__all__ = ["measure", "main"]


def _part_rmse(prediction: np.ndarray, truth: np.ndarray, specs: dict[str, dict[str, Any]]) -> dict[str, float]:
    from rehabgp.evaluation import rmse

    return {part: round(rmse(prediction[:, s["robot"]], truth[:, s["robot"]]), 3) for part, s in specs.items()}


def measure(seed: int, overrides: list[str], exercises: list[str] | None = None) -> dict[str, Any]:
    """Leave each exercise out (or those named), train on the rest, map the left-out one frame by frame.

    :param seed: the config's seed (data and model).
    :param overrides: Hydra overrides of the ``demo`` config (``data.exercises`` sets the pool).
    :param exercises: the exercises to leave out (default: every exercise of the pool, in turn).
    :return: the JSON document as a dict.
    """
    from hydra import compose, initialize_config_module

    from rehabgp.data.datasets import select
    from rehabgp.errors import ConfigError, DataError
    from rehabgp.schema import register
    from rehabgp.workflow import build_source, train
    from rehabgp_experiments.imitation import fit_regressions

    register("demo")
    base = ["tracking.enabled=false", f"seed={seed}", "progress=false", *overrides]
    with initialize_config_module("rehabgp_conf", version_base=None):
        pool_cfg = compose("demo", overrides=base)
        pool = build_source(pool_cfg.data)
        names = list(pool.exercises)
        wanted = names if exercises is None else list(exercises)
        unknown = sorted(set(wanted) - set(names))
        if unknown:
            raise ConfigError(f"unknown exercise(s) {unknown}; the data have {names}")
        if len(names) < 2:
            raise ConfigError(f"leaving an exercise out needs two exercises at least, the data have {names}")
        configs = {ex: compose("demo", overrides=[*base, f"data.exercises=[{','.join(n for n in names if n != ex)}]"])
                   for ex in wanted}
    result: dict[str, Any] = {"seed": seed, "overrides": list(overrides), "left_out": {}}
    for ex in wanted:
        cfg = configs[ex]
        source = build_source(cfg.data)
        start = time.perf_counter()
        trained = train(cfg, source, progress=False)[0]
        seconds = time.perf_counter() - start
        model = trained.model
        seqs = select(pool.sequences(), role=model.human_view, exercise=ex, label="correct")
        if not seqs or any(s.robot is None for s in seqs):
            raise DataError(f"exercise {ex!r}: no correct {model.human_view} repetitions paired with robot angles")
        *_, gpr, _ = fit_regressions(cfg, trained, source, joint=True)
        humans = [trained.human_space.encode(s.human) for s in seqs]
        truth = np.concatenate([trained.robot_space.encode(s.robot) for s in seqs])
        latent = np.concatenate([model.map_to_robot(h)[0] for h in humans])
        regression = np.concatenate([gpr.predict(h)[0] for h in humans])
        result["left_out"][ex] = {"trained_on": [n for n in names if n != ex], "repetitions": len(seqs),
                                  "latent_model_deg": _part_rmse(latent, truth, model.part_specs),
                                  "gpr_deg": _part_rmse(regression, truth, model.part_specs),
                                  "train_s": round(seconds, 1)}
    return result


def main(argv: list[str] | None = None) -> int:
    """Command line: print (and with ``--json`` write) the document; a bad config exits 2 with one line."""
    parser = demo_config_parser(__doc__.split("\n\n")[0])
    parser.add_argument("--exercise", action="append", default=None, help="leave out only this one (repeatable)")
    args = parser.parse_args(argv)
    return emit_json("unseen_exercise", lambda: measure(args.seed, list(args.overrides), args.exercise), args.json)


if __name__ == "__main__":
    sys.exit(main())
