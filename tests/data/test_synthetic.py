"""The embedded synthetic KERAAL-like dataset: seeded, Kinect-like, paired, with meaningful errors."""
from __future__ import annotations

import numpy as np
import pytest

from rehabgp.data.datasets import SyntheticSource, select, training_arrays
from rehabgp.data.repair import missing_mask
from rehabgp.data.synthetic import (ERRORS, EXERCISES, PART_VARIABILITY, PATIENT, ROBOT_MOTORS, THERAPIST,
                                    angle_amplitudes,
                                    exercise_angles, generate_dataset, human_skeleton, minimum_jerk)
from rehabgp.spaces import KINECT_V2_JOINTS

J = {name: k for k, name in enumerate(KINECT_V2_JOINTS)}
M = {name: k for k, name in enumerate(ROBOT_MOTORS)}


@pytest.fixture(scope="module")
def full():
    """The default dataset (every exercise, every label)."""
    return generate_dataset(seed=0)


def small(seed: int):
    return generate_dataset(seed=seed, n_train_reps=1, n_test_reps=0, n_error_reps=0, n_patient_reps=1,
                            exercises=["CTK"])


def clean_frames(seq):
    subject = THERAPIST if seq.subject == "therapist" else PATIENT
    angles = exercise_angles(seq.exercise, seq.phase, seq.label, angle_amplitudes(seq.human.metadata["part_amplitudes"]))
    return human_skeleton(angles, subject)


def bone(frames, a, b):
    return np.linalg.norm(frames[:, J[a]] - frames[:, J[b]], axis=-1)


# ---------------------------------------------------------------------- seeding
def test_deterministic_for_a_seed():
    a, b = small(7), small(7)
    assert len(a.sequences) == len(b.sequences) == 3
    for s, t in zip(a.sequences, b.sequences):
        np.testing.assert_array_equal(s.human.frames, t.human.frames)
        np.testing.assert_array_equal(s.robot.frames, t.robot.frames)
        assert s.human.metadata == t.human.metadata
    for key in a.robot_demos:
        np.testing.assert_array_equal(a.robot_demos[key].frames, b.robot_demos[key].frames)


def test_different_seeds_differ():
    a, b = small(7), small(8)
    first_a, first_b = a.sequences[0], b.sequences[0]
    assert (first_a.human.n_frames != first_b.human.n_frames
            or not np.allclose(first_a.human.frames, first_b.human.frames))
    assert not np.allclose(a.robot_demos[("CTK", "correct")].frames, b.robot_demos[("CTK", "correct")].frames)



def test_variability_of_the_repetitions_is_configurable(full):
    fixed = generate_dataset(seed=0, amplitude_variability=0.0)
    amplitudes = {s.subject: set() for s in fixed.sequences}
    for s in fixed.sequences:
        amplitudes[s.subject].add(round(s.human.metadata["amplitude"], 12))
    assert amplitudes == {"therapist": {THERAPIST.amplitude}, "patient": {PATIENT.amplitude}}
    # the other draws are untouched: same durations, same phases
    assert [s.human.n_frames for s in fixed.sequences] == [s.human.n_frames for s in full.sequences]
    np.testing.assert_array_equal(fixed.sequences[4].phase, full.sequences[4].phase)
    spread = [s.human.metadata["amplitude"] for s in full.sequences if s.subject == "therapist"]
    assert 0.9 <= min(spread) < max(spread) <= 1.1 and max(spread) - min(spread) > 0.05
    nominal = generate_dataset(seed=0, duration_variability=0.0, exercises=["CTK"])
    assert {s.human.n_frames for s in nominal.sequences} == {181}  # 6 s at 30 Hz, both ends included
    source = SyntheticSource(seed=0, amplitude_variability=0.0, exercises=["CTK"])
    assert {round(s.human.metadata["amplitude"], 12) for s in source.sequences() if s.role == "therapist"} == {1.0}
    from rehabgp.errors import ConfigError

    with pytest.raises(ConfigError, match="amplitude_variability"):
        generate_dataset(seed=0, amplitude_variability=1.5)


