"""The Kinect v2 skeleton space: the shared contract, view invariance and what stays observable."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from rehabgp.testing.space_contract import ObservationSpaceContract

from rehabgp.data.recording import Recording
from rehabgp.data.synthetic import REST, THERAPIST, Subject, exercise_angles, human_skeleton
from rehabgp.data.synthetic_exercises import _I
from rehabgp.errors import ConfigError, DataError
from rehabgp.spaces import KINECT_V2_JOINTS, KinectV2Space


def skeleton(exercise: str = "ELK", n: int = 40, subject: Subject = THERAPIST, noise: float = 0.0,
             seed: int = 0) -> Recording:
    frames = human_skeleton(exercise_angles(exercise, np.linspace(0.0, 1.0, n)), subject)
    if noise:
        frames = frames + np.random.default_rng(seed).normal(0.0, noise, frames.shape)
    return Recording(frames, 30.0, KINECT_V2_JOINTS, kind="skeleton", metadata={"source": "synthetic"})


def pose(n: int = 5, **angles: float) -> np.ndarray:
    """``(n, 11)`` anatomical angles: the rest pose with some angles changed."""
    row = np.array([REST[a] for a in _I], dtype=np.float64)
    for name, value in angles.items():
        row[_I[name]] = value
    return np.tile(row, (n, 1))


def yaw(frames: np.ndarray, degrees: float, about=(0.3, 0.0, 2.0)) -> np.ndarray:
    """Rotate every point about the camera's vertical (y) axis through the point ``about``."""
    a = np.deg2rad(degrees)
    R = np.array([[np.cos(a), 0.0, np.sin(a)], [0.0, 1.0, 0.0], [-np.sin(a), 0.0, np.cos(a)]])
    c = np.asarray(about)
    return (frames - c) @ R.T + c


def column(space: KinectV2Space, feature: str) -> int:
    return space.feature_names.index(feature)


class TestKinectV2Contract(ObservationSpaceContract):
    def make_space(self):
        return KinectV2Space()

    def make_recording(self):
        return skeleton(noise=0.009)

    def test_decoded_skeleton_encodes_back_once_moved_off_the_origin(self):
        """What the contract asks, with the decoded skeleton placed in front of the camera."""
        space = self.make_space()
        features = space.encode(self.make_recording())
        decoded = space.decode(features)
        assert decoded.kind == "skeleton" and decoded.names[0] == space.root
        moved = replace(decoded, frames=decoded.frames + np.array([0.1, -0.2, 2.0]))
        np.testing.assert_allclose(space.encode(moved), features, rtol=0, atol=1e-9)


class TestKinectV2ContractCustomJoints(ObservationSpaceContract):
    def make_space(self):
        return KinectV2Space(feature_joints=["SpineMid", "SpineShoulder", "Neck", "Head", "ShoulderLeft",
                                             "ShoulderRight", "HipLeft", "HipRight", "KneeLeft", "KneeRight"])

    def make_recording(self):
        return skeleton("CTK", noise=0.009, seed=3)



class TestKinectV2ContractSmoothed(ObservationSpaceContract):
    def make_space(self):
        return KinectV2Space(smoothing=0.07)

    def make_recording(self):
        return skeleton("RTK", n=90, noise=0.009, seed=5)


# ---------------------------------------------------------------------- temporal smoothing
def test_smoothing_brings_noisy_features_closer_to_the_clean_ones():
    clean = skeleton("RTK", n=240)
    noisy = skeleton("RTK", n=240, noise=0.009, seed=1)
    truth = KinectV2Space().encode(clean)
    raw = KinectV2Space().encode(noisy)
    smoothed = KinectV2Space(smoothing=2 / 30).encode(noisy)
    err = lambda f: float(np.sqrt(np.mean((f - truth) ** 2)))  # noqa: E731
    assert smoothed.shape == raw.shape
    assert err(smoothed) < 0.6 * err(raw)
    np.testing.assert_array_equal(KinectV2Space(smoothing=None).encode(noisy), raw)
    np.testing.assert_array_equal(KinectV2Space(smoothing=0).encode(noisy), raw)


def test_smoothing_is_in_seconds_whatever_the_frame_rate():
    slow = skeleton("ELK", n=120, noise=0.009, seed=2)
    # the same movement at twice the rate: smoothing over the same time span leaves it as smooth
    fast = skeleton("ELK", n=239, noise=0.009, seed=2)
    fast = replace(fast, fps=60.0)
    space = KinectV2Space(smoothing=0.1)
    roughness = lambda f: float(np.abs(np.diff(f, n=2, axis=0)).mean())  # noqa: E731
    # per second of movement: second differences scale with the squared step
    assert roughness(space.encode(fast)) * 4 == pytest.approx(roughness(space.encode(slow)), rel=0.35)


