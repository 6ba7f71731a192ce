"""Poppy Humanoid kinematics: the joint table of the project's own robot model.

Joint names, the parent/child tree, joint origins (metres, roll-pitch-yaw radians),
axes and position limits (radians) are the kinematic facts of the Poppy Humanoid as
its official URDF states them (poppy-project/poppy-humanoid, ``hardware/URDF``), so
that the same joint positions put every link frame in the same place. Nothing else
(meshes, inertias, colours) comes from there; the geometry is the project's own
(see :mod:`.urdf`).

World frame of the model (and of the official one): ``x`` towards the robot's left,
``y`` towards its back (it faces ``-y``), ``z`` up; the root link is ``pelvis``.

The module also has a small numpy forward-kinematics for the table, used by the
retargeting and by tests, so that neither needs PyBullet.
"""
from __future__ import annotations

import numpy as np

from rehabgp.sim.kinematics import BODY_FROM_WORLD, axis_angle_matrix, rpy_matrix
from rehabgp.sim.kinematics import forward_kinematics as _fk
from rehabgp.sim.urdfgen import RevoluteJoint

__all__ = ["Joint", "ROOT_LINK", "JOINTS", "JOINT_BY_NAME", "LINKS", "children", "rpy_matrix", "axis_angle_matrix",
           "forward_kinematics", "BODY_FROM_WORLD", "pose_skeleton"]

HALF_PI = 1.5707963267949


#: a revolute joint of the tree: the generic URDF joint record of :mod:`rehabgp.sim.urdfgen`
Joint = RevoluteJoint


ROOT_LINK = "pelvis"

