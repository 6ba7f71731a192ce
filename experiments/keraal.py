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

import json
import logging
import time
from typing import Any

import numpy as np
from omegaconf import DictConfig

from rehabgp.data.datasets import PairedSequence, select, training_arrays
from rehabgp.errors import ConfigError, DataError
from rehabgp.evaluation import format_table, normalised_rmse, resample_to, rmse

__all__ = ["METHODS", "run", "evaluate", "holdout", "format_results", "main"]

log = logging.getLogger("rehabgp.keraal")

#: table rows: result key -> label
METHODS = {
    "gplvm_gmr": "shared GP-LVM + GMR",
    "retargeting": "retargeting baseline",
    "gpr": "direct GP regression",
    "gplvm_framewise": "shared GP-LVM (frame-wise)",
    "gplvm_refined": "shared GP-LVM (latent refined on the human GP)",
    "reference_model": "reference_model= (frame-wise)",
}
#: the frame-wise GP-LVM rows: result key -> the mapping's ``refine`` (the back constraint's latent points, or
#: each frame's refined from there on the human GP: :func:`rehabgp.models.refine.refine_latent`'s defaults)
FRAMEWISE = {"gplvm_framewise": None, "gplvm_refined": True}


def _get(cfg: Any, key: str, default: Any = None) -> Any:
    value = cfg.get(key, default) if cfg is not None else default
    return default if value is None else value


def _plain(node: Any) -> dict[str, Any]:
    from rehabgp.workflow import container

    return dict(container(node) or {})


def _demos(source: Any, role: str, exercise: str) -> list[PairedSequence]:
    return [s for s in select(source.sequences(), role=role, exercise=exercise, label="correct", split="train")
            if s.robot is not None]


def _retarget(trained: Any, sequence: PairedSequence) -> np.ndarray:
    """The retargeting baseline's angles on the robot space's motors."""
    spec = trained.robot_space.spec
    if spec.retarget is None:
        raise ConfigError(f"robot {spec.name!r} has no geometric retargeting (the baseline)")
    from rehabgp.data.pairing import _takes_space

    space = trained.human_space
    angles = np.asarray(spec.retarget(sequence.human, space=space) if _takes_space(spec.retarget)
                        else spec.retarget(sequence.human), dtype=np.float64)
    names = list(spec.motor_names)
    return angles[:, [names.index(m) for m in trained.robot_space.motors]]


def _fit_gpr(cfg: Any, H: np.ndarray, R: np.ndarray) -> Any:
    from rehabgp.models.gpr import GPRegressor

    opts = _plain(_get(cfg, "gpr", {}))
    return GPRegressor(seed=int(_get(cfg, "seed", 0)), **opts).fit(H, R)


def _scores(pred: np.ndarray, truth: np.ndarray) -> tuple[float, float]:
    return rmse(pred, truth), normalised_rmse(pred, truth)


def _entry(values: list[tuple[float, float]]) -> dict[str, float]:
    return {"rmse_deg": float(np.mean([v[0] for v in values])), "nrmse": float(np.mean([v[1] for v in values]))}


def _with_mean(results: dict[str, dict[str, dict[str, float]]], exercises: list[str]) -> None:
    for method, per_ex in results.items():
        done = [per_ex[e] for e in exercises if e in per_ex]
        if done:
            per_ex["mean"] = {k: float(np.mean([d[k] for d in done])) for k in ("rmse_deg", "nrmse")}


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
    stride = int(_get(cfg.get("data") if cfg is not None else None, "stride", 1) or 1)
    train_seqs = [s for s in select(source.sequences(), role=role, split="train") if s.robot is not None]
    H, R = training_arrays(train_seqs, hs, rs, stride=stride)
    gpr = _fit_gpr(cfg, H, R)
    gmr = _plain(_get(cfg, "gmr", {}))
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
        ideal = ideal_robot_motion(trained.model, feats, exercise=ex, role=role, seed=int(_get(cfg, "seed", 0)),
                                   **gmr)
        n_out = ideal.robot_mean.shape[0]
        per: dict[str, list[tuple[float, float]]] = {m: [] for m in methods}
        for s, f, truth in zip(demos, feats, truths):
            if reference is not None:
                per["reference_model"].append(_scores(_reference(reference, trained, s.human), truth))
            per["gplvm_gmr"].append(_scores(ideal.robot_mean, resample_to(truth, n_out)))
            per["retargeting"].append(_scores(_retarget(trained, s), truth))
            per["gpr"].append(_scores(gpr.predict(f)[0], truth))
            for m, refine in FRAMEWISE.items():
                per[m].append(_scores(trained.model.map_to_robot(f, role, refine=refine)[0], truth))
        for m in methods:
            results[m][ex] = _entry(per[m])
        details[ex] = {"recordings": [s.name for s in demos], "frames": [int(f.shape[0]) for f in feats],
                       "gmr_components": {p: int(getattr(mo.gmm, "n_components_", 0)) for p, mo in ideal.motions.items()},
                       "alignment": [s.extra.get("alignment") for s in demos]}
    if not exercises:
        raise DataError(f"no correct {role} recordings paired with a robot program to evaluate")
    _with_mean(results, exercises)
    table = format_results(results, exercises, "KERAAL: robot motion vs the Poppy program (in-sample: trained on "
                                                "these recordings; retargeting needs no training)")
    return {"keraal": results, "keraal_details": details, "exercises": exercises}, table


