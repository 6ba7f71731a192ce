"""Robot imitation: the paper's Table 1 with baselines, on the embedded default.

For each exercise the therapist's correct training demonstrations are projected into
every body part's latent space; a GMM over (normalised time, latent point) and GMR give
the ideal latent trajectory, projected to the robot through the latent-to-robot GP
(:func:`rehabgp.motion.ideal.ideal_robot_motion`). It is compared with the ideal robot
demonstration of the exercise (time-normalised to the same number of frames): RMSE over
all motors in degrees, and normalised RMSE (RMSE divided by the mean over motors of the
ground truth's standard deviation over time).

Baselines, on the same data and demonstrations:

- ``no_latent``: frame-wise GP regression human -> robot, then GMM/GMR over time in the
  robot space;
- ``mean_demo``: the time-normalised mean of the demonstrations' human features, mapped
  frame-wise by the same GP regression;
- ``linear_latent``: per body part a linear shared latent space of the same dimension
  (PCA of the standardised human and robot features together, least-squares maps
  human -> latent and latent -> robot), with the same GMM/GMR;
- ``mean_demo_parts`` (not run by default): ``mean_demo`` with one GP regression per body
  part, each reading the human features its part's latent space reads (every feature with
  the default ``body_parts=full_skeleton``, the part's own joints with ``body_parts=paper``),
  which separates what the partition costs from what the latent space costs.

A reference row, not a method: ``demo_robot_mean``, the time-normalised mean of the robot
angles recorded with the demonstrations themselves (where the data pair them), which no
mapping from the human demonstrations can use: what time normalisation and averaging alone
cost against the ideal demonstration. Per exercise, ``robot_<exercise>.png`` draws the
generated motion (with its 2-sigma band) over the ground truth, motor by motor, with the
baselines dashed.

Run alone: ``python experiments/imitation.py`` (a Hydra app over ``conf/imitation.yaml``).
"""
from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from omegaconf import DictConfig

from rehabgp.data.datasets import select, training_arrays
from rehabgp.errors import ConfigError
from rehabgp.evaluation import format_table, normalised_rmse, rmse, time_normalised_mean
from rehabgp.models.gpr import GPRegressor
from rehabgp.motion import fit_ideal_motion, ideal_robot_motion
from rehabgp.workflow import TrainedModel, imitation_settings
from rehabgp_experiments.imitation_figures import latent_figures, motion_figures, replay_gif

__all__ = ["evaluate", "run", "main", "imitation_settings", "LinearSharedLatent", "Demonstrations", "demonstrations",
           "fit_regressions"]

log = logging.getLogger("rehabgp.imitation")

#: the baselines ``imitation.baselines`` may name (see the module docstring)
BASELINES = ("no_latent", "mean_demo", "linear_latent", "mean_demo_parts")


@dataclass
class Demonstrations:
    """One exercise's correct training demonstrations and its ground truth, encoded.

    :param sequences: the selected sequences (role of the model's human view, label ``correct``, split ``train``).
    :param human: their human features ``[(T_i, D_h)]``.
    :param robot: the robot angles recorded with them (``None`` where the data do not pair them).
    :param truth: ``(T, M)`` the ideal robot demonstration of the exercise, in degrees.
    """

    sequences: list[Any]
    human: list[np.ndarray]
    robot: list[np.ndarray] | None
    truth: np.ndarray


def demonstrations(trained: TrainedModel, source: Any, exercise: str) -> Demonstrations:
    """The demonstrations Table 1 learns an exercise's ideal motion from, and its ground truth."""
    seqs = select(source.sequences(), role=trained.model.human_view, exercise=exercise, label="correct",
                  split="train")
    robots = ([trained.robot_space.encode(s.robot) for s in seqs]
              if seqs and all(s.robot is not None for s in seqs) else None)
    return Demonstrations(seqs, [trained.human_space.encode(s.human) for s in seqs], robots,
                          trained.robot_space.encode(source.ideal_robot(exercise)))


def fit_regressions(cfg: DictConfig, trained: TrainedModel, source: Any, joint: bool = True, parts: bool = False
                    ) -> tuple[np.ndarray, np.ndarray, GPRegressor | None, dict[str, GPRegressor]]:
    """The baselines' frame-wise GP regressions human -> robot, on the model's training frames.

    :param joint: fit one regression from every human feature to every motor (``no_latent``, ``mean_demo``).
    :param parts: fit one per body part, from the part's human features to its motors (``mean_demo_parts``).
    :return: ``(H, R, joint regression or None, {part: regression})``, ``H`` and ``R`` the training rows
        (every ``data.stride``-th frame of the training sequences).
    """
    model = trained.model
    train_seqs = select(source.sequences(), role=model.human_view, split="train")
    stride = int(cfg.data.get("stride", 1) or 1)
    H, R = training_arrays(train_seqs, trained.human_space, trained.robot_space, stride=stride)
    seed = int(cfg.seed)
    gpr = GPRegressor(seed=seed).fit(H, R) if joint else None
    part_gprs = ({part: GPRegressor(seed=seed).fit(H[:, spec["human"]], R[:, spec["robot"]])
                  for part, spec in model.part_specs.items()} if parts else {})
    return H, R, gpr, part_gprs


