"""Robot trajectories over time: a generated motion against its ground truth, motor by motor."""
from __future__ import annotations

import math
from typing import Any, Mapping, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from rehabgp.errors import DataError  # noqa: E402

__all__ = ["plot_robot_motion"]


def plot_robot_motion(motor_names: Sequence[str], truth: np.ndarray | None, prediction: np.ndarray,
                      variance: np.ndarray | None = None, others: Mapping[str, np.ndarray] | None = None,
                      title: str = "", label: str = "model", columns: int = 4) -> Any:
    """One panel per motor: the ground truth, the prediction (with a 2-sigma band) and other motions.

    :param motor_names: the ``M`` motor names, in column order.
    :param truth: ``(T, M)`` ground-truth angles in degrees, or ``None`` (new demonstrations have none).
    :param prediction: ``(T, M)`` the generated motion.
    :param variance: optional ``(T, M)`` predictive variance of ``prediction``.
    :param others: ``{name: (T, M)}`` further motions drawn dashed (e.g. baselines).
    :param label: legend name of ``prediction``.
    :param columns: panels per row.
    """
    prediction = np.asarray(prediction, dtype=float)
    truth = None if truth is None else np.asarray(truth, dtype=float)
    variance = None if variance is None else np.asarray(variance, dtype=float)
    others = {name: np.asarray(other, dtype=float) for name, other in (others or {}).items()}
    m = len(motor_names)
    checked = [("truth", truth)] if truth is not None else []
    checked += [(label, prediction), *others.items()]
    if variance is not None:
        checked.append(("variance", variance))
    for name, array in checked:
        if array.shape != (prediction.shape[0], m):
            raise DataError(f"plot_robot_motion: {name} must be ({prediction.shape[0]}, {m}) like the prediction, "
                            f"got {array.shape}")
    cols = max(1, min(int(columns), m))
    rows = math.ceil(m / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 2.3 * rows), squeeze=False, sharex=True)
    t = np.arange(prediction.shape[0])
    for j, ax in enumerate(axes.flat):
        if j >= m:
            ax.axis("off")
            continue
        if truth is not None:
            ax.plot(t, truth[:, j], color="black", linewidth=1.0, label="truth")
        if variance is not None:
            sd = 2.0 * np.sqrt(np.clip(variance[:, j], 0.0, None))
            ax.fill_between(t, prediction[:, j] - sd, prediction[:, j] + sd, color="tab:red", alpha=0.2,
                            linewidth=0)
        ax.plot(t, prediction[:, j], color="tab:red", linewidth=1.4, label=label)
        for k, (name, other) in enumerate(others.items()):
            # matplotlib's C3 is the prediction's red: skip it
            ax.plot(t, other[:, j], linestyle="--", linewidth=1.0, color=f"C{k if k < 3 else k + 1}", label=name)
        ax.set_title(motor_names[j], fontsize=8)
        ax.tick_params(labelsize=6)
    axes.flat[0].legend(fontsize=6, loc="best")
    for ax in axes[-1]:
        ax.set_xlabel("frame", fontsize=7)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig
