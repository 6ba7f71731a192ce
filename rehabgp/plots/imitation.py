"""The figures of one imitation: each part's latent space with the demonstrations and the GMR path,
and the robot motion with its 2-sigma band."""
from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping

import numpy as np

from rehabgp.concurrency import fork_map
from rehabgp.plots.latent import plot_latent_space, plt
from rehabgp.plots.trajectories import plot_robot_motion

__all__ = ["imitation_figures"]


def imitation_figures(model: Any, motors: list[str], ideal: Any, out_dir: str | Path,
                      others: Mapping[str, np.ndarray] | None = None, label: str = "new",
                      workers: int | None = None) -> list[Path]:
    """Write ``latent_<part>.png`` (parts with 2-D latent spaces or more) and ``robot_<exercise>.png``.

    :param model: the fitted :class:`~rehabgp.models.body_parts.BodyPartModel`.
    :param motors: the robot space's motors (the columns of ``ideal.robot_mean``).
    :param ideal: an :class:`~rehabgp.motion.ideal.IdealRobotMotion`.
    :param others: ``{name: (T, M)}`` motions drawn dashed beside the ideal one.
    :param label: the demonstrations' legend name (``"<label> demonstrations"``).
    :param workers: figures drawn at once in forked processes (default: torch's thread count, the run's
        ``threads``); the files are the same whatever the number.
    :returns: the files written.
    """
    out_dir = Path(out_dir)

    def latent_figure(part: str) -> Path:
        fig = plot_latent_space(model.parts[part], model.robot_view,
                                f"{ideal.exercise} {part}: latent space, demonstrations and GMR",
                                demonstrations={label: ideal.demonstrations[part]},
                                paths={"GMR": ideal.latents[part]}, gmms={label: ideal.motions[part].gmm},
                                path_styles={"GMR": {"color": "tab:red"}})
        path = out_dir / f"latent_{part}.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        return path

    def robot_figure() -> Path:
        fig = plot_robot_motion(motors, None, ideal.robot_mean, ideal.robot_var, others=others, label="ideal (GMR)",
                                title=f"{ideal.exercise}: ideal robot motion (2-sigma band)")
        path = out_dir / f"robot_{ideal.exercise}.png"
        fig.savefig(path, dpi=90)
        plt.close(fig)
        return path

    jobs = [part for part in model.part_names if model.parts[part].latent_dim >= 2] + [None]
    if workers is None:
        import torch

        workers = torch.get_num_threads()
    return fork_map(lambda part: robot_figure() if part is None else latent_figure(part), jobs, workers)
