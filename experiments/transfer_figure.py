"""The transfer experiment's figure (the paper's Fig. 3): the wrong exercise in the most affected part's latent space
before and after the patient's update against the ideal, with the patient's and the robot's poses at marked points
(:mod:`rehabgp_experiments.transfer`)."""
from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from rehabgp.adaptation import align_ideal
from rehabgp.evaluation import resample_to
from rehabgp.workflow import TrainedModel

__all__ = ["pretty", "transfer_figure"]


def pretty(label: str) -> str:
    """An error label as words (``arms_not_raised`` -> ``arms not raised``)."""
    return label.replace("_", " ")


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


def transfer_figure(trained: TrainedModel, adapted: Any, role: str, ex: str, error: str, features: np.ndarray,
                    ideal: Any, truth: np.ndarray, report: dict[str, Any], out_dir: Path, logger: Any, n_marks: int
                    ) -> Path:
    """``transfer_<ex>.png``: the error sequence in its most affected part's latent space before and after the
    update, against the ideal, with the poses at ``n_marks`` marked frames; returns its path."""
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
    ax.set_title(f"{ex} ({pretty(error)}): {part} latent space")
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
