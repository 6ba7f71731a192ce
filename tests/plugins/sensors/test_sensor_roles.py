"""Every sensor names its joints for the retargeting's anatomical roles, and its KERAAL samples pair by DTW."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from rehabgp.data.loaders import load_recording
from rehabgp.robots import load_robot
from rehabgp.spaces.kinect import KinectV2Space
from rehabgp_plugins.sensors.blazepose import BlazePoseSpace
from rehabgp_plugins.sensors.openpose import OpenPoseSpace
from rehabgp_plugins.sensors.vicon import ViconSpace

KERAAL = Path(__file__).resolve().parents[3] / ".." / "shared" / "data" / "keraal"
SENSORS = {"kinect": (KinectV2Space, "Kinect", "txt"), "vicon": (ViconSpace, "Vicon", "txt"),
           "blazepose": (BlazePoseSpace, "BP", "json"), "openpose": (OpenPoseSpace, "OP", "json")}
REQUIRED = {"root", "spine_top", "shoulder_left", "elbow_left", "wrist_left", "shoulder_right", "elbow_right",
            "wrist_right"}


def _sample(modality: str, exercise: str = "CTK") -> Path:
    _, tag, ext = SENSORS[modality]
    path = KERAAL / "group3" / modality / f"G3-{tag}-{exercise}-P1T1-Unknown-C-0.{ext}"
    if not path.is_file():
        pytest.skip(f"KERAAL sample not found at {path.resolve()} (shared, read-only data)")
    return path.resolve()


@pytest.mark.parametrize("modality", sorted(SENSORS))
def test_roles_name_the_sensors_joints(modality):
    space = SENSORS[modality][0]()
    assert REQUIRED <= set(space.joint_roles)
    assert set(space.joint_roles.values()) <= set(space.joints)


@pytest.mark.parametrize("modality", sorted(SENSORS))
def test_poppy_retargets_every_sensor(modality):
    space = SENSORS[modality][0]()
    recording = load_recording(_sample(modality))
    angles = load_robot("poppy_humanoid").retarget(recording, space=space)
    assert angles.shape == (recording.n_frames, 13) and np.all(np.isfinite(angles))
    # the hide-the-face exercise raises both upper arms to about horizontal and more (an image
    # sensor sees no depth, so the elevation, not the forward angle, is what every sensor shows)
    from rehabgp_plugins.poppy_humanoid.retarget import arm_directions, chest_rotation

    chest = chest_rotation(*angles[:, :5].T)
    for side, cols in (("left", slice(5, 9)), ("right", slice(9, 13))):
        upper, _ = arm_directions(*angles[:, cols].T, chest, side)
        elevation = np.degrees(np.arccos(np.clip(-upper[:, 1], -1, 1)))
        assert elevation.max() > 70 and np.median(elevation[:10]) < 45, (modality, side)


def test_a_sensor_without_a_role_s_joint_is_one_clear_error():
    from rehabgp.errors import DataError

    recording = load_recording(_sample("kinect"))
    with pytest.raises(DataError, match=r"retargeting needs the joints \['ElbowLeft'\]"):
        trimmed = recording.__class__(np.delete(recording.frames, recording.names.index("ElbowLeft"), axis=1),
                                      recording.fps, [n for n in recording.names if n != "ElbowLeft"],
                                      kind="skeleton", metadata=dict(recording.metadata))
        load_robot("poppy_humanoid").retarget(trimmed)


@pytest.mark.parametrize("modality", ["vicon", "blazepose", "openpose"])
def test_every_sensor_pairs_with_the_programs_by_dtw(modality):
    from rehabgp.data.keraal import KeraalSource

    _sample(modality)
    source = KeraalSource(root=str(KERAAL.resolve()), modality=modality, labels=["correct"],
                          robot={"name": "poppy_humanoid"},
                          sensor={"_target_": "rehabgp.spaces.sensor.SensorSpace", "sensor": modality})
    seqs = source.sequences()
    assert {s.exercise for s in seqs} == {"CTK", "ELK", "RTK"}
    for s in seqs:
        assert s.extra["alignment"]["method"] == "dtw"
        assert s.robot.n_frames == s.human.n_frames
