"""Therapist -> patient transfer: the paper's Table 2 and its specificity check (section 4.2).

For every exercise:

1. the therapist's correct training demonstrations give the ideal latent trajectory ``X*``
   of each body part (GMM/GMR, :func:`rehabgp.adaptation.fit_ideal`);
2. the patient's correct sequences and the sequences of the exercise's error (CTK and RTK
   "arms not raised", ELK "arm not tilted"; the first error kind the source has, or
   ``transfer.errors.<exercise>``) are projected into the latent spaces through the
   therapist's back constraint ("before update");
3. the configured strategy (``cfg.adaptation``, default the paper's) fits the patient's own
   back constraint ``W_P`` on the error sequences against ``X*`` at their own length
   (time normalisation; ``transfer.alignment: dtw`` to warp it) and they are projected
   again through it ("after update");
4. ten joint samples of each robot sequence are drawn from the latent-to-robot GP
   (:meth:`~rehabgp.models.body_parts.BodyPartModel.sample_robot`) and their RMSE (degrees,
   over all frames and motors) against the ground truth, the ideal robot demonstration of
   the exercise time-normalised to the sequence's length, is reported as mean and standard
   deviation over the samples (pooled over sequences when there are several).

As in the paper, a strategy is fitted on the patient's sequences it is evaluated on (one
error repetition per exercise in the embedded default).

Specificity: exercise 3's (RTK) other error kind, "arms not outstretched enough", evaluated
with the model updated for "arms not raised enough", before and after that update: the
update for one limitation should not hide another (``transfer.specificity``).

Results: ``{"transfer": {ex: {"correct", "incorrect_before", "incorrect_after": [mean, std]}},
"specificity": {"before", "after": [mean, std]}, "transfer_details": {...}}``; figures
``transfer_<ex>.png`` (the paper's Fig. 3: the wrong exercise in the most affected part's
latent space before (red) and after (green) the update against the ideal (blue), with the
patient's and the robot's poses at marked points).

Run alone: ``python experiments/transfer.py [adaptation=parts] [transfer.alignment=dtw]`` (a
Hydra app over ``conf/demo.yaml`` that trains and runs this experiment only). Settings
(``cfg.transfer``, all optional; :data:`DEFAULTS`): ``n_samples``, ``seed``, ``alignment``,
``window``, ``n_components``, ``candidates``, ``init``, ``errors``, ``specificity``, ``figures``,
``marks``, ``role``.
"""
from __future__ import annotations

import logging
from pathlib import Path
from typing import Any

import numpy as np
from omegaconf import DictConfig, open_dict

from rehabgp.adaptation import align_ideal, build_strategy, fit_ideal
from rehabgp.data.datasets import select
from rehabgp.evaluation import format_table, resample_to, rmse
from rehabgp.workflow import TrainedModel, container

__all__ = ["evaluate", "run", "main", "transfer_settings", "DEFAULTS"]

log = logging.getLogger("rehabgp.transfer")

DEFAULTS: dict[str, Any] = {
    "role": "patient",
    "n_samples": 10,
    "seed": 0,
    "alignment": "resample",        # X* against the patient's frames: resample (time normalisation) | dtw
    "window": None,                 # Sakoe-Chiba half-width for dtw
    "n_components": "bic",
    "candidates": [2, 3, 4, 5, 6, 7, 8, 9, 10],
    "init": "time",
    "errors": {},                   # {exercise: error label adapted for}; default the first error kind
    "specificity": {"exercise": "RTK", "adapted": "arms_not_raised", "other": "arms_not_outstretched"},
    "figures": True,
    "marks": 3,
}


def transfer_settings(cfg: DictConfig) -> dict[str, Any]:
    """``cfg.transfer`` over :data:`DEFAULTS` (absent keys keep their default)."""
    settings = dict(DEFAULTS)
    settings.update({k: v for k, v in (container(cfg.get("transfer")) or {}).items() if v is not None})
    return settings


def _pretty(label: str) -> str:
    return label.replace("_", " ")


def _sample_rmses(model: Any, features: list[np.ndarray], role: str, truth: np.ndarray, n_samples: int,
                  seed: int) -> np.ndarray:
    """RMSE of each of ``n_samples`` joint robot samples per sequence against the time-normalised truth."""
    values = []
    for k, f in enumerate(features):
        latents = model.latent(f, role)
        samples = model.sample_robot(latents, n_samples=n_samples, seed=seed + 104729 * k)
        target = resample_to(truth, f.shape[0])
        values += [rmse(s, target) for s in samples]
    return np.asarray(values)


def _stat(values: np.ndarray) -> list[float]:
    return [float(np.mean(values)), float(np.std(values))]


def _fmt(stat: list[float]) -> str:
    return f"{stat[0]:.2f} ± {stat[1]:.2f}"