class _Blocks:
    """A paired source holding the frames of every sequence outside its held-out range ``{name: (lo, hi)}``."""

    def __init__(self, sequences: list[PairedSequence], held: dict[str, tuple[int, int]]):
        self._seqs: list[PairedSequence] = []
        for s in sequences:
            lo, hi = held.get(s.name, (0, 0))
            for a, b in ((0, lo), (hi, s.human.n_frames)):
                if b - a >= 2:
                    self._seqs.append(PairedSequence(s.exercise, s.role, s.label, s.subject, s.human.slice(a, b),
                                                     s.robot.slice(a, b), split=s.split, name=f"{s.name}[{a}:{b}]"))
        self.exercises = list(dict.fromkeys(s.exercise for s in sequences))

    def sequences(self) -> list[PairedSequence]:
        return list(self._seqs)

    def ideal_robot(self, exercise: str) -> Any:  # pragma: no cover - not used by training
        raise DataError("a hold-out fold has no ideal robot motion")


def _block(n: int, fold: int, folds: int) -> tuple[int, int]:
    edges = np.linspace(0, n, folds + 1).round().astype(int)
    return int(edges[fold]), int(edges[fold + 1])


def _held_out(seqs: list[PairedSequence], fold: int, folds: int, protocol: str) -> dict[str, tuple[int, int]]:
    """Fold ``fold``'s held-out frames ``{name: (lo, hi)}``: a block of every recording (``blocks``), or whole
    recordings, each exercise's dealt round the folds in name order (``recordings``)."""
    if protocol == "blocks":
        return {s.name: _block(s.human.n_frames, fold, folds) for s in seqs}
    chosen = {name for ex in dict.fromkeys(s.exercise for s in seqs)
              for i, name in enumerate(sorted(s.name for s in seqs if s.exercise == ex)) if i % folds == fold}
    return {s.name: (0, s.human.n_frames) for s in seqs if s.name in chosen}


def _tracked(space: Any, recording: Any) -> np.ndarray | None:
    """``(T,)`` booleans: frames whose arms keep their bone lengths (``None``: no such check for this robot)."""
    try:
        from rehabgp_plugins.poppy_humanoid.retarget import BONE_TOLERANCE, bone_reliability
    except ImportError:  # pragma: no cover - the Poppy plugin ships with the project
        return None
    arm = [f"{j}_{side}" for side in ("left", "right") for j in ("shoulder", "elbow", "wrist")]
    roles = {k: v for k, v in (getattr(space, "joint_roles", None) or {}).items() if k in arm}
    if len(roles) < len(arm):
        return None
    P = space.role_positions(recording, roles)
    tolerance = getattr(space, "bone_tolerance", BONE_TOLERANCE)
    return bone_reliability(P, "left", tolerance) & bone_reliability(P, "right", tolerance)


def _tracked_rule(space: Any) -> str:
    """What the tracked frames are, for the table's title (the sensor's declared bone tolerance)."""
    from rehabgp_plugins.poppy_humanoid.retarget import BONE_TOLERANCE

    tolerance = getattr(space, "bone_tolerance", BONE_TOLERANCE)
    if tolerance is None:
        return "every frame: the sensor declares no bone-length check"
    return f"bone lengths within {tolerance:.0%} of the recording's"


def _check_protocol(protocol: str) -> str:
    """``protocol``, refused in one line unless it is a hold-out protocol this experiment knows."""
    if protocol not in ("blocks", "recordings"):
        raise ConfigError(f"holdout_protocol must be 'blocks' or 'recordings', got {protocol!r}")
    return protocol


def _holdout_sequences(source: Any, role: str, folds: int, protocol: str
                       ) -> tuple[list[PairedSequence], list[PairedSequence]]:
    """``(every paired recording, those scored)`` for a hold-out protocol; refuses what the data cannot do."""
    _check_protocol(protocol)
    everything = [s for s in select(source.sequences(), role=role, split="train", label="correct")
                  if s.robot is not None]
    if protocol == "blocks":
        if any(s.human.n_frames < 2 * folds for s in everything):
            raise DataError(f"recordings too short for {folds} hold-out blocks")
        return everything, everything
    counts = {ex: sum(s.exercise == ex for s in everything) for ex in dict.fromkeys(s.exercise for s in everything)}
    scored = [s for s in everything if counts[s.exercise] >= 2]
    if not scored:
        raise DataError(f"holdout_protocol=recordings needs two correct {role} recordings of an exercise; the data "
                        f"have {', '.join(f'{n} of {ex}' for ex, n in counts.items()) or 'none'}")
    return everything, scored