#: (name, parent, child, origin xyz, origin rpy, axis, lower, upper, effort N.m, velocity rad/s)
_TABLE = [
    ("r_hip_x", "pelvis", "r_hip", (-0.0225417390633467, 0, 0), (HALF_PI, 0, 0), (0, 0, -1),
     -0.497418836818, 0.523598775598, 3.1, 7.0),
    ("r_hip_z", "r_hip", "r_hip_motor", (-0.0439986111539757, 0, 0.005), (0, 0, 0), (0, -1, 0),
     -1.57079632679, 0.436332312999, 3.1, 7.0),
    ("r_hip_y", "r_hip_motor", "r_thigh", (0, -0.024, 0), (0, 0, 0), (-1, 0, 0),
     -1.4835298642, 1.83259571459, 7.3, 8.2),
    ("r_knee_y", "r_thigh", "r_shin", (0, -0.182, 0), (0, HALF_PI, 0), (0, 0, -1),
     -2.33874119767, 0.0610865238198, 3.1, 7.0),
    ("r_ankle_y", "r_shin", "r_foot", (0, -0.18, 0), (0, -1.5708, 0), (-1, 0, 0),
     -0.785398163397, 0.785398163397, 3.1, 7.0),
    ("l_hip_x", "pelvis", "l_hip", (0.0225417390633466, 0, 0), (HALF_PI, 0, 0), (0, 0, -1),
     -0.523598775598, 0.497418836818, 3.1, 7.0),
    ("l_hip_z", "l_hip", "l_hip_motor", (0.0439986111539757, 0, 0.005), (0, 0, 0), (0, -1, 0),
     -0.436332312999, 1.57079632679, 3.1, 7.0),
    ("l_hip_y", "l_hip_motor", "l_thigh", (0, -0.024, 0), (0, 0, 0), (1, 0, 0),
     -1.81514242207, 1.46607657168, 7.3, 8.2),
    ("l_knee_y", "l_thigh", "l_shin", (0, -0.182, 0), (0, HALF_PI, 0), (0, 0, -1),
     -0.0610865238198, 2.33874119767, 3.1, 7.0),
    ("l_ankle_y", "l_shin", "l_foot", (0, -0.18, 0), (0, -1.5708, 0), (1, 0, 0),
     -0.785398163397, 0.785398163397, 3.1, 7.0),
    ("abs_y", "pelvis", "abs_motors", (0, -0.017, 0.061), (HALF_PI, 0, 0), (-1, 0, 0),
     -0.872664625997, 0.209439510239, 7.3, 8.2),
    ("abs_x", "abs_motors", "abdomen", (0, 0, 0), (0, 0, 0), (0, 0, 1),
     -0.785398163397, 0.785398163397, 7.3, 8.2),
    ("abs_z", "abdomen", "spine", (0, 0.0516374742048976, 0), (0, 0, 0), (0, 1, 0),
     -1.57079632679, 1.57079632679, 3.1, 7.0),
    ("bust_y", "spine", "bust_motors", (0, 0.07985, 0.00279999999999998), (0, 0, 0), (-1, 0, 0),
     -1.16937059884, 0.471238898038, 3.1, 7.0),
    ("bust_x", "bust_motors", "chest", (0, 0, 0), (0, 0, 0), (0, 0, 1),
     -0.698131700798, 0.698131700798, 3.1, 7.0),
    ("head_z", "chest", "neck", (0, 0.084, 0.00499999999999996), (0, 0, 0), (0, 1, 0),
     -1.57079632679, 1.57079632679, 1.8, 10.0),
    ("head_y", "neck", "head", (0, 0.0199999999999999, 0), (-0.349065850398866, 0, 0), (-1, 0, 0),
     -0.785398163397, 0.10471975512, 1.8, 10.0),
    ("l_shoulder_y", "chest", "l_shoulder", (0.0771000000000001, 0.0499999999999999, 0.00399999999999997),
     (-HALF_PI, 0, 0), (1, 0, 0), -2.09439510239, 2.70526034059, 3.1, 7.0),
    ("l_shoulder_x", "l_shoulder", "l_shoulder_motor", (0.0284, 0, 0), (3.14159265358979, 0, HALF_PI), (0, 0, 1),
     -1.83259571459, 1.91986217719, 3.1, 7.0),
    ("l_arm_z", "l_shoulder_motor", "l_upper_arm", (0, 0.03625, 0.0185000000000001), (0, 0, 0), (0, 1, 0),
     -1.83259571459, 1.83259571459, 3.1, 7.0),
    ("l_elbow_y", "l_upper_arm", "l_forearm", (0, 0.11175, -0.00999999999999998), (0, 0, 0), (1, 0, 0),
     -2.58308729295, 0.0174532925199, 3.1, 7.0),
    ("r_shoulder_y", "chest", "r_shoulder", (-0.0770999999999999, 0.0500000000000002, 0.00400000000000003),
     (-HALF_PI, 0, 0), (-1, 0, 0), -2.70526034059, 2.09439510239, 3.1, 7.0),
    ("r_shoulder_x", "r_shoulder", "r_shoulder_motor", (-0.0284, 0, 0), (3.14159265358979, 0, -HALF_PI), (0, 0, -1),
     -1.91986217719, 1.83259571459, 3.1, 7.0),
    ("r_arm_z", "r_shoulder_motor", "r_upper_arm", (0, 0.03625, 0.0185000000000002), (0, 0, 0), (0, 1, 0),
     -1.83259571459, 1.83259571459, 3.1, 7.0),
    ("r_elbow_y", "r_upper_arm", "r_forearm", (0, 0.11175, -0.01), (0, 0, 0), (-1, 0, 0),
     -0.0174532925199, 2.58308729295, 3.1, 7.0),
]

JOINTS: list[Joint] = [Joint(*row) for row in _TABLE]
JOINT_BY_NAME: dict[str, Joint] = {j.name: j for j in JOINTS}
#: every link, root first, then in joint order (a parent always comes before its child)
LINKS: list[str] = [ROOT_LINK] + [j.child for j in JOINTS]


def children(link: str) -> list[Joint]:
    """The joints whose parent is ``link``."""
    return [j for j in JOINTS if j.parent == link]


def forward_kinematics(q: dict[str, np.ndarray | float], joints: list[Joint] | None = None,
                       ) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """World poses of the link frames for joint positions ``q`` (radians; missing joints at 0).

    :param q: ``{joint: (T,) or scalar}``.
    :param joints: a kinematic table (default: Poppy's).
    :returns: ``{link: (R (T, 3, 3), p (T, 3))}``; the root is at the origin.
    """
    return _fk(JOINTS if joints is None else joints, q)