def evaluate(cfg: DictConfig, trained: TrainedModel, source: Any, logger: Any = None, out_dir: Any = None
             ) -> tuple[dict[str, Any], str]:
    """Table 2 and the specificity check: ``({"transfer", "specificity", "transfer_details"}, table text)``."""
    st = transfer_settings(cfg)
    strategy = build_strategy(cfg.adaptation)
    model = trained.model
    therapist = model.human_view
    role = str(st["role"])
    n_samples, seed = int(st["n_samples"]), int(st["seed"])
    encode = trained.human_space.encode
    out_dir = Path(out_dir) if out_dir is not None else None
    sequences = source.sequences()
    spec = dict(DEFAULTS["specificity"], **(st.get("specificity") or {}))

    table_rows: dict[str, dict[str, list[float]]] = {}
    details: dict[str, Any] = {}
    adapted_models: dict[tuple[str, str], Any] = {}
    exercises = []
    for ex in source.exercises:
        patient = select(sequences, role="patient", exercise=ex)
        by_label: dict[str, list[np.ndarray]] = {}
        for s in patient:
            by_label.setdefault(s.label, []).append(encode(s.human))
        errors = [label for label in by_label if label != "correct"]
        if "correct" not in by_label or not errors:
            log.warning("exercise %s: the source has no patient correct and incorrect sequences; skipped", ex)
            continue
        demos = [encode(s.human) for s in select(sequences, role=therapist, exercise=ex, label="correct",
                                                split="train")]
        if not demos:
            log.warning("exercise %s: no therapist demonstrations; skipped", ex)
            continue
        exercises.append(ex)
        error = str((st.get("errors") or {}).get(ex) or errors[0])
        if error not in by_label:
            from rehabgp.errors import ConfigError

            raise ConfigError(f"transfer.errors.{ex}={error!r}: the patient has no such sequences (has {errors})")
        ideal = fit_ideal(model, demos, exercise=ex, n_components=st["n_components"], candidates=st["candidates"],
                          init=st["init"], seed=seed)
        truth = trained.robot_space.encode(source.ideal_robot(ex))

        def adapted_for(label: str) -> Any:
            key = (ex, label)
            if key not in adapted_models:
                feats = by_label[label]
                targets = align_ideal(ideal, feats, model, alignment=st["alignment"], window=st["window"])
                adapted_models[key] = (strategy.adapt(model, feats, targets, role=role), dict(strategy.report))
            return adapted_models[key]

        adapted, report = adapted_for(error)
        correct = _sample_rmses(model, by_label["correct"], therapist, truth, n_samples, seed)
        before = _sample_rmses(model, by_label[error], therapist, truth, n_samples, seed)
        after = _sample_rmses(adapted, by_label[error], role, truth, n_samples, seed)
        correct_after = _sample_rmses(adapted, by_label["correct"], role, truth, n_samples, seed)
        table_rows[ex] = {"correct": _stat(correct), "incorrect_before": _stat(before),
                          "incorrect_after": _stat(after)}
        others = {}
        for label in errors:
            if label == error:
                continue
            others[label] = {"before": _stat(_sample_rmses(model, by_label[label], therapist, truth, n_samples, seed)),
                             "after": _stat(_sample_rmses(adapted, by_label[label], role, truth, n_samples, seed))}
        details[ex] = {"error": error, "correct_after": _stat(correct_after), "other_errors": others,
                       "adaptation_seconds": float(report.get("seconds", 0.0)),
                       "parts": {p: {k: v for k, v in e.items() if isinstance(v, (int, float, bool))}
                                 for p, e in report.get("parts", {}).items()}}
        if out_dir is not None and st["figures"]:
            try:
                _figure(trained, adapted, role, ex, error, by_label[error][0], ideal, truth, report, out_dir,
                        logger, int(st["marks"]))
            except Exception as exc:  # a figure must not kill the run
                log.warning("transfer figure of %s failed: %s", ex, exc)

    results: dict[str, Any] = {"transfer": table_rows}
    spec_line = ""
    ex3, adapted_label, other_label = spec.get("exercise"), spec.get("adapted"), spec.get("other")
    if ex3 in table_rows:
        patient = select(sequences, role="patient", exercise=ex3)
        by_label = {}
        for s in patient:
            by_label.setdefault(s.label, []).append(encode(s.human))
        if adapted_label in by_label and other_label in by_label:
            truth = trained.robot_space.encode(source.ideal_robot(ex3))
            if (ex3, adapted_label) in adapted_models:
                adapted, _ = adapted_models[(ex3, adapted_label)]
            else:
                demos = [encode(s.human) for s in select(sequences, role=therapist, exercise=ex3, label="correct",
                                                        split="train")]
                ideal = fit_ideal(model, demos, exercise=ex3, n_components=st["n_components"],
                                  candidates=st["candidates"], init=st["init"], seed=seed)
                feats = by_label[adapted_label]
                targets = align_ideal(ideal, feats, model, alignment=st["alignment"], window=st["window"])
                adapted = strategy.adapt(model, feats, targets, role=role)
            before = _stat(_sample_rmses(model, by_label[other_label], therapist, truth, n_samples, seed))
            after = _stat(_sample_rmses(adapted, by_label[other_label], role, truth, n_samples, seed))
            change = 100.0 * (after[0] / before[0] - 1.0) if before[0] > 0 else float("nan")
            results["specificity"] = {"before": before, "after": after}
            details["specificity"] = {"exercise": ex3, "adapted": adapted_label, "other": other_label,
                                      "change_percent": change}
            spec_line = (f"Specificity ({ex3}, {_pretty(other_label)}, with the model updated for "
                         f"{_pretty(adapted_label)}): {_fmt(before)} before, {_fmt(after)} after the update "
                         f"({change:+.1f}%)")
    results["transfer_details"] = details

    header = ["Exercise type"] + [f"Exercise {i + 1} ({ex})" for i, ex in enumerate(exercises)]
    rows = [["Correct"] + [_fmt(table_rows[ex]["correct"]) for ex in exercises],
            ["Incorrect before update"] + [_fmt(table_rows[ex]["incorrect_before"]) for ex in exercises],
            ["Incorrect after update"] + [_fmt(table_rows[ex]["incorrect_after"]) for ex in exercises]]
    table = format_table(header, rows, title=f"Table 2: therapist-patient transfer (robot RMSE in degrees, mean ± std "
                                             f"over {n_samples} sampled sequences; adaptation: {strategy.name})")
    table += "\nerrors: " + ", ".join(f"{ex} {_pretty(details[ex]['error'])}" for ex in exercises)
    if spec_line:
        table += "\n" + spec_line
    if logger is not None:
        from rehabgp.tracking.mlflow_run import flatten_metrics

        logger.metrics(flatten_metrics({k: results[k] for k in ("transfer", "specificity") if k in results}))
        logger.metrics({f"transfer.{ex}.adaptation_seconds": details[ex]["adaptation_seconds"] for ex in exercises})
    return results, table


