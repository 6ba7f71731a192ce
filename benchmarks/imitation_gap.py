"""Where Table 1's error comes from: the latent model's imitation against ``mean_demo``, decomposed.

    python benchmarks/imitation_gap.py                  # seed 0, trains the demo config (about 4 minutes)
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

``reconstruction_deg``: RMSE (degrees) of each part's robot motors, through the latent model
(human -> latent -> robot), a GP regression refitted from the model's latent points of the training
frames to the part's motors (``latent_gpr``: what the latent points themselves hold), the per-part
GP regression on its own features and the joint GP regression of ``mean_demo``, on the frames the
models were fitted on (``training_frames``: every ``data.stride``-th frame of the training
repetitions) and on every frame of those repetitions (``all_frames``). The GMM/GMR settings are the config's ``imitation`` group; with ``--model`` the
``model.*`` overrides do not apply (the model is loaded, not trained). Prints one JSON document.
"""
from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_cli import demo_config_parser, emit_json  # noqa: E402  (a script beside this one)

__all__ = ["retime_by_phase", "measure", "main"]


def retime_by_phase(frames: np.ndarray, phase: np.ndarray, n: int) -> np.ndarray:
    """Frames recorded at known phases, resampled at ``n`` evenly spaced phases (a perfect alignment).

    :param frames: ``(T, D)`` frames.
    :param phase: ``(T,)`` the phase in ``[0, 1]`` of each frame, increasing.
    :param n: the number of output frames.
    :return: ``(n, D)``.
    """
    from rehabgp.errors import DataError

    frames, phase = np.asarray(frames, dtype=np.float64), np.asarray(phase, dtype=np.float64)
    if frames.ndim != 2 or phase.shape != (frames.shape[0],):
        raise DataError(f"phase {phase.shape} does not match frames {frames.shape}")
    if np.any(np.diff(phase) <= 0):
        raise DataError("the phase must increase from frame to frame")
    grid = np.linspace(0.0, 1.0, n)
    return np.stack([np.interp(grid, phase, frames[:, j]) for j in range(frames.shape[1])], axis=1)