#: (skeleton joint, link, distance along the link's y axis in metres): the robot as a stick figure
_STICK = [
    ("SpineBase", "abs_motors", 0.0), ("SpineMid", "bust_motors", 0.0), ("SpineShoulder", "chest", 0.084),
    ("Neck", "neck", 0.0), ("Head", "head", 0.08),
    ("ShoulderLeft", "l_shoulder", 0.0), ("ShoulderRight", "r_shoulder", 0.0),
]
_UPPER_ARM, _FOREARM, _HAND = 0.15, 0.13, 0.05
_THUMB_AXIS = np.array([0.0, 0.0, -1.0])   # the forearm link axis pointing forwards at the zero pose


def pose_skeleton(angles: np.ndarray, motors: list[str], fps: float = 30.0):
    """A Kinect v2 skeleton :class:`~rehabgp.data.recording.Recording` of the robot posed by motor angles.

    The robot as a stick figure, in its body frame (lateral left, up, forward; metres): the
    spine joints on the trunk links, the shoulders at the ``shoulder_y`` pivots, each arm
    segment along its link's axis (upper arm, forearm, then the hand), the hips beside the
    pelvis; the thumb beside the hand on the forearm frame's forward axis, and the recording's
    ``metadata["rigid_hands"]`` says the hands cannot turn on the forearms (so the thumbs tell
    ``arm_z`` where the elbow is straight). It is what the retargeting's round trip reads (the
    skeleton of a program's poses).

    :param angles: ``(T, M)`` motor degrees (pypot convention).
    :param motors: their names; motors left out stay at 0.
    """
    from rehabgp.data.recording import Recording
    from rehabgp.spaces.kinect import KINECT_V2_JOINTS
    from rehabgp_plugins.poppy_humanoid.conversion import to_sim

    poses = forward_kinematics(to_sim(np.atleast_2d(np.asarray(angles, dtype=np.float64)), list(motors)))

    def at(link: str, along: float = 0.0) -> np.ndarray:
        R, p = poses[link]
        return (p + along * R[:, :, 1]) @ BODY_FROM_WORLD.T

    P = {joint: at(link, along) for joint, link, along in _STICK}
    for s, side in (("l", "Left"), ("r", "Right")):
        P[f"Elbow{side}"] = P[f"Shoulder{side}"] + _UPPER_ARM * poses[f"{s}_upper_arm"][0][:, :, 1] @ BODY_FROM_WORLD.T
        fore = poses[f"{s}_forearm"][0][:, :, 1] @ BODY_FROM_WORLD.T
        P[f"Wrist{side}"] = P[f"Elbow{side}"] + _FOREARM * fore
        # the thumb beside the hand, on the forearm frame's forward axis (forwards at arm_z = 0)
        thumb = (poses[f"{s}_forearm"][0] @ _THUMB_AXIS) @ BODY_FROM_WORLD.T
        P[f"Hand{side}"] = P[f"Wrist{side}"] + 0.6 * _HAND * fore
        P[f"HandTip{side}"] = P[f"Wrist{side}"] + _HAND * fore
        P[f"Thumb{side}"] = P[f"Wrist{side}"] + 0.5 * _HAND * (fore + thumb)
    pelvis = at("pelvis")
    for side, x in (("Left", 1.0), ("Right", -1.0)):
        hip = pelvis + np.array([x * 0.045, -0.02, 0.0])
        P[f"Hip{side}"] = hip
        P[f"Knee{side}"] = hip + [0.0, -0.18, 0.0]
        P[f"Ankle{side}"] = hip + [0.0, -0.36, 0.0]
        P[f"Foot{side}"] = hip + [0.0, -0.36, 0.05]
    frames = np.stack([P[j] for j in KINECT_V2_JOINTS], axis=1)
    return Recording(frames, float(fps), list(KINECT_V2_JOINTS), kind="skeleton",
                     metadata={"source": "poppy_humanoid pose_skeleton", "rigid_hands": True})