# ---------------------------------------------------------------------- what a recording is
def test_kinect_v2_skeletons_in_metres_at_30_hz(full):
    for seq in full.sequences:
        rec = seq.human
        assert rec.kind == "skeleton" and rec.fps == 30.0
        assert rec.names == KINECT_V2_JOINTS and rec.frames.shape[1:] == (25, 3)
        tracked = ~missing_mask(rec.frames)
        root = rec.frames[tracked[:, J["SpineBase"]], J["SpineBase"]]
        assert np.all((root[:, 2] > 1.5) & (root[:, 2] < 4.0))  # metres in front of the camera
    frames = full.select(role="therapist", exercise="CTK")[0].human.frames
    ok = ~missing_mask(frames)[:, [J["ShoulderLeft"], J["ElbowLeft"]]].any(1)
    assert np.median(bone(frames[ok], "ShoulderLeft", "ElbowLeft")) == pytest.approx(0.29, abs=0.03)
    ok = ~missing_mask(frames)[:, [J["SpineBase"], J["SpineMid"]]].any(1)
    assert np.median(bone(frames[ok], "SpineBase", "SpineMid")) == pytest.approx(0.25, abs=0.03)


def test_repetitions_last_about_the_nominal_duration(full):
    durations = {"CTK": 6.0, "ELK": 8.0, "RTK": 8.0}
    lengths = {}
    for seq in full.select(role="therapist", label="correct"):
        assert 0.8 * durations[seq.exercise] <= seq.human.duration <= 1.2 * durations[seq.exercise]
        lengths.setdefault(seq.exercise, set()).add(seq.human.n_frames)
    assert all(len(v) > 1 for v in lengths.values())  # timing varies between repetitions


def test_human_and_robot_are_paired_frame_by_frame(full):
    for seq in full.sequences:
        assert seq.robot.kind == "robot" and seq.robot.names == ROBOT_MOTORS
        assert seq.robot.n_frames == seq.human.n_frames and seq.robot.fps == seq.human.fps
        assert seq.phase.shape == (seq.human.n_frames,)
        assert np.all(np.diff(seq.phase) >= 0) and seq.phase[0] == 0.0 and seq.phase[-1] == pytest.approx(1.0)
        assert seq.robot.metadata["label"] == seq.label == seq.human.metadata["label"]


def test_roles_labels_and_splits(full):
    assert set(full.exercises) == set(EXERCISES)
    for ex in EXERCISES:
        train = full.select(role="therapist", exercise=ex, split="train")
        assert sorted({s.label for s in train}) == sorted(["correct", *ERRORS[ex]])
        assert len([s for s in train if s.label == "correct"]) == 3
        assert [s.label for s in full.select(role="therapist", exercise=ex, split="test")] == ["correct"]
        patient = full.select(role="patient", exercise=ex)
        assert sorted(s.label for s in patient) == sorted(["correct", *ERRORS[ex]])
        assert all(s.human.metadata["split"] == "test" and s.subject == "patient" for s in patient)
        assert set(full.robot_demos) >= {(ex, label) for label in ["correct", *ERRORS[ex]]}


def test_kinect_like_noise_of_about_one_and_a_half_centimetres(full):
    errors = []
    for seq in full.select(exercise="ELK"):
        noisy = seq.human.frames
        ok = ~missing_mask(noisy)
        errors.append(np.linalg.norm(noisy - clean_frames(seq), axis=-1)[ok])
    errors = np.concatenate(errors)
    assert 0.01 < np.median(errors) < 0.02
    assert 0.012 < np.sqrt(np.mean(np.minimum(errors, 0.05) ** 2)) < 0.02
    assert np.max(errors) > 0.05  # occasional jitter


def test_the_noise_drifts_smoothly_with_little_frame_to_frame_jitter(full):
    # the KERAAL sample's Kinect: 1-2.5 mm of robust frame-to-frame noise on the arm joints
    arms = [J[f"{j}{s}"] for s in ("Left", "Right") for j in ("Shoulder", "Elbow", "Wrist")]
    second = []
    for seq in full.select(role="therapist"):
        frames = seq.human.frames
        ok = ~missing_mask(frames)[:, arms].any(1)
        ok = ok[2:] & ok[1:-1] & ok[:-2]
        second.append(np.abs(np.diff(frames[:, arms], n=2, axis=0))[ok])
    jitter = np.median(np.concatenate(second)) / 0.6745 / np.sqrt(6.0)  # as white noise of this sigma
    assert 0.0005 < jitter < 0.003


