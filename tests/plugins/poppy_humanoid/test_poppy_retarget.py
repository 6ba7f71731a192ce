"""Geometric retargeting skeleton -> Poppy motor angles: exact on the model, faithful on KERAAL and synthetic data."""
from __future__ import annotations

import numpy as np
import pytest

from rehabgp.data.recording import Recording
from rehabgp_plugins.poppy_humanoid import UPPER_BODY_MOTORS
from rehabgp_plugins.poppy_humanoid.conversion import motor_limits
from rehabgp_plugins.poppy_humanoid.retarget import (arm_directions, chest_rotation, retarget,
                                                      retarget_positions)
from rehabgp.sim.kinematics import BODY_FROM_WORLD

M = UPPER_BODY_MOTORS


def _col(A, m):
    return A[:, M.index(m)]


def _directions(A):
    """Body-frame chest rotation and per-arm (upper arm, forearm) directions of Poppy angles ``(T, 13)``."""
    C = chest_rotation(*[_col(A, m) for m in M[:5]])
    out = {}
    for s, side in (("l", "left"), ("r", "right")):
        out[s] = arm_directions(*[_col(A, f"{s}_{j}") for j in ("shoulder_y", "shoulder_x", "arm_z", "elbow_y")],
                                C, side)
    return C, out


def _angle(a, b):
    return np.degrees(np.arccos(np.clip(np.sum(a * b, axis=-1), -1, 1)))


def test_closed_form_kinematics_match_the_official_model(official_urdf):
    """The retargeting's chest and arm formulas are the official URDF's kinematics through the conversion."""
    import pybullet as pb

    from rehabgp_plugins.poppy_humanoid.conversion import to_sim

    rng = np.random.default_rng(3)
    lims = motor_limits()
    A = np.stack([rng.uniform(*lims[m], size=40) for m in M], axis=1)
    C, dirs = _directions(A)
    cid = pb.connect(pb.DIRECT)
    try:
        body = pb.loadURDF(str(official_urdf), useFixedBase=True, physicsClientId=cid)
        index = {pb.getJointInfo(body, i, physicsClientId=cid)[1].decode(): i
                 for i in range(pb.getNumJoints(body, physicsClientId=cid))}
        link = {pb.getJointInfo(body, i, physicsClientId=cid)[12].decode(): i for i in index.values()}

        def rot(name):
            q = pb.getLinkState(body, link[name], computeForwardKinematics=True, physicsClientId=cid)[5]
            return np.array(pb.getMatrixFromQuaternion(q)).reshape(3, 3)

        for m, v in to_sim(np.zeros((1, len(M))), M).items():
            pb.resetJointState(body, index[m], float(v[0]), physicsClientId=cid)
        chest0 = rot("chest")
        q = to_sim(A, M)
        for t in range(len(A)):
            for m in M:
                pb.resetJointState(body, index[m], float(q[m][t]), physicsClientId=cid)
            chest = BODY_FROM_WORLD @ rot("chest") @ chest0.T @ BODY_FROM_WORLD.T
            np.testing.assert_allclose(chest, C[t], atol=1e-6)
            for s in "lr":
                upper = BODY_FROM_WORLD @ rot(f"{s}_upper_arm")[:, 1]     # the links run along their y axes
                fore = BODY_FROM_WORLD @ rot(f"{s}_forearm")[:, 1]
                np.testing.assert_allclose(upper, dirs[s][0][t], atol=1e-6)
                np.testing.assert_allclose(fore, dirs[s][1][t], atol=1e-6)
    finally:
        pb.disconnect(cid)


def _model_skeleton(A):
    """Body-frame joint positions of a stick figure posed by Poppy angles (unit trunk, human proportions)."""
    C, dirs = _directions(A)
    T = len(A)
    top = np.einsum("tij,j->ti", C, [0.0, 1.0, 0.0])
    P = {"root": np.zeros((T, 3)), "spine_top": top}
    for s, side, sign in (("l", "left", 1.0), ("r", "right", -1.0)):
        shoulder = top + np.einsum("tij,j->ti", C, [sign * 0.35, -0.05, 0.0])
        d, f = dirs[s]
        P[f"shoulder_{side}"] = shoulder
        P[f"elbow_{side}"] = shoulder + 0.6 * d
        P[f"wrist_{side}"] = shoulder + 0.6 * d + 0.55 * f
    return P


