"""Paired datasets: human recordings with their robot counterparts, ready for training.

A source gives :class:`PairedSequence` objects (a human recording, the time-aligned
robot recording, and what they are) and the ideal robot motion of each exercise.
:func:`training_arrays` turns the selected sequences into the paired feature rows a
model is fitted on.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Iterable, Protocol

import numpy as np

from rehabgp.data.recording import Recording
from rehabgp.errors import DataError

__all__ = ["PairedSequence", "PairedSource", "SyntheticSource", "training_arrays", "select"]


@dataclass
class PairedSequence:
    """A human recording and its robot counterpart (same number of frames, or ``None``)."""

    exercise: str
    role: str
    label: str
    subject: str
    human: Recording
    robot: Recording | None
    split: str = "train"
    name: str = ""
    extra: dict[str, Any] = field(default_factory=dict)


class PairedSource(Protocol):
    """What every dataset config builds."""

    def sequences(self) -> list[PairedSequence]: ...

    def ideal_robot(self, exercise: str) -> Recording: ...

    @property
    def exercises(self) -> list[str]: ...


def select(sequences: Iterable[PairedSequence], **fields: Any) -> list[PairedSequence]:
    """Sequences whose attributes equal every given value (``None`` values are ignored)."""
    out = []
    for s in sequences:
        if all(v is None or getattr(s, k) == v for k, v in fields.items()):
            out.append(s)
    return out


class SyntheticSource:
    """The embedded default: :func:`rehabgp.data.synthetic.generate_dataset` as a paired source.

    :param seed: generator seed.
    :param n_train_reps: correct therapist repetitions per exercise for training.
    :param n_test_reps: held-out correct therapist repetitions per exercise.
    :param n_error_reps: therapist repetitions of each error kind for training.
    :param n_patient_reps: patient repetitions of each exercise and label.
    :param fps: frame rate.
    :param robot_noise_deg: recording noise of the robot demonstrations.
    :param exercises: a subset of ``CTK``, ``ELK``, ``RTK``.
    :param amplitude_variability: half-width of each human repetition's amplitude factor around 1.
    :param duration_variability: half-width of each human repetition's duration factor around 1.
    :param part_variability: half-width of the trunk's and each arm's own amplitude factor, on top.
    """

    def __init__(self, seed: int = 0, n_train_reps: int = 3, n_test_reps: int = 1, n_error_reps: int = 1,
                 n_patient_reps: int = 1, fps: float = 30.0, robot_noise_deg: float = 1.0,
                 exercises: list[str] | None = None, amplitude_variability: float = 0.1,
                 duration_variability: float = 0.15, part_variability: float = 0.0):
        from rehabgp.data.synthetic import generate_dataset

        self.dataset = generate_dataset(seed=seed, n_train_reps=n_train_reps, n_test_reps=n_test_reps,
                                        n_error_reps=n_error_reps, n_patient_reps=n_patient_reps, fps=fps,
                                        robot_noise_deg=robot_noise_deg, exercises=exercises,
                                        amplitude_variability=amplitude_variability,
                                        duration_variability=duration_variability,
                                        part_variability=part_variability)
        self._sequences = [
            PairedSequence(s.exercise, s.role, s.label, s.subject, s.human, s.robot,
                           split=s.human.metadata["split"], name=s.human.metadata["source"])
            for s in self.dataset.sequences
        ]

    def sequences(self) -> list[PairedSequence]:
        return list(self._sequences)

    def ideal_robot(self, exercise: str) -> Recording:
        return self.dataset.ideal_robot(exercise)

    def robot_demo(self, exercise: str, label: str) -> Recording:
        return self.dataset.robot_demos[(exercise, label)]

    @property
    def exercises(self) -> list[str]:
        return list(dict.fromkeys(s.exercise for s in self._sequences))


def training_arrays(sequences: Iterable[PairedSequence], human_space: Any, robot_space: Any, stride: int = 1
                    ) -> tuple[np.ndarray, np.ndarray]:
    """Stacked paired rows ``(human features (N, D_h), robot angles (N, D_r))``, every ``stride``-th frame."""
    H, R = [], []
    for s in sequences:
        if s.robot is None:
            continue
        h = human_space.encode(s.human)
        r = robot_space.encode(s.robot)
        if h.shape[0] != r.shape[0]:
            raise DataError(f"sequence {s.name or s.exercise}: {h.shape[0]} human frames but {r.shape[0]} robot "
                            "frames; align them first")
        H.append(h[::stride])
        R.append(r[::stride])
    if not H:
        raise DataError("no paired sequences to train on (check the dataset's roles, labels and robot files)")
    return np.concatenate(H), np.concatenate(R)
