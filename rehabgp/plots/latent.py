"""The 2-D latent space of one body part (the paper's Fig. 2 left and Fig. 3 left)."""
from __future__ import annotations

from typing import Any, Mapping, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Ellipse  # noqa: E402

__all__ = ["plot_latent_space", "EXERCISE_COLOURS"]

EXERCISE_COLOURS = ["tab:blue", "tab:orange", "tab:green", "tab:purple", "tab:brown"]


def _ellipse(ax: Any, mean: np.ndarray, cov: np.ndarray, colour: str, n_std: float = 2.0) -> None:
    vals, vecs = np.linalg.eigh(cov)
    vals = np.clip(vals, 1e-12, None)
    angle = np.degrees(np.arctan2(vecs[1, -1], vecs[0, -1]))
    ax.add_patch(Ellipse(mean, 2 * n_std * np.sqrt(vals[-1]), 2 * n_std * np.sqrt(vals[0]), angle=angle,
                         fill=False, edgecolor=colour, linewidth=1.0, alpha=0.8))


def plot_latent_space(part_model: Any, robot_view: str, title: str,
                      demonstrations: Mapping[str, Sequence[np.ndarray]] | None = None,
                      paths: Mapping[str, np.ndarray] | None = None,
                      gmms: Mapping[str, Any] | None = None,
                      marks: Mapping[str, np.ndarray] | None = None,
                      path_styles: Mapping[str, dict] | None = None, grid: int = 80) -> Any:
    """A figure of a 2-D latent space over the robot GP's predictive variance.

    :param part_model: a fitted :class:`~rehabgp.models.gplvm.SharedGPLVM` (first two latent dims shown).
    :param demonstrations: ``{label: [(T, Q) latent trajectories]}`` drawn as thin lines.
    :param paths: ``{label: (T, Q)}`` drawn as thick lines (GMR paths, patient sequences).
    :param gmms: ``{label: GaussianMixture over (t, x)}``: component ellipses (2 std) in the latent dims.
    :param marks: ``{letter: (Q,)}`` marked points.
    :param path_styles: matplotlib keyword arguments per path label.
    """
    X = part_model.X_train
    pts = [X[:, :2]]
    for trajs in (demonstrations or {}).values():
        pts += [t[:, :2] for t in trajs]
    pts += [p[:, :2] for p in (paths or {}).values()]
    allp = np.concatenate(pts)
    lo, hi = allp.min(0), allp.max(0)
    pad = 0.1 * (hi - lo + 1e-6)
    lo, hi = lo - pad, hi + pad
    fig, ax = plt.subplots(figsize=(6, 5))
    if X.shape[1] >= 2:
        gx, gy = np.meshgrid(np.linspace(lo[0], hi[0], grid), np.linspace(lo[1], hi[1], grid))
        Z = np.zeros((grid * grid, X.shape[1]))
        Z[:, 0], Z[:, 1] = gx.ravel(), gy.ravel()
        if X.shape[1] > 2:
            Z[:, 2:] = X[:, 2:].mean(0)
        _, var = part_model.predict(robot_view, Z)
        img = np.log(var.mean(1)).reshape(grid, grid)
        im = ax.imshow(img, origin="lower", extent=(lo[0], hi[0], lo[1], hi[1]), cmap="gray", aspect="auto")
        fig.colorbar(im, ax=ax, label="log predictive variance (robot)")
    ax.scatter(X[:, 0], X[:, 1] if X.shape[1] > 1 else np.zeros(len(X)), s=2, c="white", alpha=0.25,
               label="training points")
    for k, (label, trajs) in enumerate((demonstrations or {}).items()):
        colour = EXERCISE_COLOURS[k % len(EXERCISE_COLOURS)]
        for i, t in enumerate(trajs):
            ax.plot(t[:, 0], t[:, 1] if t.shape[1] > 1 else np.zeros(len(t)), color=colour, linewidth=0.7,
                    alpha=0.6, label=f"{label} demonstrations" if i == 0 else None)
        if gmms and label in gmms and X.shape[1] >= 2:
            g = gmms[label]
            for mean, cov in zip(g.means_, g.covariances_):
                _ellipse(ax, mean[1:3], cov[1:3, 1:3], colour)
    for k, (label, path) in enumerate((paths or {}).items()):
        style = dict(linewidth=2.5)
        style.setdefault("color", EXERCISE_COLOURS[k % len(EXERCISE_COLOURS)])
        style.update((path_styles or {}).get(label, {}))
        ax.plot(path[:, 0], path[:, 1] if path.shape[1] > 1 else np.zeros(len(path)), label=label, **style)
    for letter, point in (marks or {}).items():
        ax.plot(point[0], point[1] if len(point) > 1 else 0.0, "o", color="red", markersize=7)
        ax.annotate(letter, (point[0], point[1] if len(point) > 1 else 0.0), textcoords="offset points",
                    xytext=(5, 5), color="red", fontsize=12, fontweight="bold")
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_xlabel("latent 1")
    ax.set_ylabel("latent 2")
    ax.set_title(title)
    ax.legend(loc="best", fontsize=7)
    fig.tight_layout()
    return fig