@pytest.mark.parametrize("bad", [-0.1, "0.1", True, float("nan"), float("inf")])
def test_smoothing_must_be_a_finite_non_negative_duration(bad):
    with pytest.raises(ConfigError, match="smoothing"):
        KinectV2Space(smoothing=bad)


def test_smoothing_accepts_any_real_number():
    assert KinectV2Space(smoothing=np.float32(0.05)).smoothing == pytest.approx(0.05)


# ---------------------------------------------------------------------- invariances
@pytest.fixture(scope="module")
def space():
    return KinectV2Space()


@pytest.fixture(scope="module")
def recording():
    return skeleton(noise=0.009)


@pytest.mark.parametrize("degrees", [-70.0, -15.0, 30.0, 90.0, 180.0])
def test_features_are_invariant_to_turning_about_the_vertical(space, recording, degrees):
    turned = replace(recording, frames=yaw(recording.frames, degrees))
    np.testing.assert_allclose(space.encode(turned), space.encode(recording), rtol=0, atol=1e-9)


def test_features_are_invariant_to_translation_and_scale(space, recording):
    moved = replace(recording, frames=1.37 * recording.frames + np.array([0.4, -0.2, 1.1]))
    np.testing.assert_allclose(space.encode(moved), space.encode(recording), rtol=0, atol=1e-9)
    smaller = replace(recording, frames=0.6 * yaw(recording.frames, 40.0) - np.array([1.0, 0.0, -0.5]))
    np.testing.assert_allclose(space.encode(smaller), space.encode(recording), rtol=0, atol=1e-9)


def test_subject_placement_does_not_change_the_features(space):
    here = skeleton("RTK", subject=THERAPIST)
    there = skeleton("RTK", subject=replace(THERAPIST, yaw=-40.0, position=(-0.6, 0.1, 3.3)))
    assert not np.allclose(here.frames, there.frames)
    np.testing.assert_allclose(space.encode(there), space.encode(here), rtol=0, atol=1e-9)


def test_features_are_in_the_body_frame_relative_to_the_pelvis(space):
    features = space.encode(skeleton("CTK", n=10))
    # the body frame: x to the subject's left, y up, z forward, in trunk lengths
    assert np.all(features[:, column(space, "HipLeft.x")] > 0)
    assert np.all(features[:, column(space, "HipRight.x")] < 0)
    np.testing.assert_allclose(features[:, column(space, "HipLeft.z")], 0.0, atol=1e-9)
    assert np.all(features[:, column(space, "SpineShoulder.y")] > 0.9)  # the spine is most of the trunk length
    assert np.all(features[:, column(space, "Head.y")] > features[:, column(space, "Neck.y")])


def test_pitching_the_camera_changes_the_features(space, recording):
    """Only rotations about the sensor's vertical are factored out: the vertical itself is kept."""
    a = np.deg2rad(25.0)
    R = np.array([[1.0, 0.0, 0.0], [0.0, np.cos(a), -np.sin(a)], [0.0, np.sin(a), np.cos(a)]])
    pitched = replace(recording, frames=recording.frames @ R.T)
    assert np.abs(space.encode(pitched) - space.encode(recording)).max() > 0.05


# ---------------------------------------------------------------------- observability
@pytest.mark.parametrize("change, feature, sign", [
    ({"trunk_flex": 30.0}, "SpineShoulder.z", +1),    # leaning forward
    ({"trunk_tilt": 20.0}, "SpineShoulder.x", -1),    # leaning to the right
    ({"trunk_tilt": -20.0}, "SpineShoulder.x", +1),   # leaning to the left
    ({"trunk_rot": 35.0}, "ShoulderLeft.z", -1),      # the left shoulder turns back
    ({"trunk_rot": -35.0}, "ShoulderLeft.z", +1),
])
def test_trunk_motion_relative_to_the_pelvis_stays_observable(space, change, feature, sign):
    arms = dict(l_flex=60.0, l_abd=20.0, l_elbow=30.0, r_flex=45.0, r_abd=10.0, r_elbow=60.0)
    upright = space.encode(Recording(human_skeleton(pose(**arms), THERAPIST), 30.0, KINECT_V2_JOINTS))
    moved = space.encode(Recording(human_skeleton(pose(**arms, **change), THERAPIST), 30.0, KINECT_V2_JOINTS))
    spine = space.columns(space.joint_parts["spine"])
    assert np.abs(moved[:, spine] - upright[:, spine]).max() > 0.1
    delta = moved[:, column(space, feature)] - upright[:, column(space, feature)]
    assert np.all(sign * delta > 0.05)


