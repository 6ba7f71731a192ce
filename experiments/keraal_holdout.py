"""The KERAAL experiment's hold-out protocols: frames of every recording never seen in training, in contiguous
blocks (``holdout_protocol=blocks``) or as whole recordings (``recordings``), mapped frame by frame by the shared
GP-LVM and GP regression trained on the rest (see :mod:`rehabgp_experiments.keraal`)."""
from __future__ import annotations

from typing import Any

import numpy as np
from omegaconf import DictConfig

from rehabgp.data.datasets import PairedSequence, select, training_arrays
from rehabgp.errors import ConfigError, DataError
from rehabgp_experiments.keraal_rows import FRAMEWISE, entry, fit_gpr, option, retarget_angles, scores, with_mean

__all__ = ["holdout", "holdout_sequences", "check_protocol", "tracked_rule"]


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


def tracked_rule(space: Any) -> str:
    """What the tracked frames are, for the table's title (the sensor's declared bone tolerance)."""
    from rehabgp_plugins.poppy_humanoid.retarget import BONE_TOLERANCE

    tolerance = getattr(space, "bone_tolerance", BONE_TOLERANCE)
    if tolerance is None:
        return "every frame: the sensor declares no bone-length check"
    return f"bone lengths within {tolerance:.0%} of the recording's"


def check_protocol(protocol: str) -> str:
    """``protocol``, refused in one line unless it is a hold-out protocol this experiment knows."""
    if protocol not in ("blocks", "recordings"):
        raise ConfigError(f"holdout_protocol must be 'blocks' or 'recordings', got {protocol!r}")
    return protocol


def holdout_sequences(source: Any, role: str, folds: int, protocol: str
                       ) -> tuple[list[PairedSequence], list[PairedSequence]]:
    """``(every paired recording, those scored)`` for a hold-out protocol; refuses what the data cannot do."""
    check_protocol(protocol)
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
    role = str(option(cfg, "human_role", "therapist"))
    everything, seqs = holdout_sequences(source, role, folds, protocol)
    methods = (*FRAMEWISE, "gpr", "retargeting")
    preds = {m: {s.name: np.zeros((s.human.n_frames, 0)) for s in seqs} for m in (*FRAMEWISE, "gpr")}
    stride = int(option(cfg.get("data"), "stride", 1) or 1)
    trained = None
    for fold in range(folds):
        held = _held_out(seqs, fold, folds, protocol)
        if not held:
            continue
        part = _Blocks(everything, held)
        trained, _, _ = train(cfg, source=part, progress=False)
        H, R = training_arrays(part.sequences(), trained.human_space, trained.robot_space, stride=stride)
        gpr = fit_gpr(cfg, H, R)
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
            pred = {**{m: p[s.name] for m, p in preds.items()}, "retargeting": retarget_angles(trained, s)}
            ok = _tracked(trained.human_space, s.human)
            kept, total = kept + (len(truth) if ok is None else int(ok.sum())), total + len(truth)
            for m in methods:
                per[m].append(scores(pred[m], truth))
                if ok is None:
                    per_tracked[m].append(per[m][-1])
                elif ok.sum() >= 2:
                    per_tracked[m].append(scores(pred[m][ok], truth[ok]))
        fractions[ex] = kept / total
        for m in methods:
            results[m][ex] = entry(per[m])
            if per_tracked[m]:
                tracked[m][ex] = entry(per_tracked[m])
    with_mean(results, exercises)
    with_mean(tracked, exercises)
    return {"results": results, "exercises": exercises, "folds": folds, "protocol": protocol,
            "tracked": {"results": tracked, "fraction": fractions}}