def test_each_part_can_get_its_own_amplitude_on_top_of_the_repetition_s(full):
    for seq in full.select(role="therapist"):
        amp, parts = seq.human.metadata["amplitude"], seq.human.metadata["part_amplitudes"]
        assert set(parts) == {"spine", "left_arm", "right_arm"}
        assert all(1.0 - PART_VARIABILITY - 1e-12 <= v / amp <= 1.0 + PART_VARIABILITY + 1e-12 for v in parts.values())
    varied = generate_dataset(seed=0, part_variability=0.25, exercises=["CTK"])
    spreads = [max(s.human.metadata["part_amplitudes"].values()) - min(s.human.metadata["part_amplitudes"].values())
               for s in varied.sequences]
    assert max(spreads) > 0.1
    for seq in generate_dataset(seed=0, part_variability=0.0, exercises=["CTK"]).sequences:
        assert set(seq.human.metadata["part_amplitudes"].values()) == {seq.human.metadata["amplitude"]}
    from rehabgp.errors import ConfigError

    with pytest.raises(ConfigError, match="part_variability"):
        generate_dataset(seed=0, part_variability=-0.1)


def test_the_robot_moves_on_the_keraal_programs_branches(full):
    ctk, elk, rtk = (clean_demo(full, ex, "correct") for ex in ("CTK", "ELK", "RTK"))
    # CTK: forearms before the face (shoulders flexed, slightly adducted), then the elbows opened sideways
    assert ctk[:, M["l_shoulder_y"]].min() < -95.0 and ctk[:, M["l_shoulder_x"]].min() < -10.0
    assert ctk[:, M["l_shoulder_x"]].max() > 70.0 and ctk[:, M["r_shoulder_x"]].min() < -70.0
    # ELK: the arm straight up over the side on shoulder_x, the humerus turned (arm_z positive on the left)
    up = elk[:, M["l_shoulder_x"]] > 170.0
    assert up.any() and np.all(elk[up, M["l_arm_z"]] > 70.0)
    assert elk[:, M["l_elbow_y"]].min() < -60.0  # the elbow folds the hand over the head
    # RTK: arms spread on the flexed branch (shoulder_y near -90, arm_z near -90 on the left), trunk turned 60
    held = (np.abs(rtk[:, M["abs_z"]]) < 1.0) & (rtk[:, M["l_shoulder_y"]] < -89.0)
    assert held.any() and np.all(np.abs(rtk[held, M["l_arm_z"]] + 90.0) < 5.0)
    assert rtk[:, M["abs_z"]].max() > 55.0 and rtk[:, M["abs_z"]].min() < -55.0


def test_untracked_joints_occur_as_zeros_over_a_full_dataset(full):
    zeros = sum(int(np.all(s.human.frames == 0.0, axis=-1).sum()) for s in full.sequences)
    assert zeros > 0
    total = sum(s.human.n_frames * 25 for s in full.sequences)
    assert zeros < 0.01 * total  # occasional


def test_robot_demonstrations_have_about_one_degree_of_noise(full):
    for demo in full.robot_demos.values():
        residual = demo.frames - demo.metadata["clean"]
        assert 0.8 < residual.std() < 1.2
        assert demo.fps == 30.0 and demo.names == ROBOT_MOTORS


def test_the_patient_is_another_morphology(full):
    t = full.select(role="therapist", exercise="CTK", split="test")[0].human.frames
    p = full.select(role="patient", exercise="CTK", label="correct")[0].human.frames

    def trunk(frames):
        ok = ~missing_mask(frames)[:, [J["SpineBase"], J["SpineMid"], J["SpineShoulder"]]].any(1)
        return np.median(bone(frames[ok], "SpineBase", "SpineMid") + bone(frames[ok], "SpineMid", "SpineShoulder"))

    assert trunk(p) / trunk(t) == pytest.approx(1.12, abs=0.06)
    assert np.abs(np.median(p[:, J["SpineBase"]], 0) - np.median(t[:, J["SpineBase"]], 0)).max() > 0.2


# ---------------------------------------------------------------------- incorrect variants
def clean_demo(full, ex, label):
    return full.robot_demos[(ex, label)].metadata["clean"]