class LinearSharedLatent:
    """A linear shared latent space: PCA of standardised [human, robot], least-squares maps.

    :param latent_dim: latent dimension.
    :param ridge: ridge factor of the least-squares maps.
    """

    def __init__(self, latent_dim: int = 2, ridge: float = 1e-3):
        self.latent_dim, self.ridge = int(latent_dim), float(ridge)

    @staticmethod
    def _lstsq(A: np.ndarray, B: np.ndarray, ridge: float) -> np.ndarray:
        A1 = np.c_[A, np.ones(len(A))]
        G = A1.T @ A1
        return np.linalg.solve(G + ridge * np.trace(G) / len(G) * np.eye(len(G)), A1.T @ B)

    def fit(self, H: np.ndarray, R: np.ndarray) -> "LinearSharedLatent":
        self.hm, self.hs = H.mean(0), np.where(H.std(0) > 1e-8, H.std(0), 1.0)
        self.rm, self.rs = R.mean(0), np.where(R.std(0) > 1e-8, R.std(0), 1.0)
        Hs, Rs = (H - self.hm) / self.hs, (R - self.rm) / self.rs
        joint = np.c_[Hs / np.sqrt(H.shape[1]), Rs / np.sqrt(R.shape[1])]
        U, S, _ = np.linalg.svd(joint - joint.mean(0), full_matrices=False)
        X = U[:, :self.latent_dim] * S[:self.latent_dim]
        self.to_latent = self._lstsq(Hs, X, self.ridge)
        self.to_robot = self._lstsq(X, Rs, self.ridge)
        return self

    def latent(self, H: np.ndarray) -> np.ndarray:
        return np.c_[(H - self.hm) / self.hs, np.ones(len(H))] @ self.to_latent

    def robot(self, X: np.ndarray) -> np.ndarray:
        return (np.c_[X, np.ones(len(X))] @ self.to_robot) * self.rs + self.rm


def _scores(pred: np.ndarray, truth: np.ndarray) -> dict[str, float]:
    return {"rmse_deg": rmse(pred, truth), "nrmse": normalised_rmse(pred, truth)}


def _summary(per_exercise: dict[str, dict[str, float]]) -> dict[str, Any]:
    """The means over exercises beside the per-exercise scores (a baseline's or a reference's entry)."""
    return {"imitation_rmse_deg": float(np.mean([s["rmse_deg"] for s in per_exercise.values()])),
            "imitation_nrmse": float(np.mean([s["nrmse"] for s in per_exercise.values()])),
            "per_exercise": per_exercise}


