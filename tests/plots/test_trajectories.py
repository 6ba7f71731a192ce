"""The robot-trajectory figure: one panel per motor, bands, other motions, shape checks."""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pytest

from rehabgp.errors import DataError
from rehabgp.plots import plot_robot_motion

MOTORS = ["m0", "m1", "m2", "m3", "m4"]


def _motion(t: int = 40) -> np.ndarray:
    return np.sin(np.linspace(0, 3, t))[:, None] * np.arange(1, len(MOTORS) + 1) * 10.0


def test_one_panel_per_motor_with_band_and_others(tmp_path):
    truth = _motion()
    fig = plot_robot_motion(MOTORS, truth, truth + 1.0, variance=np.full_like(truth, 4.0),
                            others={"baseline": truth - 1.0}, title="t", columns=3)
    panels = [ax for ax in fig.axes if ax.axison]
    assert [ax.get_title() for ax in panels] == MOTORS
    first = panels[0]
    assert len(first.lines) == 3  # truth, prediction, one other motion
    band = first.collections[0].get_paths()[0].vertices[:, 1]
    assert band.max() == pytest.approx(truth[:, 0].max() + 1.0 + 4.0, abs=1e-6)  # mean + 2 sd
    path = tmp_path / "robot.png"
    fig.savefig(path)
    plt.close(fig)
    assert path.stat().st_size > 5_000


def test_shapes_must_match_the_truth():
    truth = _motion()
    with pytest.raises(DataError, match="baseline must be"):
        plot_robot_motion(MOTORS, truth, truth, others={"baseline": truth[:-1]})
    with pytest.raises(DataError, match="variance must be"):
        plot_robot_motion(MOTORS, truth, truth, variance=truth[:, :2])