# ---------------------------------------------------------------------- figure
def _robot_links(angles: np.ndarray, motors: list[str]) -> list[tuple[np.ndarray, np.ndarray]] | None:
    """Upper-body bone segments of Poppy at ``angles`` in its body frame, or ``None`` (no kinematics)."""
    try:
        from rehabgp_plugins.poppy_humanoid.conversion import to_sim
        from rehabgp_plugins.poppy_humanoid.kinematics import BODY_FROM_WORLD, JOINTS, forward_kinematics
    except Exception:
        return None
    q = {k: float(v[0]) for k, v in to_sim(np.asarray(angles)[None], motors).items()}
    poses = forward_kinematics(q)
    upper = {"abs_y", "abs_x", "abs_z", "bust_y", "bust_x", "head_z", "head_y", "l_shoulder_y", "l_shoulder_x",
             "l_arm_z", "l_elbow_y", "r_shoulder_y", "r_shoulder_x", "r_arm_z", "r_elbow_y"}
    segments = []
    for joint in JOINTS:
        if joint.name in upper and joint.parent in poses and joint.child in poses:
            a = BODY_FROM_WORLD @ np.asarray(poses[joint.parent][1]).reshape(-1, 3)[0]
            b = BODY_FROM_WORLD @ np.asarray(poses[joint.child][1]).reshape(-1, 3)[0]
            segments.append((a, b))
    # the forearms end a forearm's length past the elbow, along the forearm frame's y axis
    for side in ("l", "r"):
        link = f"{side}_forearm"
        if link in poses:
            R, p = poses[link]
            R = np.asarray(R).reshape(-1, 3, 3)[0]
            p = np.asarray(p).reshape(-1, 3)[0]
            segments.append((BODY_FROM_WORLD @ p, BODY_FROM_WORLD @ (p + R @ np.array([0.0, 0.15, 0.0]))))
    return segments


def _draw_robot(ax: Any, poses: dict[str, np.ndarray], colours: dict[str, str], motors: list[str]) -> bool:
    drawn = False
    for label, angles in poses.items():
        segments = _robot_links(angles, motors)
        if not segments:
            return False
        for i, (a, b) in enumerate(segments):
            ax.plot([-a[0], -b[0]], [a[1], b[1]], color=colours[label], linewidth=2, alpha=0.85,
                    label=label if i == 0 else None)
        drawn = True
    ax.set_aspect("equal")
    ax.axis("off")
    return drawn


