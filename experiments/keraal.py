"""The real-data experiment: KERAAL Kinect recordings paired with the Poppy programs (Table 1 layout).

Run from the project root on the shared sample (or on a KERAAL download)::

    python experiments/keraal.py data.root=../shared/data/keraal

**Data.** Every correct therapist (healthy participant) Kinect recording of each
exercise is paired with that exercise's Poppy exo program (CTK ``cacheTeteKine``, ELK
``etirementLaterauxKine``, RTK ``rotationTroncKine``), aligned by DTW between the
human retargeted to Poppy's motors and the program, on the pose those angles give
(forward kinematics), with the program mirrored where the participant mirrored the
robot (:mod:`rehabgp.data.keraal` documents what the sample holds and why).

**Protocol.** The shared sample has one recording per exercise, too few to hold whole
recordings out, so the experiment says plainly what each number is:

* *Table 1 (in-sample).* The shared back-constrained GP-LVM (the paper's three body
  parts) is trained on all the paired recordings (every ``data.stride``-th frame).
  For each exercise, the recordings are projected through the back constraint, GMM/GMR
  over (time, latent) gives the ideal latent trajectory and the GP its robot motion
  (:func:`rehabgp.motion.ideal.ideal_robot_motion`); its RMSE against the aligned
  program (time-normalised to the GMR's length, averaged over the recordings) is the
  first row. The retargeting baseline (the robot plugin's geometric retargeting, frame
  by frame, no learning) and direct GP regression (an exact GP from the human features
  to the robot angles, :class:`rehabgp.models.gpr.GPRegressor`, trained on the same
  frames) map each recording frame by frame, against the same aligned program. The
  learned rows are therefore *training* errors: they measure how well the model
  represents the paired demonstrations and how smooth the GMR motion is, not
  generalisation; only the retargeting row is out-of-sample by construction.
* *A reference model (``reference_model=M``).* A model file trained elsewhere, e.g. by
  ``rehabgp-train`` on the embedded default, maps each recording frame by frame through its
  own sensor space: how far a model of other subjects lands from the program (out of sample).
* *Held-out frames (blocked k-fold, ``holdout_folds``).* Each recording is cut into k
  contiguous blocks; block j of every recording is mapped frame by frame by a shared
  GP-LVM and a GP regression trained on the other blocks (all exercises), and the
  errors are pooled over the blocks. This is the honest generalisation figure the
  sample allows (a new portion of the motion, by the same participant).
  ``holdout_protocol=recordings`` holds out whole recordings instead: each exercise's
  correct recordings are dealt round the k folds in name order, and fold j's are mapped
  by models trained on every other recording (exercises with one recording train but
  are not scored; the shared sample has one per exercise, so it refuses there). The same
  errors are also given over the *tracked* frames alone (``keraal_holdout.tracked``):
  those where both arms' bones keep their lengths within the sensor's ``bone_tolerance``
  (20% unless it declares another or none) of the recording's median (the robot plugin's ``bone_reliability``; elsewhere the sensor mis-tracked an elbow or
  a wrist, and the frame's features are no pose the models have seen).

RMSE is in degrees over every frame and motor of the robot space (Poppy's 13 upper-body
motors); normalised RMSE divides it by the program's spread (mean over motors of each
motor's standard deviation). Results go to ``keraal_results.json`` in the run directory
and to MLflow.
"""
from __future__ import annotations

import logging
import time
from typing import Any

import numpy as np
from omegaconf import DictConfig

from rehabgp.data.datasets import PairedSequence, select, training_arrays
from rehabgp.errors import ConfigError, DataError
from rehabgp.evaluation import resample_to
from rehabgp_experiments.keraal_holdout import check_protocol, holdout, holdout_sequences, tracked_rule
from rehabgp_experiments.keraal_rows import (FRAMEWISE, METHODS, entry, fit_gpr, format_results, option, plain,
                                             retarget_angles, scores, with_mean)

__all__ = ["METHODS", "run", "evaluate", "holdout", "format_results", "main"]

log = logging.getLogger("rehabgp.keraal")


def _demos(source: Any, role: str, exercise: str) -> list[PairedSequence]:
    return [s for s in select(source.sequences(), role=role, exercise=exercise, label="correct", split="train")
            if s.robot is not None]


def _reference(reference: Any, trained: Any, recording: Any) -> np.ndarray:
    """A model trained elsewhere (e.g. on the embedded default) mapping a recording, on the table's motors."""
    motors = list(reference.robot_space.motors)
    missing = [m for m in trained.robot_space.motors if m not in motors]
    if missing:
        raise ConfigError(f"reference_model has no motors {missing} of the robot space")
    pred = reference.model.map_to_robot(reference.human_space.encode(recording))[0]
    return pred[:, [motors.index(m) for m in trained.robot_space.motors]]


