"""Motor degrees (pypot) <-> URDF radians: rest poses, mirror symmetry, round trip, limits."""
from __future__ import annotations

import numpy as np
import pytest

from rehabgp_plugins.poppy_humanoid import motor_table
from rehabgp_plugins.poppy_humanoid.conversion import (URDF_SIGN_OVERRIDES, from_sim, mirror_pose, motor_limits,
                                                       to_sim, urdf_signs)

UPPER = ["abs_y", "abs_x", "abs_z", "bust_y", "bust_x", "head_z", "head_y",
         "l_shoulder_y", "l_shoulder_x", "l_arm_z", "l_elbow_y", "r_shoulder_y", "r_shoulder_x", "r_arm_z",
         "r_elbow_y"]
ALL = list(motor_table()["motors"])
MIRROR_X = np.array([-1.0, 1.0, 1.0])


def _hand(poses, side):
    R, p = poses[f"{side}_forearm"]
    return p + R @ np.array([0.0, 0.15, 0.0])     # along the forearm (its y axis)


def test_formula():
    table = motor_table()["motors"]
    u = np.array([[10.0, -20.0, 30.0, 5.0]])
    motors = ["l_shoulder_x", "r_shoulder_x", "abs_x", "l_elbow_y"]
    q = to_sim(u, motors)
    # urdf = k (u + offset): l_shoulder_x indirect, offset -90; r_shoulder_x, abs_x overridden to +1
    assert q["l_shoulder_x"][0] == pytest.approx(np.radians(-(10 - 90)))
    assert q["r_shoulder_x"][0] == pytest.approx(np.radians(+(-20 + 90)))
    assert q["abs_x"][0] == pytest.approx(np.radians(30))
    assert q["l_elbow_y"][0] == pytest.approx(np.radians(5))
    assert set(URDF_SIGN_OVERRIDES) == {"r_shoulder_x", "abs_x", "bust_x"}
    signs = urdf_signs()
    for m, v in table.items():
        expected = URDF_SIGN_OVERRIDES.get(m, 1 if v["orientation"] == "direct" else -1)
        assert signs[m] == expected


def test_round_trip_every_motor():
    rng = np.random.default_rng(1)
    lims = motor_limits()
    angles = np.stack([rng.uniform(*lims[m], size=50) for m in ALL], axis=1)
    back = from_sim(to_sim(angles, ALL), ALL)
    np.testing.assert_allclose(back, angles, atol=1e-10)
    q = {m: rng.uniform(-1, 1, 7) for m in ALL}
    again = to_sim(from_sim(q, ALL), ALL)
    for m in ALL:
        np.testing.assert_allclose(again[m], q[m], atol=1e-12)


def test_limits_are_the_raw_limits_seen_by_pypot():
    lims = motor_limits()
    assert lims["l_shoulder_x"] == (-20.0, 195.0) and lims["r_shoulder_x"] == (-195.0, 20.0)
    assert lims["l_elbow_y"] == lims["r_elbow_y"] == (-148.0, 1.0)
    assert lims["abs_y"] == (-12.0, 50.0) and lims["head_y"] == (-26.0, 25.0)
    # left and right mirror each other
    for m in ("shoulder_y", "elbow_y"):
        assert lims["l_" + m] == lims["r_" + m]
    for m in ("shoulder_x", "arm_z"):
        assert lims["l_" + m] == tuple(-v for v in reversed(lims["r_" + m]))


def test_official_zero_is_a_t_pose_and_pypot_zero_has_both_arms_down(fk):
    from rehabgp_plugins.poppy_humanoid.kinematics import forward_kinematics

    t_pose = forward_kinematics({})
    for s, sign in (("l", 1), ("r", -1)):
        shoulder, hand = t_pose[f"{s}_upper_arm"][1][0], _hand(t_pose, s)[0]
        assert sign * (hand[0] - shoulder[0]) > 0.2 and abs(hand[2] - shoulder[2]) < 0.03   # out sideways
    rest = fk(np.zeros(len(UPPER)), UPPER)
    for s in "lr":
        shoulder, hand = rest[f"{s}_upper_arm"][1][0], _hand(rest, s)[0]
        assert hand[2] < shoulder[2] - 0.25 and abs(hand[0] - shoulder[0]) < 0.02           # hanging down


def test_keraal_rest_keyframes_have_both_arms_down(keraal, poppy, fk):
    """Every KERAAL exercise starts and ends at rest: both elbows and hands below the shoulders."""
    from rehabgp_plugins.poppy_humanoid.program import load_exo

    exos = sorted((keraal / "poppyMovements" / "exo").glob("*.json"))
    assert len(exos) == 3
    for path in exos:
        rec = load_exo(path, motors=poppy.motor_names)
        for frame in (rec.frames[0], rec.frames[-1]):
            poses = fk(frame, rec.names)
            for s in "lr":
                shoulder_z = poses[f"{s}_upper_arm"][1][0][2]
                assert poses[f"{s}_forearm"][1][0][2] < shoulder_z - 0.1, (path.name, s)   # elbow down
                assert _hand(poses, s)[0][2] < shoulder_z - 0.1, (path.name, s)            # hand down
            # and the pose is nearly symmetric: the two elbows at the same height
            assert abs(poses["l_forearm"][1][0][2] - poses["r_forearm"][1][0][2]) < 0.02