def test_ctk_arms_not_raised_has_smaller_shoulder_flexion(full):
    good, bad = clean_demo(full, "CTK", "correct"), clean_demo(full, "CTK", "arms_not_raised")
    for motor in ("l_shoulder_y", "r_shoulder_y"):  # minus the flexion: less negative when less raised
        assert bad[:, M[motor]].min() > good[:, M[motor]].min() + 30.0
        assert good[:, M[motor]].min() < -80.0
    human_good = full.select(role="patient", exercise="CTK", label="correct")[0].human.frames
    human_bad = full.select(role="patient", exercise="CTK", label="arms_not_raised")[0].human.frames

    def hand_height(frames):
        ok = ~missing_mask(frames)[:, [J["HandLeft"], J["SpineBase"]]].any(1)
        return np.percentile(frames[ok, J["HandLeft"], 1] - frames[ok, J["SpineBase"], 1], 95)

    assert hand_height(human_bad) < hand_height(human_good) - 0.1


def test_rtk_errors(full):
    good = clean_demo(full, "RTK", "correct")
    not_raised = clean_demo(full, "RTK", "arms_not_raised")
    bent = clean_demo(full, "RTK", "arms_not_outstretched")
    assert not_raised[:, M["l_shoulder_x"]].max() < good[:, M["l_shoulder_x"]].max() - 30.0
    assert not_raised[:, M["r_shoulder_x"]].min() > good[:, M["r_shoulder_x"]].min() + 30.0  # mirrored
    spread = good[:, M["l_shoulder_x"]] > 80.0
    assert spread.any()
    assert np.all(bent[spread, M["l_elbow_y"]] < good[spread, M["l_elbow_y"]] - 50.0)  # minus the elbow flexion
    np.testing.assert_allclose(bent[:, M["abs_z"]], good[:, M["abs_z"]])  # the trunk still rotates


def test_elk_arm_not_tilted_keeps_the_trunk_straight(full):
    good, bad = clean_demo(full, "ELK", "correct"), clean_demo(full, "ELK", "arm_not_tilted")
    for motor in ("abs_x", "bust_x"):
        assert np.abs(good[:, M[motor]]).max() > 5.0
        np.testing.assert_allclose(bad[:, M[motor]], 0.0, atol=1e-9)
    assert bad[:, M["l_shoulder_x"]].max() < good[:, M["l_shoulder_x"]].max() - 30.0


# ---------------------------------------------------------------------- building blocks
def test_minimum_jerk_profile():
    t = np.linspace(0, 1, 101)
    s = minimum_jerk(t)
    assert s[0] == 0.0 and s[-1] == 1.0 and s[50] == pytest.approx(0.5)
    assert np.all(np.diff(s) >= 0)
    assert abs(s[1] - s[0]) < 1e-4 and abs(s[-1] - s[-2]) < 1e-4  # starts and stops at rest
    np.testing.assert_array_equal(minimum_jerk(np.array([-1.0, 2.0])), [0.0, 1.0])


def test_exercise_angles_start_and_end_at_rest():
    for ex in EXERCISES:
        angles = exercise_angles(ex, np.array([0.0, 1.0]))
        np.testing.assert_allclose(angles[0], angles[1])
    with pytest.raises(KeyError):
        exercise_angles("XYZ", np.array([0.0]))


def test_synthetic_source_gives_paired_training_arrays():
    from rehabgp.spaces import KinectV2Space, RobotJointSpace

    source = SyntheticSource(seed=1, n_train_reps=1, n_error_reps=0, n_test_reps=1, n_patient_reps=0,
                             exercises=["RTK"])
    assert source.exercises == ["RTK"]
    train = select(source.sequences(), role="therapist", split="train")
    assert len(train) == 1 and train[0].name.startswith("synthetic:therapist:RTK")
    H, R = training_arrays(train, KinectV2Space(), RobotJointSpace("poppy_humanoid"), stride=4)
    assert H.shape[0] == R.shape[0] == len(range(0, train[0].human.n_frames, 4))
    assert R.shape[1] == 13 and np.all(np.isfinite(H))
    assert source.ideal_robot("RTK").metadata["label"] == "correct"
    assert source.robot_demo("RTK", "arms_not_outstretched").metadata["label"] == "arms_not_outstretched"


def test_an_unknown_exercise_is_named_with_the_known_ones():
    from rehabgp.errors import ConfigError

    known = r"unknown exercises \['XYZ'\]; the synthetic data has \['CTK', 'ELK', 'RTK'\]"
    with pytest.raises(ConfigError, match=known):
        SyntheticSource(exercises=["CTK", "XYZ"])
