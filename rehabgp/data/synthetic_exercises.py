"""The embedded default's exercises: anatomical angles, keyframes, error variants and the robot's motor angles.

Each exercise (``CTK``, ``ELK``, ``RTK``; see :mod:`rehabgp.data.synthetic`) is a list of keyframes in
anatomical angles (trunk flexion, lateral tilt and rotation; per arm shoulder flexion, abduction, humeral
rotation and elbow flexion, degrees) joined by minimum-jerk interpolation; an error variant limits the
keyframes (:data:`ERRORS`); :func:`robot_angles` gives the Poppy motor angles of anatomical angles as the
KERAAL programs store them.
"""
from __future__ import annotations

import numpy as np

__all__ = ["ANGLES", "ROBOT_MOTORS", "REST", "EXERCISES", "DURATIONS", "ERRORS", "PART_ANGLES", "PART_VARIABILITY",
           "angle_amplitudes", "minimum_jerk", "exercise_angles", "robot_angles"]

ANGLES = ["trunk_flex", "trunk_tilt", "trunk_rot", "l_flex", "l_abd", "l_rot", "l_elbow",
          "r_flex", "r_abd", "r_rot", "r_elbow"]
_I = {a: i for i, a in enumerate(ANGLES)}
ROBOT_MOTORS = ["abs_y", "abs_x", "abs_z", "bust_y", "bust_x",
                "l_shoulder_y", "l_shoulder_x", "l_arm_z", "l_elbow_y",
                "r_shoulder_y", "r_shoulder_x", "r_arm_z", "r_elbow_y"]

REST = dict(trunk_flex=5, trunk_tilt=0, trunk_rot=0, l_flex=10, l_abd=8, l_rot=0, l_elbow=50,
            r_flex=10, r_abd=8, r_rot=0, r_elbow=50)


def _pose(**changes: float) -> dict[str, float]:
    pose = dict(REST)
    pose.update(changes)
    return pose


# The poses follow the KERAAL Poppy programs' own motor branches (``poppyMovements``: the robot's
# pypot angles read back through :func:`robot_angles`), rounded: CTK raises the forearms in front of
# the face, then opens the elbows sideways with the hands at the head, and back; ELK takes one arm
# straight up over the side (humerus turned so that the elbow then folds the hand over the head),
# tilts the trunk away and folds the elbow, the other arm held out and down; RTK spreads the arms on
# the programs' branch (flexed 90 degrees, then abducted 90 in the flexed frame, humerus turned 90),
# and turns the trunk 60 degrees each way, first to the right, the arms swinging 30 degrees further
# (the programs also turn the humerus 40 degrees more there, which a straight arm does not show in a
# skeleton: measured, following it made Table 1 worse, 0.11 -> 0.12, so the turn is kept at the spread's).
_FACE = dict(trunk_flex=8, l_flex=100, l_abd=-16, l_rot=8, l_elbow=76, r_flex=100, r_abd=-16, r_rot=8, r_elbow=76)
_OPEN = dict(trunk_flex=8, l_flex=103, l_abd=76, l_rot=14, l_elbow=72, r_flex=103, r_abd=76, r_rot=14, r_elbow=72)
_RAISE_L = dict(l_abd=175, l_flex=4, l_rot=-82, l_elbow=0, r_abd=25, r_flex=18, r_elbow=5)
_STRETCH_L = dict(_RAISE_L, trunk_tilt=36, trunk_flex=2, l_elbow=70, r_abd=46, r_flex=23, r_elbow=0)
_RAISE_R = dict(r_abd=175, r_flex=4, r_rot=-82, r_elbow=0, l_abd=25, l_flex=18, l_elbow=5)
_STRETCH_R = dict(_RAISE_R, trunk_tilt=-36, trunk_flex=2, r_elbow=70, l_abd=46, l_flex=23, l_elbow=0)
_SPREAD = dict(l_flex=91, r_flex=91, l_abd=88, r_abd=88, l_rot=90, r_rot=90, l_elbow=3, r_elbow=3)
_TURN_R = dict(_SPREAD, trunk_rot=-61, trunk_flex=15, l_abd=57, r_abd=119)
_TURN_L = dict(_SPREAD, trunk_rot=61, trunk_flex=15, l_abd=119, r_abd=57)

#: keyframes per exercise: (phase in [0, 1], anatomical pose)
EXERCISES: dict[str, list[tuple[float, dict[str, float]]]] = {
    "CTK": [(0.0, _pose()), (0.2, _pose(**_FACE)), (0.3, _pose(**_FACE)), (0.45, _pose(**_OPEN)),
            (0.6, _pose(**_OPEN)), (0.72, _pose(**_FACE)), (0.8, _pose(**_FACE)), (0.95, _pose()), (1.0, _pose())],
    "ELK": [(0.0, _pose()), (0.1, _pose(**_RAISE_L)), (0.2, _pose(**_STRETCH_L)), (0.32, _pose(**_STRETCH_L)),
            (0.42, _pose(**_RAISE_L)), (0.5, _pose()), (0.6, _pose(**_RAISE_R)), (0.7, _pose(**_STRETCH_R)),
            (0.82, _pose(**_STRETCH_R)), (0.92, _pose(**_RAISE_R)), (1.0, _pose())],
    "RTK": [(0.0, _pose()), (0.12, _pose(**_SPREAD)), (0.3, _pose(**_TURN_R)), (0.45, _pose(**_SPREAD)),
            (0.65, _pose(**_TURN_L)), (0.8, _pose(**_SPREAD)), (1.0, _pose())],
}
#: nominal duration of one repetition, seconds
DURATIONS = {"CTK": 6.0, "ELK": 8.0, "RTK": 8.0}


