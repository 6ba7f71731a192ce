"""Table 1's figures: each part's latent space with the exercises' demonstrations, GMMs and GMR paths, the human and
robot poses at marked latent points, each exercise's ideal robot motion over its ground truth, and its replay GIF
(:mod:`rehabgp_experiments.imitation` calls them; a figure that fails is logged, never fatal)."""
from __future__ import annotations

import logging
from pathlib import Path
from typing import Any

import numpy as np

from rehabgp.workflow import TrainedModel

__all__ = ["latent_figures", "motion_figures", "replay_gif"]

log = logging.getLogger("rehabgp.imitation")


def _robot_renderer(trained: TrainedModel) -> Any:
    """A function angles -> RGB image from the simulator, or ``None`` when it is unavailable."""
    try:
        from rehabgp.sim import render_pose  # type: ignore[attr-defined]
    except Exception:  # the simulator plugin is optional for figures
        return None

    def render(angles: np.ndarray) -> np.ndarray | None:
        try:
            return render_pose(trained.robot_space.spec, np.asarray(angles), trained.robot_space.motors)
        except Exception as exc:  # a figure must not kill the run
            log.warning("robot rendering failed: %s", exc)
            return None

    return render


def latent_figures(trained: TrainedModel, ideals: dict[str, Any], out_dir: Path, logger: Any) -> list[str]:
    """``latent_<part>.png`` per part (latent dimension at least 2) and ``poses.png``: the paths written."""
    from rehabgp.plots import plot_latent_space, plot_poses

    import matplotlib.pyplot as plt

    written = []
    model = trained.model
    letters = "ABCD"
    exercises = list(ideals)
    marks_by_ex = []
    for k, letter in enumerate(letters):
        ex = exercises[k % len(exercises)]
        frac = [0.3, 0.5, 0.25, 0.7][k]
        marks_by_ex.append((letter, ex, int(frac * (len(ideals[ex].times) - 1))))
    for part in model.part_names:
        sub = model.parts[part]
        if sub.latent_dim < 2:
            continue
        demos = {ex: ideals[ex].demonstrations[part] for ex in exercises}
        paths = {f"{ex} GMR": ideals[ex].latents[part] for ex in exercises}
        gmms = {ex: ideals[ex].motions[part].gmm for ex in exercises}
        marks = {letter: ideals[ex].latents[part][t] for letter, ex, t in marks_by_ex}
        fig = plot_latent_space(sub, model.robot_view, f"{part}: latent space (exercises, GMM, GMR)",
                                demonstrations=demos, paths=paths, gmms=gmms, marks=marks)
        path = out_dir / f"latent_{part}.png"
        fig.savefig(path, dpi=110)
        logger and logger.artifact(path, "figures")
        plt.close(fig)
        written.append(str(path))
    render = _robot_renderer(trained)
    pose_marks = {}
    for letter, ex, t in marks_by_ex:
        lat = {p: ideals[ex].latents[p][t:t + 1] for p in model.part_names}
        human = trained.human_space.decode(model.predict_human(lat))
        pose_marks[f"{letter} ({ex})"] = (human, ideals[ex].robot_mean[t])
    fig = plot_poses(pose_marks, trained.robot_space.motors, robot_image=render,
                     title="Human and robot poses at the marked latent points")
    path = out_dir / "poses.png"
    fig.savefig(path, dpi=110)
    logger and logger.artifact(path, "figures")
    plt.close(fig)
    written.append(str(path))
    return written


def motion_figures(trained: TrainedModel, ideals: dict[str, Any], truths: dict[str, np.ndarray],
                    predictions: dict[str, dict[str, np.ndarray]], out_dir: Path, logger: Any) -> list[str]:
    """``robot_<exercise>.png``: the ideal robot motion over its ground truth, with the baselines dashed."""
    from rehabgp.plots import plot_robot_motion

    import matplotlib.pyplot as plt

    written = []
    for ex, ideal in ideals.items():
        others = {name: per_exercise[ex] for name, per_exercise in predictions.items()
                  if name != "linear_latent" and ex in per_exercise}  # linear_latent is off the scale
        fig = plot_robot_motion(trained.robot_space.motors, truths[ex], ideal.robot_mean, ideal.robot_var,
                                others=others, label="shared GP-LVM + GMR",
                                title=f"{ex}: ideal robot motion against the ideal demonstration")
        path = out_dir / f"robot_{ex}.png"
        fig.savefig(path, dpi=90)
        logger and logger.artifact(path, "figures")
        plt.close(fig)
        written.append(str(path))
    return written


def replay_gif(trained: TrainedModel, angles: np.ndarray, path: Path, logger: Any) -> None:
    """The robot playing ``angles`` as a GIF at ``path`` (nothing where the simulator is not installed)."""
    try:
        from rehabgp.sim import replay_to_gif  # type: ignore[attr-defined]
    except Exception:
        return
    try:
        replay_to_gif(angles, trained.robot_space.motors, trained.robot_space.spec, path, progress=False)
        logger and logger.artifact(path, "replays")
    except Exception as exc:  # a video must not kill the run
        log.warning("replay of %s failed: %s", path.name, exc)