def evaluate(cfg: DictConfig, trained: Any, source: Any, logger: Any = None, out_dir: Any = None,
             reference: Any = None) -> tuple[dict[str, Any], str]:
    """``({"keraal": {method: {exercise: {rmse_deg, nrmse}}}}, table)`` on the training recordings.

    See the module docstring: the learned rows are in-sample (training) errors.

    :param reference: a :class:`~rehabgp.workflow.TrainedModel` trained on other data (``reference_model=``),
        mapping each recording frame by frame: out-of-sample, like the retargeting.
    """
    from rehabgp.motion.ideal import ideal_robot_motion

    role = trained.model.human_view
    hs, rs = trained.human_space, trained.robot_space
    stride = int(option(cfg.get("data") if cfg is not None else None, "stride", 1) or 1)
    train_seqs = [s for s in select(source.sequences(), role=role, split="train") if s.robot is not None]
    H, R = training_arrays(train_seqs, hs, rs, stride=stride)
    gpr = fit_gpr(cfg, H, R)
    gmr = plain(option(cfg, "gmr", {}))
    if "candidates" in gmr:
        gmr["candidates"] = [int(c) for c in gmr["candidates"]]
    methods = [m for m in METHODS if m != "reference_model" or reference is not None]
    results: dict[str, dict[str, dict[str, float]]] = {m: {} for m in methods}
    exercises = []
    details: dict[str, Any] = {}
    for ex in source.exercises:
        demos = _demos(source, role, ex)
        if not demos:
            continue
        exercises.append(ex)
        feats = [hs.encode(s.human) for s in demos]
        truths = [rs.encode(s.robot) for s in demos]
        ideal = ideal_robot_motion(trained.model, feats, exercise=ex, role=role, seed=int(option(cfg, "seed", 0)),
                                   **gmr)
        n_out = ideal.robot_mean.shape[0]
        per: dict[str, list[tuple[float, float]]] = {m: [] for m in methods}
        for s, f, truth in zip(demos, feats, truths):
            if reference is not None:
                per["reference_model"].append(scores(_reference(reference, trained, s.human), truth))
            per["gplvm_gmr"].append(scores(ideal.robot_mean, resample_to(truth, n_out)))
            per["retargeting"].append(scores(retarget_angles(trained, s), truth))
            per["gpr"].append(scores(gpr.predict(f)[0], truth))
            for m, refine in FRAMEWISE.items():
                per[m].append(scores(trained.model.map_to_robot(f, role, refine=refine)[0], truth))
        for m in methods:
            results[m][ex] = entry(per[m])
        details[ex] = {"recordings": [s.name for s in demos], "frames": [int(f.shape[0]) for f in feats],
                       "gmr_components": {p: int(getattr(mo.gmm, "n_components_", 0)) for p, mo in ideal.motions.items()},
                       "alignment": [s.extra.get("alignment") for s in demos]}
    if not exercises:
        raise DataError(f"no correct {role} recordings paired with a robot program to evaluate")
    with_mean(results, exercises)
    table = format_results(results, exercises, "KERAAL: robot motion vs the Poppy program (in-sample: trained on "
                                                "these recordings; retargeting needs no training)")
    return {"keraal": results, "keraal_details": details, "exercises": exercises}, table


def run(cfg: DictConfig) -> dict[str, Any]:
    """Train on ``cfg.data``, evaluate, print the tables, write ``cfg.results``; returns the results."""
    from rehabgp.cli.app import launch_dir, output_dir
    from rehabgp.io import atomic_write_text, check_output, json_text
    from rehabgp.tracking import tracked_run
    from rehabgp.tracking.mlflow_run import flatten_metrics
    from rehabgp.paths import input_file
    from rehabgp.workflow import build_source, load_trained, resolve_output, train

    start = time.perf_counter()
    overwrite = bool(cfg.overwrite)
    results_path = resolve_output(cfg, cfg.results)
    check_output(results_path, overwrite)
    model_path = resolve_output(cfg, "model.pt") if cfg.save_model else None
    if model_path is not None:
        check_output(model_path, overwrite)
    folds = int(cfg.holdout_folds or 0)
    reference_path = (input_file(cfg, "reference_model", "model file", "written by rehabgp-train")
                      if cfg.reference_model else None)
    protocol = check_protocol(str(cfg.holdout_protocol))  # also where the hold-out is off: a typo is said
    source = build_source(cfg.data)
    if folds:  # what the data cannot do is refused before any run is opened or any training
        holdout_sequences(source, str(cfg.human_role), folds, protocol)
    with tracked_run(cfg, run_name="keraal", base_dir=launch_dir(cfg), output_dir=output_dir(cfg)) as logger:
        reference = None if reference_path is None else load_trained(reference_path)
        trained, train_metrics, source = train(cfg, source=source)
        if model_path is not None:
            trained.save(model_path, overwrite=overwrite)
        part, table = evaluate(cfg, trained, source, logger=logger, reference=reference)
        out: dict[str, Any] = {"train": train_metrics, **part}
        print(table)
        if folds:
            held = holdout(cfg, source, folds, protocol=protocol)
            out["keraal_holdout"] = held
            what = "contiguous blocks of every recording" if protocol == "blocks" else \
                "whole recordings, each exercise's dealt round the folds"
            print()
            print(format_results(held["results"], held["exercises"], f"KERAAL: held-out frames ({folds}-fold, {what})"))
            share = ", ".join(f"{ex} {f:.0%}" for ex, f in held["tracked"]["fraction"].items())
            print()
            print(format_results(held["tracked"]["results"], held["exercises"],
                                 f"KERAAL: the same, over the frames whose arms are tracked ({share} of them: "
                                 f"{tracked_rule(trained.human_space)})"))
        out["seconds"] = time.perf_counter() - start
        atomic_write_text(results_path, json_text(out, default=_jsonable), overwrite=overwrite)
        logger.metrics({f"train.{k}": v for k, v in train_metrics.items()})
        held_metrics = {"keraal_holdout": out["keraal_holdout"]["results"],
                        "keraal_holdout_tracked": out["keraal_holdout"]["tracked"]["results"]} if folds else {}
        logger.metrics(flatten_metrics({"keraal": out["keraal"], **held_metrics}))
        logger.metrics({"seconds": out["seconds"]})
        logger.artifact(results_path)
    print(f"results written to {results_path} ({out['seconds']:.0f} s)")
    return out


def _jsonable(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    return str(value)


def main() -> None:
    from rehabgp.cli.app import hydra_command

    hydra_command("keraal", run)()  # named as called: rehabgp-keraal, or keraal.py


if __name__ == "__main__":
    main()