def test_retargeting_a_posed_model_recovers_its_arm_directions():
    rng = np.random.default_rng(5)
    T = 120
    t = np.linspace(0, 1, T)[:, None]
    lims = motor_limits()
    lo = np.array([lims[m][0] for m in M])
    hi = np.array([lims[m][1] for m in M])
    a0, a1 = rng.uniform(lo * 0.6, hi * 0.6), rng.uniform(lo * 0.6, hi * 0.6)
    A = a0 + (a1 - a0) * (0.5 - 0.5 * np.cos(np.pi * t))
    # the retargeting shares flexion and bending equally between abs and bust
    for a, b in (("abs_y", "bust_y"), ("abs_x", "bust_x")):
        A[:, M.index(b)] = A[:, M.index(a)] = np.clip(A[:, M.index(a)], max(lims[a][0], lims[b][0]),
                                                      min(lims[a][1], lims[b][1]))
    for s in "lr":
        A[:, M.index(f"{s}_elbow_y")] = np.minimum(A[:, M.index(f"{s}_elbow_y")], -25.0)
    B = retarget_positions(_model_skeleton(A), M, lims)
    C1, d1 = _directions(A)
    C2, d2 = _directions(B)
    # (the trajectory solver's small smoothness penalty leaves errors of about 1e-4 degrees)
    assert np.abs(C1 - C2).max() < 1e-5
    for s in "lr":
        for k in range(2):
            assert _angle(d1[s][k], d2[s][k]).max() < 0.5, s
    # and away from the shoulder singularity the angles themselves come back
    np.testing.assert_allclose(B[:, :5], A[:, :5], atol=1e-2)
    np.testing.assert_allclose(_col(B, "l_elbow_y"), _col(A, "l_elbow_y"), atol=1e-2)


def test_retarget_respects_limits_and_order(poppy):
    from rehabgp.testing.robot_contract import synthetic_skeleton

    skel = synthetic_skeleton(30)
    A = retarget(skel)
    assert A.shape == (30, 13)
    lims = motor_limits()
    for j, m in enumerate(M):
        assert np.all(A[:, j] >= lims[m][0]) and np.all(A[:, j] <= lims[m][1])
    head = poppy.retarget(skel)                  # the spec's retargeting, head motors included
    assert head.shape == (30, 15)
    np.testing.assert_allclose(head[:, :13], A)


def test_synthetic_human_matches_its_robot_demonstration():
    """The synthetic dataset's human and robot sides are the same anatomical angles: the retargeted
    human's arms point where the robot demonstration's do."""
    from rehabgp.data.synthetic import THERAPIST, exercise_angles, human_skeleton, robot_angles
    from rehabgp.spaces.kinect import KINECT_V2_JOINTS

    for exercise in ("CTK", "ELK", "RTK"):
        angles = exercise_angles(exercise, np.linspace(0, 1, 60))
        skel = Recording(human_skeleton(angles, THERAPIST), 30.0, KINECT_V2_JOINTS, kind="skeleton")
        A, R = retarget(skel), robot_angles(angles)
        C1, d1 = _directions(A)
        C2, d2 = _directions(R)
        for s in "lr":
            err = _angle(d1[s][0], d2[s][0])
            assert np.median(err) < 8.0 and err.max() < 20.0, (exercise, s, np.median(err), err.max())
        trunk = _angle(C1[:, :, 1], C2[:, :, 1])
        assert trunk.max() < 8.0, exercise


def _resample(x, n):
    return np.interp(np.linspace(0, 1, n), np.linspace(0, 1, len(x)), x)


def _elevation(A, side):
    _, dirs = _directions(A)
    return np.degrees(np.arccos(np.clip(-dirs[side][0][:, 1], -1, 1)))


@pytest.fixture(scope="module")
def keraal_pairs(keraal):
    from rehabgp.data.kinect import load_kinect
    from rehabgp_plugins.poppy_humanoid.program import load_exo

    pairs = {}
    for ex, exo in (("CTK", "cacheTeteKine"), ("ELK", "etirementLaterauxKine"), ("RTK", "rotationTroncKine")):
        human = load_kinect(keraal / "group3" / "kinect" / f"G3-Kinect-{ex}-P1T1-Unknown-C-0.txt")
        robot = load_exo(keraal / "poppyMovements" / "exo" / f"{exo}.json", fps=6.0, motors=M)
        pairs[ex] = (retarget(human), robot.frames)
    return pairs


def test_keraal_hide_the_face_matches_the_robot_program(keraal_pairs):
    """CTK (symmetric): over normalised time the retargeted Kinect subject and the Poppy program raise,
    open and lower the arms together (Pearson r of elevation and shoulder_x)."""
    H, R = keraal_pairs["CTK"]
    for s in "lr":
        r = np.corrcoef(_elevation(H, s), _resample(_elevation(R, s), len(H)))[0, 1]
        assert r > 0.8, (s, r)
        m = f"{s}_shoulder_x"
        r = np.corrcoef(_col(H, m), _resample(_col(R, m), len(H)))[0, 1]
        assert r > 0.75, (m, r)
    # both raise the arms to the face: maximum elevation around 100-130 degrees
    assert 90 < _elevation(H, "l").max() < 150 and 90 < _elevation(R, "l").max() < 150


