"""Sensor observation spaces: joint maps, view and scale invariance, loaders, registration."""
from __future__ import annotations

from dataclasses import replace
from importlib import metadata
from pathlib import Path

import numpy as np
import pytest

from rehabgp.data.recording import Recording
from rehabgp.spaces.kinect import KinectV2Space
from rehabgp.spaces.skeleton import SkeletonSpace
from rehabgp_plugins.sensors import BlazePoseSpace, OpenPoseSpace, ViconSpace
from rehabgp_plugins.sensors import blazepose as bp_module, openpose as op_module, vicon as vicon_module
from rehabgp_plugins.sensors._derived import with_midpoints

KERAAL = Path(__file__).resolve().parents[3] / ".." / "shared" / "data" / "keraal"
SAMPLES = {
    ViconSpace: KERAAL / "group3" / "vicon" / "G3-Vicon-CTK-P1T1-Unknown-E1B1-0.txt",
    BlazePoseSpace: KERAAL / "group3" / "blazepose" / "G3-BP-RTK-P1T1-Unknown-C-0.json",
    OpenPoseSpace: KERAAL / "group3" / "openpose" / "G3-OP-RTK-P1T1-Unknown-C-0.json",
}
ENTRY_POINTS = {
    "vicon": "rehabgp_plugins.sensors.vicon:ViconSpace",
    "blazepose": "rehabgp_plugins.sensors.blazepose:BlazePoseSpace",
    "openpose": "rehabgp_plugins.sensors.openpose:OpenPoseSpace",
}
SPACES = [ViconSpace, BlazePoseSpace, OpenPoseSpace]


def sensor_joints(space: SkeletonSpace) -> list[str]:
    derived = getattr(space, "midpoints", {})
    return [j for j in space.joints if j not in derived]


def recording_for(cls) -> Recording:
    """The real sample when present, else a smooth synthetic skeleton in the sensor's joint map."""
    if SAMPLES[cls].exists():
        return cls.load(SAMPLES[cls])
    space = cls()
    joints = sensor_joints(space)
    rng = np.random.default_rng(1)
    base = rng.uniform(-0.5, 0.5, size=(1, len(joints), 3))
    t = np.arange(60)[:, None, None] / 30.0
    frames = base + 0.05 * np.sin(2 * np.pi * t + rng.uniform(0, 6, size=(1, len(joints), 3)))
    return Recording(frames, 30.0, joints)


def rotation_about(axis: np.ndarray, angle: float) -> np.ndarray:
    axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k


@pytest.mark.parametrize("cls", SPACES)
def test_joint_maps(cls):
    space = cls()
    kinect = KinectV2Space()
    assert set(space.joint_parts) == set(kinect.joint_parts) == {"left_arm", "right_arm", "spine"}
    for part, joints in space.joint_parts.items():
        assert set(joints) <= set(space.feature_joints), part
    cols = space.part_columns(space.joint_parts)
    assert all(len(c) == 3 * len(space.joint_parts[p]) for p, c in cols.items())
    assert space.root not in space.feature_joints
    assert np.isclose(np.linalg.norm(space.up), 1.0)
    assert space.dim == 3 * len(space.feature_joints)


@pytest.mark.parametrize("cls, up", [(ViconSpace, (0, 0, 1)), (BlazePoseSpace, (0, -1, 0)),
                                     (OpenPoseSpace, (0, -1, 0))])
def test_up_axes(cls, up):
    assert tuple(cls().up) == up


@pytest.mark.parametrize("cls", SPACES)
@pytest.mark.parametrize("angle, scale", [(0.7, 1.0), (-2.3, 1.8), (np.pi, 0.4)])
def test_features_invariant_to_rotation_about_the_vertical_and_to_scale(cls, angle, scale):
    space = cls()
    rec = recording_for(cls)
    features = space.encode(rec)
    assert features.shape == (rec.n_frames, space.dim) and np.all(np.isfinite(features))
    R = rotation_about(space.up, angle)
    shift = np.array([0.3, -0.2, 1.1])
    moved = replace(rec, frames=scale * np.einsum("ij,tkj->tki", R, rec.frames) + shift,
                    metadata=dict(rec.metadata))
    assert not np.allclose(moved.frames, rec.frames)
    assert np.allclose(space.encode(moved), features, atol=1e-9)


@pytest.mark.parametrize("cls", SPACES)
def test_features_change_with_a_tilt(cls):
    """A rotation about a horizontal axis is not an invariance: the spaces keep trunk flexion."""
    space = cls()
    rec = recording_for(cls)
    horizontal = np.cross(space.up, [1.0, 0.0, 0.0] if abs(space.up[0]) < 0.9 else [0.0, 1.0, 0.0])
    R = rotation_about(horizontal, 0.5)
    tilted = replace(rec, frames=np.einsum("ij,tkj->tki", R, rec.frames), metadata=dict(rec.metadata))
    assert not np.allclose(space.encode(tilted), space.encode(rec), atol=1e-3)


@pytest.mark.parametrize("cls, module", [(ViconSpace, vicon_module), (BlazePoseSpace, bp_module),
                                         (OpenPoseSpace, op_module)])
def test_load_points_at_the_loader(cls, module):
    if not SAMPLES[cls].exists():
        pytest.skip(f"KERAAL sample {SAMPLES[cls]} absent (shared data folder)")
    rec = cls.load(SAMPLES[cls])
    assert rec.kind == "skeleton" and set(sensor_joints(cls())) == set(rec.names)
    assert np.array_equal(module.load(SAMPLES[cls]).frames, rec.frames)


@pytest.mark.parametrize("cls", [BlazePoseSpace, OpenPoseSpace])
def test_derived_joints(cls):
    space = cls()
    rec = recording_for(cls)
    augmented = with_midpoints(rec, space.midpoints)
    for name, (a, b) in space.midpoints.items():
        assert np.allclose(augmented.frames[:, augmented.index(name)],
                           (rec.frames[:, rec.index(a)] + rec.frames[:, rec.index(b)]) / 2)
    assert np.allclose(space.encode(augmented), space.encode(rec))
    assert with_midpoints(augmented, space.midpoints) is augmented


@pytest.mark.parametrize("cls, head, left_shoulder", [(ViconSpace, "Head", "LeftShoulder"),
                                                       (BlazePoseSpace, "Nose", "Left_shoulder"),
                                                       (OpenPoseSpace, "Nose", "lShoulder")])
def test_sample_body_frame_is_upright_and_left_is_left(cls, head, left_shoulder):
    if not SAMPLES[cls].exists():
        pytest.skip(f"KERAAL sample {SAMPLES[cls]} absent (shared data folder)")
    space = cls()
    rec = with_midpoints(cls.load(SAMPLES[cls]), getattr(space, "midpoints", {}))
    local = space.body_positions(rec)
    assert np.median(local[:, rec.index(head), 1]) > 1.0  # above the root by more than a trunk length
    assert np.median(local[:, rec.index(left_shoulder), 0]) > 0.1  # the subject's left is +lateral


@pytest.mark.parametrize("name, target", sorted(ENTRY_POINTS.items()))
def test_entry_points(name, target):
    eps = {ep.name: ep for ep in metadata.entry_points(group="rehabgp.spaces")}
    if name not in eps:
        pytest.skip(f"entry point {name} = {target!r} not registered yet (pyproject is the lead's)")
    assert eps[name].value == target
    from rehabgp.spaces import load_space

    assert isinstance(load_space(name), SkeletonSpace)
