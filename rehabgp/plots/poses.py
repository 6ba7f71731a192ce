"""Human skeletons and robot poses side by side (the paper's Fig. 2 right and Fig. 3 right)."""
from __future__ import annotations

from typing import Any, Callable, Mapping, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from rehabgp.data.recording import Recording  # noqa: E402
from rehabgp.spaces.kinect import KINECT_V2_BONES  # noqa: E402

__all__ = ["draw_skeleton", "plot_poses"]


def draw_skeleton(ax: Any, positions: np.ndarray, names: Sequence[str],
                  bones: Sequence[tuple[str, str]] = KINECT_V2_BONES, colour: str = "tab:blue") -> None:
    """A front view (lateral, up) of one skeleton pose in its body frame."""
    idx = {n: i for i, n in enumerate(names)}
    for a, b in bones:
        if a in idx and b in idx:
            p, q = positions[idx[a]], positions[idx[b]]
            ax.plot([-p[0], -q[0]], [p[1], q[1]], color=colour, linewidth=2)
    ax.scatter(-positions[:, 0], positions[:, 1], s=8, color=colour)
    ax.set_aspect("equal")
    ax.axis("off")


def plot_poses(marks: Mapping[str, tuple[Recording, np.ndarray]], motor_names: Sequence[str],
               robot_image: Callable[[np.ndarray], np.ndarray | None] | None = None, title: str = "") -> Any:
    """One column per marked point: the human pose above, the robot pose below.

    :param marks: ``{letter: (human pose as a one-frame skeleton Recording, robot angles (M,))}``.
    :param robot_image: renders robot angles to an RGB image (e.g. PyBullet); ``None`` draws a bar chart.
    """
    n = max(len(marks), 1)
    fig, axes = plt.subplots(2, n, figsize=(2.6 * n, 5.2), squeeze=False)
    for k, (letter, (human, angles)) in enumerate(marks.items()):
        draw_skeleton(axes[0, k], human.frames[0], human.names)
        axes[0, k].set_title(f"{letter}: human")
        img = robot_image(np.asarray(angles)) if robot_image is not None else None
        if img is not None:
            axes[1, k].imshow(img)
            axes[1, k].axis("off")
        else:
            axes[1, k].barh(range(len(motor_names)), angles, color="tab:gray")
            axes[1, k].set_yticks(range(len(motor_names)))
            axes[1, k].set_yticklabels(motor_names, fontsize=6)
            axes[1, k].set_xlabel("degrees", fontsize=7)
        axes[1, k].set_title(f"{letter}: robot")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig
