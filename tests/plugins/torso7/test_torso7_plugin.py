"""The second robot plugin, torso7: contract, retargeting, a shared model therapist -> torso7, replay."""
from __future__ import annotations

import numpy as np
import pytest

from rehabgp.data.recording import Recording
from rehabgp.testing.robot_contract import RobotPluginContract, synthetic_skeleton

FACTORY = "rehabgp_plugins.torso7:make_spec"


def _spec():
    from rehabgp.robots import load_robot, register, registered_robots

    if "torso7" not in registered_robots():      # until pyproject.toml declares the entry point
        register("torso7", FACTORY)
    return load_robot("torso7")


class TestTorso7Contract(RobotPluginContract):
    robot_name = "torso7"
    factory = FACTORY


def test_a_different_joint_set():
    spec = _spec()
    assert len(spec.motor_names) == 15 and spec.motor_names[0] == "waist_z"
    assert spec.body_parts["left_arm"] == ["l_shoulder_pitch", "l_shoulder_roll", "l_shoulder_yaw", "l_elbow",
                                           "l_wrist_yaw", "l_wrist_pitch", "l_wrist_roll"]
    assert not set(spec.motor_names) & {"abs_y", "l_shoulder_x"}


def test_shipped_urdf_is_the_generated_one():
    from rehabgp_plugins.torso7.model import generate_urdf, shipped_urdf_path

    assert shipped_urdf_path().read_text(encoding="utf-8") == generate_urdf()


def test_retargeting_reproduces_the_arm_directions():
    """Retarget a synthetic skeleton, pose the model with the result: the model's arms point like the human's."""
    from rehabgp.spaces.kinect import KinectV2Space
    from rehabgp_plugins.torso7.retarget import arm_directions

    spec = _spec()
    skel = synthetic_skeleton(40)
    A = spec.retarget(skel)
    P = KinectV2Space().body_positions(skel)
    names = skel.names
    waist = np.radians(A[:, 0])
    for s, side in (("l", "Left"), ("r", "Right")):
        q = {m: A[:, i] for i, m in enumerate(spec.motor_names) if m.startswith(s + "_")}
        dirs = arm_directions(q, s)
        c, sn = np.cos(waist), np.sin(waist)
        human = P[:, names.index(f"Elbow{side}")] - P[:, names.index(f"Shoulder{side}")]
        human /= np.linalg.norm(human, axis=1, keepdims=True)
        # torso frame -> body frame: Ry(waist)
        model = np.stack([c * dirs[:, 0, 0] + sn * dirs[:, 0, 2], dirs[:, 0, 1], -sn * dirs[:, 0, 0]
                          + c * dirs[:, 0, 2]], axis=1)
        err = np.degrees(np.arccos(np.clip(np.sum(model * human, axis=1), -1, 1)))
        assert np.median(err) < 3.0 and err.max() < 15.0, (s, np.median(err), err.max())


def test_shared_model_therapist_to_torso7_and_replay(tmp_path):
    """SHARED MODEL TEST: train a shared GP-LVM therapist -> torso7 on a synthetic exercise, predict the
    robot side from the human side, and replay the prediction on torso7.

    Needs ``rehabgp.models.SharedGPLVM`` (written by the lead); skipped while it cannot be imported.
    """
    try:
        from rehabgp.models import SharedGPLVM
    except Exception as exc:  # pragma: no cover - depends on the models package
        pytest.skip(f"rehabgp.models.SharedGPLVM is not importable yet: {exc}")
    from rehabgp.sim.replay import replay
    from rehabgp.spaces.kinect import KinectV2Space

    spec = _spec()
    skel = synthetic_skeleton(40)
    Y = KinectV2Space().encode(skel)                    # the therapist: (40, 42) body-frame features
    Z = spec.retarget(skel)                             # the robot: (40, 15) torso7 motor angles
    m = SharedGPLVM(latent_dim=2)
    m.fit({"human": Y, "robot": Z}, back_view="human", max_iter=50)
    mean, var = m.predict("robot", m.latent({"human": Y}))
    mean = np.asarray(mean, dtype=np.float64)
    assert mean.shape == Z.shape and np.all(np.isfinite(mean))
    assert np.all(np.asarray(var) >= 0)
    # the prediction follows the training motion
    assert np.corrcoef(mean[:, 1], Z[:, 1])[0, 1] > 0.8          # l_shoulder_pitch
    result = replay(Recording(spec.clip(mean), 30.0, spec.motor_names, kind="robot"), None, spec,
                    skeleton=skel, gif_path=tmp_path / "torso7.gif", report_path=tmp_path / "torso7.json",
                    render_fps=10.0, progress=False)
    assert result.gif.is_file() and result.report["robot"] == "torso7"
    assert result.report["limit_violation_count"] == 0


def test_mirror_is_the_reflected_pose():
    """The mirror map's pose is the reflection x -> -x of the original pose (link positions in PyBullet)."""
    import pybullet as pb

    spec = _spec()
    rng = np.random.default_rng(1)
    low, high = spec.limit_arrays()
    angles = rng.uniform(0.7 * low, 0.7 * high, size=(3, len(low)))
    mirrored = spec.mirror(angles, spec.motor_names)
    cid = pb.connect(pb.DIRECT)
    try:
        body = pb.loadURDF(str(spec.urdf_path), useFixedBase=True, physicsClientId=cid)
        index = {pb.getJointInfo(body, i, physicsClientId=cid)[1].decode(): i
                 for i in range(pb.getNumJoints(body, physicsClientId=cid))}
        names = {pb.getJointInfo(body, i, physicsClientId=cid)[12].decode(): i for i in index.values()}

        def links(frame):
            for motor, value in spec.to_sim(frame[None], spec.motor_names).items():
                pb.resetJointState(body, index[motor], float(value[0]), physicsClientId=cid)
            return {name: np.array(pb.getLinkState(body, i, physicsClientId=cid)[4]) for name, i in names.items()}

        for a, m in zip(angles, mirrored):
            original, image = links(a), links(m)
            for name, pos in original.items():
                other = {"l_": "r_", "r_": "l_"}.get(name[:2], "") + name[2:] if name[:2] in ("l_", "r_") else name
                np.testing.assert_allclose(image[other], pos * np.array([-1.0, 1.0, 1.0]), atol=1e-6)
    finally:
        pb.disconnect(cid)