def test_different_poses_give_different_features(space):
    rest = space.encode(Recording(human_skeleton(pose(), THERAPIST), 30.0, KINECT_V2_JOINTS))
    raised = space.encode(Recording(human_skeleton(pose(l_flex=150.0), THERAPIST), 30.0, KINECT_V2_JOINTS))
    left = space.columns(space.joint_parts["left_arm"])
    right = space.columns(space.joint_parts["right_arm"])
    assert np.abs(raised[:, left] - rest[:, left]).max() > 0.3
    np.testing.assert_allclose(raised[:, right], rest[:, right], atol=1e-9)
    hand_y = column(space, "HandLeft.y")
    assert np.all(raised[:, hand_y] > rest[:, hand_y])


# ---------------------------------------------------------------------- untracked joints
def test_untracked_zero_joints_are_repaired(space):
    clean = skeleton(n=240)  # the pace of a real repetition (8 s at 30 Hz)
    frames = clean.frames.copy()
    hand = KINECT_V2_JOINTS.index("HandLeft")
    elbow = KINECT_V2_JOINTS.index("ElbowRight")
    root = KINECT_V2_JOINTS.index("SpineBase")
    frames[60:64, hand] = 0.0  # while the arm is held over the head
    frames[0:2, elbow] = 0.0  # a gap at the start
    frames[25, root] = 0.0  # even the root
    broken = replace(clean, frames=frames)
    features = space.encode(broken)
    expected = space.encode(clean)
    assert features.shape == expected.shape
    assert np.all(np.isfinite(features))
    untouched = np.r_[30:55, 70:240]
    np.testing.assert_allclose(features[untouched], expected[untouched], atol=1e-9)
    assert np.abs(features - expected).max() < 0.1  # short gaps in slow motion: close to the truth
    # an untreated zero joint would sit at the camera, metres away from the body
    assert np.abs(features[60:64, space.columns(["HandLeft"])]).max() < 3.0
    np.testing.assert_array_equal(broken.frames[60:64, hand], 0.0)  # the recording itself is left alone


def test_nan_joints_are_repaired(space):
    clean = skeleton(n=160)
    frames = clean.frames.copy()
    frames[25:27, KINECT_V2_JOINTS.index("WristLeft")] = np.nan
    features = space.encode(replace(clean, frames=frames))
    assert np.all(np.isfinite(features))
    assert np.abs(features - space.encode(clean)).max() < 0.05


# ---------------------------------------------------------------------- errors
def test_recordings_it_cannot_encode(space, recording):
    with pytest.raises(DataError):
        space.encode(recording.select([j for j in KINECT_V2_JOINTS if j != "HipLeft"]))
    with pytest.raises(DataError):
        space.encode(Recording(np.zeros((3, 2)), 30.0, ["a", "b"], kind="robot"))
    frames = recording.frames.copy()
    frames[:, KINECT_V2_JOINTS.index("HipLeft")] = frames[:, KINECT_V2_JOINTS.index("HipRight")]
    with pytest.raises(DataError, match="hips"):
        space.encode(replace(recording, frames=frames))


def test_a_recording_of_no_frames_says_so(space, recording):
    """Zero frames: no body scale to measure, said as such (was: a warning and 'the trunk's joints are too far
    apart'); with a given scale, no rows."""
    import warnings

    empty = recording.slice(0, 0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(DataError, match="no frames"):
            space.encode(empty)
    assert space.encode(empty, scale=0.5).shape == (0, space.dim)


def test_joint_order_of_the_recording_does_not_matter(space, recording):
    shuffled = recording.select(list(reversed(KINECT_V2_JOINTS)))
    np.testing.assert_allclose(space.encode(shuffled), space.encode(recording), rtol=0, atol=1e-12)


def test_space_without_arm_features_encodes_a_recording_without_arms():
    joints = ["SpineMid", "SpineShoulder", "Neck", "Head", "ShoulderLeft", "ShoulderRight", "HipLeft", "HipRight"]
    space = KinectV2Space(feature_joints=joints)
    recording = skeleton(n=20).select(["SpineBase", *joints])
    assert space.encode(recording).shape == (20, space.dim)


def test_a_trunk_that_cannot_be_measured_names_the_file():
    import numpy as np
    import pytest

    from rehabgp.data.recording import Recording
    from rehabgp.errors import DataError
    from rehabgp.spaces.kinect import KINECT_V2_JOINTS, KinectV2Space

    rng = np.random.default_rng(0)
    frames = rng.normal(scale=1e307, size=(12, len(KINECT_V2_JOINTS), 3))  # overflows when bone lengths are summed
    rec = Recording(frames, 30.0, list(KINECT_V2_JOINTS), metadata={"source": "huge.txt"})
    with pytest.raises(DataError, match="huge.txt: the trunk's joints are too far apart"):
        KinectV2Space().encode(rec)
    still = Recording(np.zeros((12, len(KINECT_V2_JOINTS), 3)) + 1.0, 30.0, list(KINECT_V2_JOINTS),
                      metadata={"source": "still.txt"})
    with pytest.raises(DataError, match="still.txt: trunk length is zero"):
        KinectV2Space().encode(still)