def evaluate(cfg: DictConfig, trained: TrainedModel, source: Any, logger: Any = None, out_dir: Any = None
             ) -> tuple[dict[str, Any], str]:
    """Table 1 and its baselines: ``({"imitation": ..., "baselines": ...}, table text)``."""
    st = imitation_settings(cfg)
    model = trained.model
    out_dir = Path(out_dir) if out_dir is not None else None
    exercises = list(source.exercises)
    data = {ex: demonstrations(trained, source, ex) for ex in exercises}
    demos = {ex: d.human for ex, d in data.items()}
    truths = {ex: d.truth for ex, d in data.items()}
    demo_robots = {ex: d.robot for ex, d in data.items() if d.robot is not None}
    gmm_args = dict(n_components=st["n_components"], init=st["init"], alignment=st["alignment"],
                    candidates=st["candidates"], seed=int(st["seed"]))
    ideals, results = {}, {}
    for ex in exercises:
        ideals[ex] = ideal_robot_motion(model, demos[ex], n_out=truths[ex].shape[0], exercise=ex,
                                        latent_uncertainty=st["latent_uncertainty"], **gmm_args)
        results[ex] = _scores(ideals[ex].robot_mean, truths[ex])
    results["mean"] = {k: float(np.mean([results[ex][k] for ex in exercises])) for k in ("rmse_deg", "nrmse")}

    references: dict[str, dict[str, Any]] = {}
    if demo_robots and set(demo_robots) == set(exercises):
        scores = {ex: _scores(time_normalised_mean(demo_robots[ex], truths[ex].shape[0]), truths[ex])
                  for ex in exercises}
        references["demo_robot_mean"] = _summary(scores)

    baselines: dict[str, dict[str, Any]] = {}
    predictions: dict[str, dict[str, np.ndarray]] = {}
    wanted = list(st["baselines"] or [])
    unknown = sorted(set(wanted) - set(BASELINES))
    if unknown:
        raise ConfigError(f"imitation.baselines: unknown baseline(s) {unknown}; choose from {list(BASELINES)}")
    if wanted:
        joint = bool({"no_latent", "mean_demo"} & set(wanted))
        H, R, gpr, part_gprs = fit_regressions(cfg, trained, source, joint=joint, parts="mean_demo_parts" in wanted)
        predictions = {b: {} for b in wanted}
        linear = {}
        if "linear_latent" in wanted:
            for part, spec in model.part_specs.items():
                q = model.parts[part].latent_dim
                linear[part] = LinearSharedLatent(q).fit(H[:, spec["human"]], R[:, spec["robot"]])
        for ex in exercises:
            n = truths[ex].shape[0]
            if "no_latent" in wanted:
                robot_demos = [gpr.predict(d)[0] for d in demos[ex]]
                predictions["no_latent"][ex] = fit_ideal_motion(robot_demos, n_out=n, **gmm_args).mean
            if {"mean_demo", "mean_demo_parts"} & set(wanted):
                mean_human = time_normalised_mean(demos[ex], n)
            if "mean_demo" in wanted:
                predictions["mean_demo"][ex] = gpr.predict(mean_human)[0]
            if "mean_demo_parts" in wanted:
                predictions["mean_demo_parts"][ex] = model.robot_columns(
                    {part: part_gprs[part].predict(mean_human[:, spec["human"]])[0]
                     for part, spec in model.part_specs.items()})
            if "linear_latent" in wanted:
                robot = {}
                for part, spec in model.part_specs.items():
                    lat = [linear[part].latent(d[:, spec["human"]]) for d in demos[ex]]
                    robot[part] = linear[part].robot(fit_ideal_motion(lat, n_out=n, **gmm_args).mean)
                predictions["linear_latent"][ex] = model.robot_columns(robot)
        for name, per_exercise in predictions.items():
            baselines[name] = _summary({ex: _scores(per_exercise[ex], truths[ex]) for ex in exercises})

    header = [""] + [f"Exercise {i + 1} ({ex})" for i, ex in enumerate(exercises)] + ["Mean"]
    rows = [["RMSE (deg)"] + [results[ex]["rmse_deg"] for ex in exercises] + [results["mean"]["rmse_deg"]],
            ["Normalised RMSE"] + [results[ex]["nrmse"] for ex in exercises] + [results["mean"]["nrmse"]]]
    for name, b in [*baselines.items(), *((f"reference {k}", v) for k, v in references.items())]:
        rows.append([f"{name}: RMSE (deg)"] + [b["per_exercise"][ex]["rmse_deg"] for ex in exercises]
                    + [b["imitation_rmse_deg"]])
        rows.append([f"{name}: normalised RMSE"] + [b["per_exercise"][ex]["nrmse"] for ex in exercises]
                    + [b["imitation_nrmse"]])
    table = format_table(header, rows, title="Table 1: robot imitation (shared GP-LVM + GMR; baselines below)")

    if out_dir is not None and st["figures"]:
        latent_figures(trained, ideals, out_dir, logger)
        motion_figures(trained, ideals, truths, predictions, out_dir, logger)
        for ex in exercises:
            from rehabgp.data.move import save_move
            from rehabgp.robots.safety import make_safe

            path = out_dir / f"ideal_{ex}.json"
            fps = source.ideal_robot(ex).fps  # the file a robot plays keeps to its limits; the table scores the raw
            angles, safety = make_safe(ideals[ex].robot_mean, trained.robot_space.motors, trained.robot_space.spec,
                                       fps)
            if safety.violations:
                log.info("ideal_%s.json: %s", ex, safety.line())
            logger and logger.metrics(safety.metrics(prefix=f"ideal_{ex}.safety."))
            save_move(angles, trained.robot_space.motors, path, fps=fps, overwrite=True)
            logger and logger.artifact(path, "ideal_motions")
            if st["replay"]:
                replay_gif(trained, angles, out_dir / f"ideal_{ex}.gif", logger)  # what the robot plays
    output: dict[str, Any] = {"imitation": results, "baselines": baselines, "_ideals": ideals,
                              "gmr_components": {ex: {part: int(motion.gmm.n_components_)
                                                      for part, motion in ideals[ex].motions.items()}
                                                 for ex in exercises}}
    if references:
        output["references"] = references
    return output, table


def run(cfg: DictConfig) -> dict[str, Any]:
    """Train on ``cfg.data`` and print Table 1 (the standalone experiment)."""
    from rehabgp.cli.demo import run as demo_run

    return demo_run(cfg)


def main() -> None:
    from rehabgp.cli.app import hydra_command

    hydra_command("imitation", run)()


if __name__ == "__main__":
    main()