def _limit(pose: dict[str, float], error: str, exercise: str) -> dict[str, float]:
    p = dict(pose)
    rest = REST
    if error == "arms_not_raised" and exercise == "CTK":
        for s in "lr":
            p[f"{s}_flex"] = rest[f"{s}_flex"] + 0.45 * (p[f"{s}_flex"] - rest[f"{s}_flex"])
            p[f"{s}_elbow"] = rest[f"{s}_elbow"] + 0.6 * (p[f"{s}_elbow"] - rest[f"{s}_elbow"])
    elif error == "arms_not_raised" and exercise == "RTK":
        # on the programs' branch the arm's elevation is in the flexion and the abduction together
        for s in "lr":
            for a in ("flex", "abd", "rot"):
                p[f"{s}_{a}"] = rest[f"{s}_{a}"] + 0.4 * (p[f"{s}_{a}"] - rest[f"{s}_{a}"])
    elif error == "arms_not_outstretched" and exercise == "RTK":
        for s in "lr":
            if p[f"{s}_abd"] > 45:
                p[f"{s}_elbow"] = 75.0
                p[f"{s}_abd"] = p[f"{s}_abd"] - 10.0
    elif error == "arm_not_tilted" and exercise == "ELK":
        p["trunk_tilt"] = 0.0
        for s in "lr":
            if p[f"{s}_abd"] > 100:
                p[f"{s}_abd"] = 115.0
                p[f"{s}_elbow"] = 5.0
    return p


#: anatomical angles of each body part (the groups ``part_variability`` scales independently)
PART_ANGLES: dict[str, list[str]] = {"left_arm": [a for a in ANGLES if a.startswith("l_")],
                                     "right_arm": [a for a in ANGLES if a.startswith("r_")],
                                     "spine": [a for a in ANGLES if a.startswith("trunk_")]}
_PART_OF = {a: part for part, angles in PART_ANGLES.items() for a in angles}
#: the order of the parts' amplitude draws
_GROUPS = ("spine", "left_arm", "right_arm")
#: the default half-width of each group's own amplitude factor: none (0.25 brought the default model
#: closer to the KERAAL sample's CTK and ELK recordings and made every synthetic table worse; docs/real_data.md)
PART_VARIABILITY = 0.0


def angle_amplitudes(part_amplitudes: dict[str, float]) -> np.ndarray:
    """``(11,)`` amplitude of each of :data:`ANGLES` from a repetition's ``part_amplitudes`` metadata."""
    return np.array([float(part_amplitudes[_PART_OF[a]]) for a in ANGLES])


#: error kinds per exercise (the paper's)
ERRORS: dict[str, list[str]] = {"CTK": ["arms_not_raised"], "ELK": ["arm_not_tilted"],
                                "RTK": ["arms_not_raised", "arms_not_outstretched"]}


def minimum_jerk(tau: np.ndarray) -> np.ndarray:
    """The minimum-jerk profile ``10 t^3 - 15 t^4 + 6 t^5`` on ``[0, 1]``."""
    tau = np.clip(tau, 0.0, 1.0)
    return tau ** 3 * (10.0 - 15.0 * tau + 6.0 * tau ** 2)


def exercise_angles(exercise: str, phase: np.ndarray, label: str = "correct", amplitude: float | np.ndarray = 1.0
                    ) -> np.ndarray:
    """``(T, 11)`` anatomical angles (degrees) of an exercise at phases in ``[0, 1]``.

    :param amplitude: the movement's scale about the rest pose: one factor, or one per angle (``(11,)``).
    """
    if exercise not in EXERCISES:
        raise KeyError(f"unknown exercise {exercise!r}; have {sorted(EXERCISES)}")
    keys = EXERCISES[exercise]
    poses = [_limit(p, label, exercise) if label != "correct" else p for _, p in keys]
    K = np.array([[p[a] for a in ANGLES] for p in poses], dtype=np.float64)
    rest = np.array([REST[a] for a in ANGLES])
    K = rest + np.asarray(amplitude, dtype=np.float64) * (K - rest)
    times = np.array([t for t, _ in keys])
    phase = np.clip(np.asarray(phase, dtype=np.float64), 0.0, 1.0)
    seg = np.clip(np.searchsorted(times, phase, side="right") - 1, 0, len(times) - 2)
    tau = (phase - times[seg]) / (times[seg + 1] - times[seg])
    s = minimum_jerk(tau)[:, None]
    return K[seg] + s * (K[seg + 1] - K[seg])


def robot_angles(angles: np.ndarray) -> np.ndarray:
    """Poppy motor angles ``(T, 13)`` in degrees (pypot / KERAAL conventions) from anatomical angles.

    Trunk flexion and tilt are shared 40/60 between the abdomen and bust motors;
    shoulder_y is minus the flexion on both sides, shoulder_x the abduction (mirrored),
    arm_z the humeral rotation (mirrored) and elbow_y minus the elbow flexion on both
    sides, as the KERAAL programs store them.
    """
    a = np.asarray(angles, dtype=np.float64)
    g = lambda name: a[:, _I[name]]  # noqa: E731
    return np.stack([
        0.4 * g("trunk_flex"), 0.4 * g("trunk_tilt"), g("trunk_rot"), 0.6 * g("trunk_flex"), 0.6 * g("trunk_tilt"),
        -g("l_flex"), g("l_abd"), -g("l_rot"), -g("l_elbow"),
        -g("r_flex"), -g("r_abd"), g("r_rot"), -g("r_elbow"),
    ], axis=1)
