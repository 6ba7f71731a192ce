"""The replay report: every limit violation, speeds against the rated speed, self-collision listing."""
from __future__ import annotations

import numpy as np

from rehabgp.robots import load_robot
from rehabgp.sim.report import motion_report, summary_metrics


def test_every_violation_is_listed():
    spec = load_robot("poppy_humanoid")
    motors = ["l_shoulder_x", "r_elbow_y", "abs_y"]
    A = np.zeros((10, 3))
    A[2, 0] = 200.0          # above 195
    A[3, 0] = 196.0
    A[5, 1] = 5.0            # above 1
    A[7, 1] = -150.0         # below -148
    A[9, 2] = -13.0          # below -12
    rep = motion_report(A, motors, spec, fps=10.0)
    got = [(v["frame"], v["motor"], v["value"], v["limit"], v["side"]) for v in rep["limit_violations"]]
    assert got == [(2, "l_shoulder_x", 200.0, 195.0, "high"), (3, "l_shoulder_x", 196.0, 195.0, "high"),
                   (5, "r_elbow_y", 5.0, 1.0, "high"), (7, "r_elbow_y", -150.0, -148.0, "low"),
                   (9, "abs_y", -13.0, -12.0, "low")]
    assert rep["limit_violation_count"] == 5
    assert rep["motors_out_of_limits"] == ["abs_y", "l_shoulder_x", "r_elbow_y"]
    runs = {(r["motor"], r["side"]): (r["first_frame"], r["last_frame"], r["worst"]) for r in rep["limit_violation_runs"]}
    assert runs[("l_shoulder_x", "high")] == (2, 3, 200.0)
    assert rep["motors"]["l_shoulder_x"] == {"min": 0.0, "max": 200.0, "limits": [-20.0, 195.0]}
    assert rep["frames"] == 10 and rep["duration_s"] == 0.9


def test_speed_against_rated_speed():
    spec = load_robot("poppy_humanoid")
    A = np.zeros((5, 2))
    A[:, 0] = [0, -10, -20, -60, -60]      # 400 deg/s at frame 3 (10 fps): above the MX-28 330
    A[:, 1] = [0, 1, 2, 3, 4]
    rep = motion_report(A, ["l_elbow_y", "abs_y"], spec, fps=10.0)
    assert rep["speed"]["l_elbow_y"]["max_deg_s"] == 400.0 and rep["speed"]["l_elbow_y"]["frame"] == 3
    assert rep["speed"]["l_elbow_y"]["rated_deg_s"] == 330.0
    assert rep["max_speed"]["motor"] == "l_elbow_y"
    assert rep["speed_violations"] == [{"motor": "l_elbow_y", "first_frame": 3, "last_frame": 3,
                                        "max_deg_s": 400.0, "rated_deg_s": 330.0}]
    assert rep["self_collisions_checked"] is False
    metrics = summary_metrics(rep)
    assert metrics["replay.max_speed_ratio"] > 1.2 and metrics["replay.limit_violations"] == 0


def test_collisions_listing():
    spec = load_robot("poppy_humanoid")
    rep = motion_report(np.zeros((4, 1)), ["abs_y"], spec, 2.0,
                        collisions=[(1, [("chest", "l_forearm")]), (2, [("chest", "l_forearm"), ("a", "b")])])
    assert rep["self_collisions"][0] == {"frame": 1, "time": 0.5, "links": ["chest", "l_forearm"]}
    assert rep["self_collision_count"] == 3
    assert rep["self_collision_pairs"] == {"a|b": 1, "chest|l_forearm": 2}