def _figure(trained: TrainedModel, adapted: Any, role: str, ex: str, error: str, features: np.ndarray, ideal: Any,
            truth: np.ndarray, report: dict[str, Any], out_dir: Path, logger: Any, n_marks: int) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.gridspec import GridSpec

    from rehabgp.plots.poses import draw_skeleton

    model = trained.model
    parts = [p for p in model.part_names if model.parts[p].latent_dim >= 2] or model.part_names
    disc = {p: report.get("parts", {}).get(p, {}).get("discrepancy_before", 0.0) for p in parts}
    part = max(parts, key=lambda p: disc[p])
    T = features.shape[0]
    target = align_ideal(ideal, [features])[0]
    before = model.latent(features, model.human_view)
    after = adapted.latent(features, role)
    gap = np.linalg.norm(before[part] - target[part], axis=1)
    bounds = np.linspace(0, T, n_marks + 1).astype(int)
    frames = [int(lo + np.argmax(gap[lo:hi])) for lo, hi in zip(bounds[:-1], bounds[1:]) if hi > lo]
    letters = [chr(ord("A") + k) for k in range(len(frames))]

    sub = model.parts[part]
    X = sub.X_train
    fig = plt.figure(figsize=(5.5 + 2.4 * len(frames), 6.0))
    gs = GridSpec(2, 1 + len(frames), figure=fig, width_ratios=[2.3] + [1.0] * len(frames))
    ax = fig.add_subplot(gs[:, 0])
    ax.scatter(X[:, 0], X[:, 1], s=2, c="lightgray", label="therapist training points")
    ax.plot(target[part][:, 0], target[part][:, 1], color="tab:blue", linewidth=2.5, label="ideal (therapist GMR)")
    ax.plot(before[part][:, 0], before[part][:, 1], color="tab:red", linewidth=2, label="patient, before update")
    ax.plot(after[part][:, 0], after[part][:, 1], color="tab:green", linewidth=2, label="patient, after update")
    for letter, t in zip(letters, frames):
        for path, colour in ((before[part], "tab:red"), (after[part], "tab:green")):
            ax.plot(path[t, 0], path[t, 1], "o", color=colour, markersize=7, markeredgecolor="black")
            ax.annotate(letter, (path[t, 0], path[t, 1]), textcoords="offset points", xytext=(5, 5),
                        fontsize=12, fontweight="bold", color=colour)
    ax.set_xlabel("latent 1")
    ax.set_ylabel("latent 2")
    ax.set_title(f"{ex} ({_pretty(error)}): {part} latent space")
    ax.legend(loc="best", fontsize=7)

    motors = list(trained.robot_space.motors)
    mean_before, _ = model.predict_robot(before)
    mean_after, _ = adapted.predict_robot(after)
    truth = resample_to(truth, T)
    human = trained.human_space.decode(features)
    for k, (letter, t) in enumerate(zip(letters, frames)):
        hax = fig.add_subplot(gs[0, 1 + k])
        draw_skeleton(hax, human.frames[t], human.names, colour="black")
        hax.set_title(f"{letter}: patient (t={t})", fontsize=9)
        rax = fig.add_subplot(gs[1, 1 + k])
        poses = {"before": mean_before[t], "after": mean_after[t]}
        colours = {"before": "tab:red", "after": "tab:green", "ideal": "tab:blue"}
        poses = {"ideal": truth[t], **poses}
        if not _draw_robot(rax, poses, colours, motors):
            rax.cla()
            width = 0.8 / len(poses)
            for j, (label, angles) in enumerate(poses.items()):
                rax.barh(np.arange(len(motors)) + j * width, angles, height=width, color=colours[label], label=label)
            rax.set_yticks(np.arange(len(motors)) + 0.4)
            rax.set_yticklabels(motors, fontsize=5)
            rax.set_xlabel("degrees", fontsize=7)
        rax.set_title(f"{letter}: robot", fontsize=9)
        if k == 0:
            rax.legend(fontsize=6, loc="lower left")
    fig.suptitle(f"Therapist-patient transfer, {ex}: before (red) and after (green) the update, ideal (blue)")
    fig.tight_layout()
    path = out_dir / f"transfer_{ex}.png"
    fig.savefig(path, dpi=100)
    if logger is not None:
        logger.figure(fig, f"figures/transfer_{ex}.png")
    plt.close(fig)
    return path


# ---------------------------------------------------------------------- standalone
def run(cfg: DictConfig) -> dict[str, Any]:
    """Train on ``cfg.data`` and run this experiment only (the demo with ``experiments=[transfer]``)."""
    from rehabgp.cli.demo import run as demo_run

    with open_dict(cfg):
        cfg.experiments = ["transfer"]
    return demo_run(cfg)


def main() -> None:
    from rehabgp.cli.app import hydra_command

    hydra_command("demo", run, prog="transfer")()


if __name__ == "__main__":
    main()