def holdout(cfg: DictConfig, source: Any, folds: int, trained_space: Any = None,
            protocol: str = "blocks") -> dict[str, Any]:
    """k-fold errors of the frame-wise mappings on held-out blocks or recordings (see the module docstring)."""
    from rehabgp.workflow import train

    if folds < 2:
        raise ConfigError(f"holdout_folds must be 0 (off) or at least 2, got {folds}")
    role = str(_get(cfg, "human_role", "therapist"))
    everything, seqs = _holdout_sequences(source, role, folds, protocol)
    methods = (*FRAMEWISE, "gpr", "retargeting")
    preds = {m: {s.name: np.zeros((s.human.n_frames, 0)) for s in seqs} for m in (*FRAMEWISE, "gpr")}
    stride = int(_get(cfg.get("data"), "stride", 1) or 1)
    trained = None
    for fold in range(folds):
        held = _held_out(seqs, fold, folds, protocol)
        if not held:
            continue
        part = _Blocks(everything, held)
        trained, _, _ = train(cfg, source=part, progress=False)
        H, R = training_arrays(part.sequences(), trained.human_space, trained.robot_space, stride=stride)
        gpr = _fit_gpr(cfg, H, R)
        for s in (s for s in seqs if s.name in held):
            lo, hi = held[s.name]
            f = trained.human_space.encode(s.human)[lo:hi]
            mapped = {m: trained.model.map_to_robot(f, role, refine=refine)[0] for m, refine in FRAMEWISE.items()}
            for m, pred in (*mapped.items(), ("gpr", gpr.predict(f)[0])):
                if preds[m][s.name].shape[1] == 0:
                    preds[m][s.name] = np.zeros((s.human.n_frames, pred.shape[1]))
                preds[m][s.name][lo:hi] = pred
    results: dict[str, dict[str, dict[str, float]]] = {m: {} for m in methods}
    tracked: dict[str, dict[str, dict[str, float]]] = {m: {} for m in methods}
    fractions: dict[str, float] = {}
    exercises = [ex for ex in source.exercises if any(s.exercise == ex for s in seqs)]
    for ex in exercises:
        per: dict[str, list[tuple[float, float]]] = {m: [] for m in methods}
        per_tracked: dict[str, list[tuple[float, float]]] = {m: [] for m in methods}
        kept = total = 0
        for s in (s for s in seqs if s.exercise == ex):
            truth = trained.robot_space.encode(s.robot)
            pred = {**{m: p[s.name] for m, p in preds.items()}, "retargeting": _retarget(trained, s)}
            ok = _tracked(trained.human_space, s.human)
            kept, total = kept + (len(truth) if ok is None else int(ok.sum())), total + len(truth)
            for m in methods:
                per[m].append(_scores(pred[m], truth))
                if ok is None:
                    per_tracked[m].append(per[m][-1])
                elif ok.sum() >= 2:
                    per_tracked[m].append(_scores(pred[m][ok], truth[ok]))
        fractions[ex] = kept / total
        for m in methods:
            results[m][ex] = _entry(per[m])
            if per_tracked[m]:
                tracked[m][ex] = _entry(per_tracked[m])
    _with_mean(results, exercises)
    _with_mean(tracked, exercises)
    return {"results": results, "exercises": exercises, "folds": folds, "protocol": protocol,
            "tracked": {"results": tracked, "fraction": fractions}}


def format_results(results: dict[str, dict[str, dict[str, float]]], exercises: list[str], title: str) -> str:
    """Table 1 layout: one row per method; RMSE (degrees) then normalised RMSE per exercise and their mean."""
    cols = list(exercises) + ["mean"]
    header = ["method"] + [f"{c} RMSE" for c in cols] + [f"{c} nRMSE" for c in cols]
    rows = []
    for method, per_ex in results.items():
        if not per_ex:
            continue
        label = METHODS.get(method, method)
        rows.append([label] + [per_ex[c]["rmse_deg"] if c in per_ex else "-" for c in cols]
                    + [per_ex[c]["nrmse"] if c in per_ex else "-" for c in cols])
    return format_table(header, rows, title=f"{title}\nRMSE in degrees over Poppy's motors; nRMSE = RMSE / the "
                                            f"program's spread")


def run(cfg: DictConfig) -> dict[str, Any]:
    """Train on ``cfg.data``, evaluate, print the tables, write ``cfg.results``; returns the results."""
    from rehabgp.cli.app import launch_dir, output_dir
    from rehabgp.io import atomic_write_text, check_output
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
    protocol = _check_protocol(str(cfg.holdout_protocol))  # also where the hold-out is off: a typo is said
    source = build_source(cfg.data)
    if folds:  # what the data cannot do is refused before any run is opened or any training
        _holdout_sequences(source, str(cfg.human_role), folds, protocol)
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
                                 f"{_tracked_rule(trained.human_space)})"))
        out["seconds"] = time.perf_counter() - start
        atomic_write_text(results_path, json.dumps(out, indent=2, default=_jsonable), overwrite=overwrite)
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

    hydra_command("keraal", run, prog="keraal")()


if __name__ == "__main__":
    main()