def measure(seed: int, overrides: list[str], model_path: str | None) -> dict[str, Any]:
    """Train (or load) the demo config's model and score every row of the decomposition.

    :param seed: the config's seed (data, model, GMM).
    :param overrides: Hydra overrides of the ``demo`` config.
    :param model_path: a saved model to use instead of training one.
    :return: the JSON document as a dict.
    """
    from hydra import compose, initialize_config_module

    from rehabgp.data.datasets import SyntheticSource, select, training_arrays
    from rehabgp.errors import ConfigError
    from rehabgp.evaluation import normalised_rmse, rmse, time_normalised_mean
    from rehabgp.models.gpr import GPRegressor
    from rehabgp.motion import fit_ideal_motion, ideal_robot_motion
    from rehabgp.schema import register
    from rehabgp.workflow import build_source, load_trained, train
    from rehabgp_experiments.imitation import demonstrations, fit_regressions, imitation_settings

    register("demo")
    with initialize_config_module("rehabgp_conf", version_base=None):
        cfg = compose("demo", overrides=["tracking.enabled=false", f"seed={seed}", "progress=false", *overrides])
    source = build_source(cfg.data)
    if not isinstance(source, SyntheticSource):
        raise ConfigError("imitation_gap needs the embedded synthetic data (data=synthetic): it reads the "
                          "demonstrations' generated phases")
    st = imitation_settings(cfg)
    gmm_args = dict(n_components=st["n_components"], init=st["init"], candidates=st["candidates"],
                    seed=int(st["seed"]))
    start = time.perf_counter()
    trained = load_trained(model_path) if model_path else train(cfg, source, progress=False)[0]
    seconds = time.perf_counter() - start
    model, human_space, robot_space = trained.model, trained.human_space, trained.robot_space
    phases = {s.human.metadata["source"]: s.phase for s in source.dataset.sequences}

    H, R, joint_gpr, own_gprs = fit_regressions(cfg, trained, source, joint=True, parts=True)
    H_all, R_all = training_arrays(select(source.sequences(), role=model.human_view, split="train"), human_space,
                                   robot_space)
    specs = model.part_specs
    # a part that already reads every human feature (body_parts=full_skeleton) has its regression in own_gprs
    all_gprs = {p: own_gprs[p] if np.array_equal(s["human"], np.arange(H.shape[1]))
                else GPRegressor(seed=seed).fit(H, R[:, s["robot"]]) for p, s in specs.items()}
    training_latents = model.latent(H)
    latent_gprs = {p: GPRegressor(seed=seed).fit(training_latents[p], R[:, s["robot"]]) for p, s in specs.items()}

    scores: dict[str, dict[str, float]] = {}

    def score(name: str, exercise: str, prediction: np.ndarray, truth: np.ndarray) -> None:
        scores.setdefault(name, {})[exercise] = round(float(normalised_rmse(prediction, truth)), 4)

    for ex in source.exercises:
        data = demonstrations(trained, source, ex)
        seqs, demos, robots, truth = data.sequences, data.human, data.robot, data.truth
        n = truth.shape[0]
        aligned = [retime_by_phase(d, phases[s.name], n) for d, s in zip(demos, seqs)]
        mean_human = time_normalised_mean(demos, n)
        aligned_mean = np.mean(aligned, axis=0)

        latent_args = dict(n_out=n, variance_samples=0, latent_uncertainty=st["latent_uncertainty"], **gmm_args)
        score("latent_gmr", ex, ideal_robot_motion(model, demos, alignment=st["alignment"], **latent_args).robot_mean,
              truth)
        score("latent_gmr_known_phase", ex,
              ideal_robot_motion(model, aligned, alignment="none", **latent_args).robot_mean, truth)
        score("mean_demo", ex, joint_gpr.predict(mean_human)[0], truth)
        score("mean_demo_known_phase", ex, joint_gpr.predict(aligned_mean)[0], truth)
        score("part_gpr_own", ex, model.robot_columns(
            {p: own_gprs[p].predict(mean_human[:, s["human"]])[0] for p, s in specs.items()}), truth)
        score("part_gpr_all", ex, model.robot_columns({p: all_gprs[p].predict(mean_human)[0] for p in specs}), truth)
        score("demo_robot_mean", ex, time_normalised_mean(robots, n), truth)
        score("robot_gmr", ex, fit_ideal_motion(robots, n_out=n, alignment=st["alignment"], **gmm_args).mean, truth)

    for per_exercise in scores.values():
        per_exercise["mean"] = round(float(np.mean(list(per_exercise.values()))), 4)

    def reconstruction(Hs: np.ndarray, Rs: np.ndarray) -> dict[str, dict[str, float]]:
        latents = model.latent(Hs)
        latent_robot = model.predict_robot(latents)[0]
        joint = joint_gpr.predict(Hs)[0]
        out = {}
        for p, s in specs.items():
            cols = s["robot"]
            per_part = {"latent_model": latent_robot[:, cols], "joint_gpr": joint[:, cols],
                        "part_gpr_own": own_gprs[p].predict(Hs[:, s["human"]])[0],
                        "latent_gpr": latent_gprs[p].predict(latents[p])[0]}
            out[p] = {name: round(rmse(pred, Rs[:, cols]), 2) for name, pred in per_part.items()}
        return out

    return {"seed": seed, "overrides": overrides, "model": model_path,
            ("load_s" if model_path else "train_s"): round(seconds, 1), "training_frames": int(H.shape[0]),
            "nrmse": scores,
            "reconstruction_deg": {"training_frames": reconstruction(H, R), "all_frames": reconstruction(H_all, R_all)}}


def main(argv: list[str] | None = None) -> int:
    """Command line: print (and with ``--json`` write) the document; a bad config exits 2 with one line."""
    parser = demo_config_parser(__doc__.split("\n\n")[0])
    parser.add_argument("--model", default=None, help="a model.pt trained on the embedded default at this seed")
    args = parser.parse_args(argv)
    return emit_json("imitation_gap", lambda: measure(args.seed, list(args.overrides), args.model), args.json)


if __name__ == "__main__":
    sys.exit(main())
