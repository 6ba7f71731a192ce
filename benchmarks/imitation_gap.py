"""Where Table 1's error comes from: the latent model's imitation against ``mean_demo``, decomposed.

    python benchmarks/imitation_gap.py                  # seed 0, trains the demo config (about 2 minutes)
    python benchmarks/imitation_gap.py --seed 1 --json gap1.json
    python benchmarks/imitation_gap.py --model outputs/.../model.pt   # a model trained on the embedded default
    python benchmarks/imitation_gap.py model.latent_dim=3               # Hydra overrides of the demo config

On the embedded synthetic data only: it uses the phase each demonstration was generated with
(known there, never to a method), to separate what timing costs from what the human-to-robot map
costs. Normalised RMSE against the ideal robot demonstration, per exercise and mean, of:

* ``latent_gmr``: the shared GP-LVM with GMM/GMR (the default, as in Table 1);
* ``latent_gmr_known_phase``: the same with each demonstration re-timed to the generator's phase
  (a perfect alignment) before the GMM;
* ``mean_demo`` / ``mean_demo_known_phase``: the time-normalised (or perfectly aligned) mean
  demonstration mapped by one GP regression from all human features to all motors;
* ``part_gpr_own`` / ``part_gpr_all``: the mean demonstration mapped by one GP regression per
  body part, reading the part's own human features (as the latent model does) or all of them;
* ``demo_robot_mean`` / ``robot_gmr``: the robot angles recorded with the demonstrations,
  averaged after time normalisation or through GMR (what averaging and GMR cost with a perfect map).

``reconstruction_deg``: RMSE (degrees) of each part's robot motors on the training frames, through
the latent model (human -> latent -> robot) and through the per-part GP regression on own features.
Prints one JSON document.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from typing import Any

import numpy as np


def _retime(frames: np.ndarray, phase: np.ndarray, n: int) -> np.ndarray:
    """``frames`` recorded at ``phase`` (monotone in [0, 1]) resampled at ``n`` evenly spaced phases."""
    grid = np.linspace(0.0, 1.0, n)
    return np.stack([np.interp(grid, phase, frames[:, j]) for j in range(frames.shape[1])], axis=1)


def measure(seed: int, overrides: list[str], model_path: str | None) -> dict[str, Any]:
    from hydra import compose, initialize_config_module

    from rehabgp.data.datasets import SyntheticSource, select, training_arrays
    from rehabgp.evaluation import normalised_rmse, resample_to
    from rehabgp.models.gpr import GPRegressor
    from rehabgp.motion import fit_ideal_motion, ideal_robot_motion
    from rehabgp.workflow import build_source, load_trained, train

    with initialize_config_module("rehabgp_conf", version_base=None):
        cfg = compose("demo", overrides=["tracking.enabled=false", f"seed={seed}", "progress=false", *overrides])
    source = build_source(cfg.data)
    if not isinstance(source, SyntheticSource):
        raise SystemExit("imitation_gap: needs the embedded synthetic data (data=synthetic): it reads the "
                         "demonstrations' generated phases")
    start = time.perf_counter()
    trained = load_trained(model_path) if model_path else train(cfg, source, progress=False)[0]
    train_s = time.perf_counter() - start
    model, human_space, robot_space = trained.model, trained.human_space, trained.robot_space
    phases = {s.human.metadata["source"]: s.phase for s in source.dataset.sequences}

    stride = int(cfg.data.get("stride", 1) or 1)
    train_seqs = select(source.sequences(), role=model.human_view, split="train")
    H, R = training_arrays(train_seqs, human_space, robot_space, stride=stride)
    joint_gpr = GPRegressor(seed=seed).fit(H, R)
    specs = model.part_specs
    own_gprs = {p: GPRegressor(seed=seed).fit(H[:, s["human"]], R[:, s["robot"]]) for p, s in specs.items()}
    all_gprs = {p: GPRegressor(seed=seed).fit(H, R[:, s["robot"]]) for p, s in specs.items()}

    scores: dict[str, dict[str, float]] = {}

    def score(name: str, exercise: str, prediction: np.ndarray, truth: np.ndarray) -> None:
        scores.setdefault(name, {})[exercise] = round(float(normalised_rmse(prediction, truth)), 4)

    for ex in source.exercises:
        seqs = select(source.sequences(), role=model.human_view, exercise=ex, label="correct", split="train")
        demos = [human_space.encode(s.human) for s in seqs]
        robots = [robot_space.encode(s.robot) for s in seqs]
        truth = robot_space.encode(source.ideal_robot(ex))
        n = truth.shape[0]
        aligned = [_retime(d, phases[s.name], n) for d, s in zip(demos, seqs)]
        mean_human = np.mean([resample_to(d, n) for d in demos], axis=0)
        aligned_mean = np.mean(aligned, axis=0)

        score("latent_gmr", ex, ideal_robot_motion(model, demos, n_out=n, variance_samples=0).robot_mean, truth)
        score("latent_gmr_known_phase", ex,
              ideal_robot_motion(model, aligned, n_out=n, variance_samples=0, alignment="none").robot_mean, truth)
        score("mean_demo", ex, joint_gpr.predict(mean_human)[0], truth)
        score("mean_demo_known_phase", ex, joint_gpr.predict(aligned_mean)[0], truth)
        for name, gprs, cols in (("part_gpr_own", own_gprs, None), ("part_gpr_all", all_gprs, slice(None))):
            parts = {p: gprs[p].predict(mean_human[:, s["human"] if cols is None else cols])[0]
                     for p, s in specs.items()}
            score(name, ex, model.robot_columns(parts), truth)
        score("demo_robot_mean", ex, np.mean([resample_to(r, n) for r in robots], axis=0), truth)
        score("robot_gmr", ex, fit_ideal_motion(robots, n_out=n, candidates=range(2, 21)).mean, truth)

    for per_exercise in scores.values():
        per_exercise["mean"] = round(float(np.mean(list(per_exercise.values()))), 4)

    latent_robot = model.predict_robot(model.latent(H))[0]
    reconstruction = {}
    for p, s in specs.items():
        cols = s["robot"]
        reconstruction[p] = {
            "latent_model": round(float(np.sqrt(np.mean((latent_robot[:, cols] - R[:, cols]) ** 2))), 2),
            "part_gpr_own": round(float(np.sqrt(np.mean((own_gprs[p].predict(H[:, s["human"]])[0] - R[:, cols]) ** 2))), 2),
        }
    return {"seed": seed, "overrides": overrides, "model": model_path, "train_s": round(train_s, 1),
            "training_frames": int(H.shape[0]), "nrmse": scores, "reconstruction_deg": reconstruction}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--model", default=None, help="a model.pt trained on the embedded default at this seed")
    parser.add_argument("--json", default=None, help="also write the JSON document here")
    parser.add_argument("overrides", nargs="*", help="Hydra overrides of the demo config")
    args = parser.parse_args(argv)
    result = measure(args.seed, list(args.overrides), args.model)
    text = json.dumps(result, indent=2)
    print(text)
    if args.json:
        with open(args.json, "w") as fh:
            fh.write(text + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
