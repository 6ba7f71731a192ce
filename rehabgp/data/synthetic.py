"""A synthetic KERAAL-like dataset: the embedded default, so nothing needs downloading.

Three seated low-back-pain exercises, named as in KERAAL:

- ``CTK`` (exercise 1): hiding the face with both arms;
- ``ELK`` (exercise 2): lateral trunk stretch with one arm raised over the head,
  alternating sides (a repetition does the left side, then the right);
- ``RTK`` (exercise 3): trunk rotation with the arms spread, to the left then the right.

Each exercise is a list of keyframes in anatomical angles (trunk flexion, lateral tilt
and rotation; per arm shoulder flexion, abduction, humeral rotation and elbow flexion,
all in degrees) joined by minimum-jerk interpolation (:mod:`rehabgp.data.synthetic_exercises`). Human skeletons come from a
kinematic model whose bone lengths depend on the subject, in Kinect v2 joint order and
units (metres, camera frame, 30 Hz), with per-repetition amplitude (+-10%) and timing
(+-15% and a non-uniform warp) variability (both configurable), Kinect-like noise (about
1.4 cm per joint, drifting smoothly as the sensor's filtered skeleton does, with little frame-to-frame
jitter), rare glitches and occasional untracked joints reported as zeros. The robot side is
one demonstration per exercise and label in Poppy motor angles (degrees, pypot
conventions as in the KERAAL programs) with about 1 degree of recording noise. Each
human sequence is paired with the robot demonstration of its exercise and label,
time-aligned through the sequence's known phase (a perfect DTW).

Incorrect variants as in the paper: ``arms_not_raised`` (CTK and RTK), ``arm_not_tilted``
(ELK: the trunk stays straight, the arm is not taken over the head) and
``arms_not_outstretched`` (RTK: elbows bent). Everything is seeded and deterministic.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Iterable

import numpy as np

from rehabgp.data.recording import Recording
from rehabgp.data.synthetic_exercises import (ANGLES, DURATIONS, ERRORS, EXERCISES, PART_ANGLES, PART_VARIABILITY,
                                              REST, ROBOT_MOTORS, _GROUPS, angle_amplitudes, exercise_angles,
                                              minimum_jerk, robot_angles)
from rehabgp.data.synthetic_body import PATIENT, THERAPIST, Subject, _kinect_noise, human_skeleton
from rehabgp.errors import ConfigError
from rehabgp.spaces.kinect import KINECT_V2_JOINTS

__all__ = ["ANGLES", "EXERCISES", "ERRORS", "Subject", "THERAPIST", "PATIENT", "SyntheticSequence",
           "SyntheticDataset", "minimum_jerk", "exercise_angles", "human_skeleton", "robot_angles",
           "generate_dataset", "ROBOT_MOTORS", "PART_ANGLES", "PART_VARIABILITY", "angle_amplitudes", "REST",
           "DURATIONS"]

def _warp(n: int, rng: np.random.Generator) -> np.ndarray:
    """A smooth monotonic phase ``[0, 1] -> [0, 1]`` with a non-uniform speed."""
    u = np.linspace(0.0, 1.0, n)
    e1, e2 = rng.uniform(-0.15, 0.15), rng.uniform(-0.08, 0.08)
    phase = u + e1 * np.sin(2 * np.pi * u) / (2 * np.pi) + e2 * np.sin(4 * np.pi * u) / (4 * np.pi)
    return np.clip(phase, 0.0, 1.0)


@dataclass
class SyntheticSequence:
    """One human sequence, its robot counterpart (time-aligned) and what it is."""

    exercise: str
    role: str
    label: str
    subject: str
    repetition: int
    human: Recording
    robot: Recording
    phase: np.ndarray = field(repr=False)


@dataclass
class SyntheticDataset:
    """Generated sequences plus one robot demonstration per exercise and label."""

    sequences: list[SyntheticSequence]
    robot_demos: dict[tuple[str, str], Recording]
    fps: float = 30.0

    def select(self, role: str | None = None, label: str | None = None, exercise: str | None = None,
               split: str | None = None) -> list[SyntheticSequence]:
        """Sequences matching every given field (``split``: ``train`` or ``test``)."""
        out = []
        for s in self.sequences:
            if role is not None and s.role != role:
                continue
            if label is not None and s.label != label:
                continue
            if exercise is not None and s.exercise != exercise:
                continue
            if split is not None and s.human.metadata.get("split") != split:
                continue
            out.append(s)
        return out

    @property
    def exercises(self) -> list[str]:
        return list(EXERCISES)

    def ideal_robot(self, exercise: str) -> Recording:
        """The ideal (correct) robot demonstration of an exercise."""
        return self.robot_demos[(exercise, "correct")]


def _robot_demo(exercise: str, label: str, fps: float, rng: np.random.Generator, noise_deg: float) -> Recording:
    n = int(round(DURATIONS[exercise] * fps)) + 1
    phase = np.linspace(0.0, 1.0, n)
    clean = robot_angles(exercise_angles(exercise, phase, label))
    noisy = clean + rng.normal(0.0, noise_deg, size=clean.shape)
    return Recording(noisy, fps, ROBOT_MOTORS, kind="robot",
                     metadata={"exercise": exercise, "label": label, "role": "robot", "source": "synthetic",
                               "clean": clean})


def _human_sequence(exercise: str, label: str, subject: Subject, role: str, repetition: int, fps: float,
                    rng: np.random.Generator, demo: Recording, split: str, noise: bool = True,
                    amplitude_variability: float = 0.1, duration_variability: float = 0.15,
                    part_variability: float = 0.0) -> SyntheticSequence:
    # one draw each whatever the variability, so that changing one leaves the other draws as they were
    duration = DURATIONS[exercise] * float(rng.uniform(1.0 - duration_variability, 1.0 + duration_variability))
    n = int(round(duration * fps)) + 1
    phase = _warp(n, rng)
    amplitude = subject.amplitude * float(rng.uniform(1.0 - amplitude_variability, 1.0 + amplitude_variability))
    # people do not scale the whole movement alike: the trunk and each arm may get their own factor on top
    # (drawn only where asked, so that the default data set's draws are those of before the option)
    part_factors = (rng.uniform(1.0 - part_variability, 1.0 + part_variability, size=len(_GROUPS))
                    if part_variability > 0 else np.ones(len(_GROUPS)))
    part_amplitudes = {g: float(amplitude * f) for g, f in zip(_GROUPS, part_factors)}
    angles = exercise_angles(exercise, phase, label, angle_amplitudes(part_amplitudes))
    frames = human_skeleton(angles, subject)
    if noise:
        frames = _kinect_noise(frames, rng)
    meta = {"exercise": exercise, "label": label, "role": role, "subject": subject.name,
            "repetition": repetition, "source": f"synthetic:{subject.name}:{exercise}:{label}:{repetition}",
            "split": split, "amplitude": amplitude,
            "part_amplitudes": part_amplitudes}
    human = Recording(frames, fps, KINECT_V2_JOINTS, kind="skeleton", metadata=meta)
    demo_phase = np.linspace(0.0, 1.0, demo.n_frames)
    aligned = np.stack([np.interp(phase, demo_phase, demo.frames[:, m]) for m in range(demo.frames.shape[1])], 1)
    robot = Recording(aligned, fps, demo.names, kind="robot", metadata=dict(meta, role="robot"))
    return SyntheticSequence(exercise, role, label, subject.name, repetition, human, robot, phase)


def generate_dataset(seed: int = 0, n_train_reps: int = 3, n_test_reps: int = 1, n_error_reps: int = 1,
                     n_patient_reps: int = 1, fps: float = 30.0, robot_noise_deg: float = 1.0,
                     exercises: Iterable[str] | None = None, therapist: Subject = THERAPIST,
                     patient: Subject = PATIENT, amplitude_variability: float = 0.1,
                     duration_variability: float = 0.15, part_variability: float = PART_VARIABILITY) -> SyntheticDataset:
    """Generate the synthetic KERAAL-like dataset.

    Therapist: ``n_train_reps`` correct repetitions per exercise and ``n_error_reps`` of each
    error kind for training, ``n_test_reps`` held-out correct ones. Patient (other morphology
    and placement): ``n_patient_reps`` correct and incorrect repetitions of every exercise.

    :param seed: the seed of everything random.
    :param amplitude_variability: each human repetition's amplitude is its subject's times a factor
        drawn uniformly in ``1 +- amplitude_variability`` (the robot demonstration has one amplitude).
    :param duration_variability: likewise for each repetition's duration around the exercise's nominal one.
    :param part_variability: on top of that, the trunk's and each arm's movement get their own factor drawn
        in ``1 +- part_variability`` (a repetition may tilt the trunk less and raise the arm as far).
    """
    for name, value in (("amplitude_variability", amplitude_variability),
                        ("duration_variability", duration_variability), ("part_variability", part_variability)):
        if not 0.0 <= float(value) < 1.0:
            raise ConfigError(f"{name} must be in [0, 1), got {value!r}")
    var = dict(amplitude_variability=float(amplitude_variability), duration_variability=float(duration_variability),
               part_variability=float(part_variability))
    rng = np.random.default_rng(seed)
    chosen = list(exercises or EXERCISES)
    unknown = [ex for ex in chosen if ex not in EXERCISES]
    if unknown:
        raise ConfigError(f"data.exercises: unknown exercises {unknown}; the synthetic data has {list(EXERCISES)}")
    demos: dict[tuple[str, str], Recording] = {}
    for ex in chosen:
        for label in ["correct", *ERRORS[ex]]:
            demos[(ex, label)] = _robot_demo(ex, label, fps, rng, robot_noise_deg)
    seqs: list[SyntheticSequence] = []
    for ex in chosen:
        for r in range(n_train_reps):
            seqs.append(_human_sequence(ex, "correct", therapist, "therapist", r, fps, rng, demos[(ex, "correct")],
                                        "train", **var))
        for err in ERRORS[ex]:
            for r in range(n_error_reps):
                seqs.append(_human_sequence(ex, err, therapist, "therapist", r, fps, rng, demos[(ex, err)], "train",
                                            **var))
        for r in range(n_test_reps):
            seqs.append(_human_sequence(ex, "correct", therapist, "therapist", n_train_reps + r, fps, rng,
                                        demos[(ex, "correct")], "test", **var))
        for label in ["correct", *ERRORS[ex]]:
            for r in range(n_patient_reps):
                seqs.append(_human_sequence(ex, label, patient, "patient", r, fps, rng, demos[(ex, label)], "test",
                                            **var))
    return SyntheticDataset(seqs, demos, fps)