def test_keraal_ecarte_bras_spreads_both_arms(keraal, poppy, fk):
    from rehabgp_plugins.poppy_humanoid.program import load_mov

    rec = load_mov(keraal / "poppyMovements" / "mov" / "ecarteBras.json", motors=poppy.motor_names)
    poses = fk(rec.frames[-1], rec.names)
    for s, sign in (("l", 1), ("r", -1)):
        shoulder, hand = poses[f"{s}_upper_arm"][1][0], _hand(poses, s)[0]
        assert sign * (hand[0] - shoulder[0]) > 0.2 and abs(hand[2] - shoulder[2]) < 0.08, s


def test_keraal_lateral_stretch_bends_away_from_the_raised_arm(keraal, poppy, fk):
    """Evidence for the abs_x/bust_x sign: left arm overhead, trunk bent to the right, hand over the head."""
    from rehabgp_plugins.poppy_humanoid.program import load_mov

    rec = load_mov(keraal / "poppyMovements" / "mov" / "etirementLatGT.json", motors=poppy.motor_names)
    bend = rec.frames[:, rec.names.index("abs_x")] + rec.frames[:, rec.names.index("bust_x")]
    k = int(np.argmax(bend))
    assert rec.frames[k, rec.names.index("l_shoulder_x")] > 150          # the left arm is overhead
    poses = fk(rec.frames[k], rec.names)
    head, hand = poses["head"][1][0], _hand(poses, "l")[0]
    assert head[0] < -0.03                      # the head leans to the robot's right (-x), away from the arm
    assert hand[2] > head[2] + 0.05 and hand[0] < head[0] + 0.02   # the left hand reaches over the head
    # with pypot's orientation for abs_x/bust_x (no override) the hand would be far out to the left
    from rehabgp_plugins.poppy_humanoid.kinematics import forward_kinematics

    q = to_sim(rec.frames[k:k + 1], rec.names)
    q["abs_x"], q["bust_x"] = -q["abs_x"], -q["bust_x"]
    assert _hand(forward_kinematics(q), "l")[0][0] > 0.15


def test_mirrored_poses_are_mirror_images(official_urdf):
    """On the official model: FK(mirror(u)) is FK(u) reflected (x -> -x), link for link."""
    import pybullet as pb

    rng = np.random.default_rng(7)
    lims = motor_limits()
    cid = pb.connect(pb.DIRECT)
    try:
        body = pb.loadURDF(str(official_urdf), useFixedBase=True, physicsClientId=cid)
        index = {pb.getJointInfo(body, i, physicsClientId=cid)[1].decode(): i
                 for i in range(pb.getNumJoints(body, physicsClientId=cid))}
        links = {pb.getJointInfo(body, i, physicsClientId=cid)[12].decode(): i for i in index.values()}

        def com(angles):
            for m, v in to_sim(angles[None], UPPER).items():
                pb.resetJointState(body, index[m], float(v[0]), physicsClientId=cid)
            # centres of mass: points on the real parts, not frame conventions
            return {n: np.array(pb.getLinkState(body, i, computeForwardKinematics=True, physicsClientId=cid)[0])
                    for n, i in links.items()}

        worst = 0.0
        for _ in range(60):
            u = np.array([rng.uniform(*lims[m]) for m in UPPER])
            a, b = com(u), com(mirror_pose(u, UPPER))
            for name, p in a.items():
                other = {"l_": "r_", "r_": "l_"}.get(name[:2], "") + name[2:] if name[:2] in ("l_", "r_") else name
                if name.startswith(("l_hip", "r_hip", "l_thigh", "r_thigh", "l_shin", "r_shin", "l_foot", "r_foot")):
                    continue
                worst = max(worst, np.linalg.norm(p * MIRROR_X - b[other]))
    finally:
        pb.disconnect(cid)
    assert worst < 0.004, worst      # the official meshes are symmetric to a few mm


def test_mirror_pose_of_keraal_symmetric_programs(keraal, poppy):
    from rehabgp_plugins.poppy_humanoid.program import load_mov

    mov = keraal / "poppyMovements" / "mov"
    a = load_mov(mov / "rotationTroncG.json", motors=poppy.motor_names)
    b = load_mov(mov / "rotationTroncGSym.json", motors=poppy.motor_names)
    n = min(a.n_frames, b.n_frames)
    mirrored = mirror_pose(a.frames[:n], a.names)
    i = a.names.index("abs_z")
    np.testing.assert_allclose(mirrored[:, i], b.frames[:n, i], atol=1.0)


def test_bad_input_is_a_data_error():
    from rehabgp.errors import DataError

    with pytest.raises(DataError, match="no motors"):
        to_sim(np.zeros((2, 1)), ["wings"])
    with pytest.raises(DataError, match="expected"):
        to_sim(np.zeros((2, 3)), ["abs_y"])
    with pytest.raises(DataError, match="without"):
        mirror_pose(np.zeros((1, 1)), ["l_elbow_y"])