def test_keraal_lateral_stretch_mirrors_the_robot_program(keraal_pairs):
    """ELK: the subject faces the robot and mirrors it: their right arm and trunk bending follow the
    robot's left arm and (negated) bending."""
    H, R = keraal_pairs["ELK"]
    r_l = np.corrcoef(_elevation(H, "r"), _resample(_elevation(R, "l"), len(H)))[0, 1]
    r_r = np.corrcoef(_elevation(H, "l"), _resample(_elevation(R, "r"), len(H)))[0, 1]
    assert r_l > 0.6 and r_r > 0.6, (r_l, r_r)
    r_bend = np.corrcoef(_col(H, "abs_x"), -_resample(_col(R, "abs_x"), len(H)))[0, 1]
    assert r_bend > 0.6, r_bend


def test_keraal_trunk_rotation_mirrors_the_robot_program(keraal_pairs):
    H, R = keraal_pairs["RTK"]
    r = np.corrcoef(_col(H, "abs_z"), -_resample(_col(R, "abs_z"), len(H)))[0, 1]
    assert r > 0.5, r
    assert np.abs(_col(H, "abs_z")).max() > 12          # the subject does turn


def test_bad_skeletons_are_data_errors():
    from rehabgp.errors import DataError

    with pytest.raises(DataError, match="skeleton"):
        retarget(Recording(np.zeros((3, 2)), 30.0, ["a", "b"], kind="robot"))
    with pytest.raises(DataError, match="needs the joints"):
        retarget(Recording(np.zeros((3, 2, 3)), 30.0, ["a", "b"], kind="skeleton"))


def _bending_arm(T: int = 90) -> np.ndarray:
    """The left arm raising sideways while its elbow bends, at a constant rate (the rest of the robot still)."""
    A = np.zeros((T, len(M)))
    A[:, M.index("l_shoulder_x")] = np.linspace(10.0, 60.0, T)
    A[:, M.index("l_elbow_y")] = np.linspace(-20.0, -90.0, T)
    A[:, M.index("r_elbow_y")] = -30.0
    return A


def test_a_stretched_bone_is_a_tracking_error_the_arm_follows_its_neighbours():
    """A wrist mis-tracked for half a second (forearm folded back and 50% too long) does not move the angles."""
    from rehabgp_plugins.poppy_humanoid.retarget import bone_reliability

    A = _bending_arm()
    P = _model_skeleton(A)
    bad = np.arange(40, 55)
    d = P["elbow_left"][bad] - P["shoulder_left"][bad]
    P["wrist_left"][bad] = P["elbow_left"][bad] - 1.5 * 0.55 * d / np.linalg.norm(d, axis=1, keepdims=True)
    assert np.array_equal(np.flatnonzero(~bone_reliability(P, "left")), bad)
    assert bone_reliability(P, "right").all()
    lims = motor_limits()
    trusting = retarget_positions(P, M, lims, bone_tolerance=None)
    checked = retarget_positions(P, M, lims)
    truth = _col(A, "l_elbow_y")[bad]
    assert np.abs(_col(trusting, "l_elbow_y")[bad] - truth).max() > 60.0
    np.testing.assert_allclose(_col(checked, "l_elbow_y")[bad], truth, atol=2.0)
    np.testing.assert_allclose(_col(checked, "l_shoulder_x")[bad], _col(A, "l_shoulder_x")[bad], atol=2.0)
    # the frames around the error are as without it
    good = np.setdiff1d(np.arange(len(A)), bad)
    np.testing.assert_allclose(checked[good], retarget_positions(_model_skeleton(A), M, lims)[good], atol=1e-3)


def test_a_planar_skeleton_is_trusted_whatever_its_bone_lengths():
    """A 2-D sensor's bones shorten as they turn out of the image plane: that is the view, not an error."""
    from rehabgp_plugins.poppy_humanoid.retarget import bone_reliability

    P = {k: v.copy() for k, v in _model_skeleton(_bending_arm()).items()}
    for v in P.values():
        v[:, 2] = 0.0
    P["wrist_left"][40:55, 0] += 0.5
    assert bone_reliability(P, "left").all()
    P["wrist_left"][40:55, 2] = 0.01   # with depth the same lengths are errors
    assert not bone_reliability(P, "left")[40:55].any()
    assert bone_reliability(P, "left", tolerance=None).all()
