"""Labelled repetitions for movement assessment, on the synthetic KERAAL-like exercises.

Each case is one human repetition whose error, affected body parts and time span are known:
the correct movement, or an error kind of the exercise (:data:`~rehabgp.data.synthetic.ERRORS`,
the ones the training data hold examples of, plus :data:`EXTRA_ERRORS`, which they do not)
applied with a *severity* (the fraction of the kind's full deviation: small ones included),
to a subset of the body parts the kind concerns (errors confined to one part) and over all of
the repetition or a phase window only (a smooth ramp in and out).

The truth of a case: ``parts`` (the affected parts, named as the default body parts of the
model: ``left_arm``, ``right_arm``, ``spine``) and ``mask`` (the frames where the applied
deviation reaches half its peak, the error's time span).

Everything draws from its own seeded stream (``seed`` and a fixed salt), so the training
dataset of :func:`~rehabgp.data.synthetic.generate_dataset` draws exactly as without it.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Iterable, Sequence

import numpy as np

from rehabgp.data.recording import Recording
from rehabgp.data.synthetic import (ANGLES, DURATIONS, ERRORS, EXERCISES, PART_ANGLES, REST, THERAPIST, Subject,
                                    _kinect_noise, _warp, exercise_angles, human_skeleton)
from rehabgp.errors import ConfigError
from rehabgp.spaces.kinect import KINECT_V2_JOINTS

__all__ = ["PART_ANGLES", "EXTRA_ERRORS", "AssessmentCase", "error_angles", "excess_deviation",
           "generate_assessment_set", "error_repetitions"]

#: error kinds the training data has no example of: ``{exercise: {kind: {angle: factor of the movement}}}``
EXTRA_ERRORS: dict[str, dict[str, dict[str, float]]] = {"RTK": {"trunk_not_rotated": {"trunk_rot": 0.3}},
                                                        "CTK": {"trunk_bent": {"trunk_flex": 4.0}}}
_SALT = 15_015  # the assessment stream's salt: generate_dataset's draws stay untouched


@dataclass
class AssessmentCase:
    """One labelled repetition.

    :ivar label: ``"correct"`` or the error kind.
    :ivar parts: the body parts the applied error concerns (empty when correct).
    :ivar severity: the fraction of the kind's full deviation applied (0 when correct).
    :ivar window: the phase window of the error (``(0, 1)``: the whole repetition).
    :ivar mask: ``(T,)`` bool, the frames of the error's time span.
    :ivar known: whether the training data hold examples of this error kind.
    :ivar excess_deg: degrees by which its angles lie outside the correct repetitions' amplitude spread
        (:func:`excess_deviation`; 0 when correct).
    """

    exercise: str
    label: str
    parts: list[str]
    severity: float
    window: tuple[float, float]
    human: Recording
    mask: np.ndarray = field(repr=False)
    known: bool = True
    excess_deg: float = 0.0

    @property
    def name(self) -> str:
        return str(self.human.metadata["source"])


def _extra_angles(exercise: str, kind: str, phase: np.ndarray, amplitude: float) -> np.ndarray:
    correct = exercise_angles(exercise, phase, "correct", amplitude)
    rest = np.array([REST[a] for a in ANGLES])
    out = correct.copy()
    for angle, factor in EXTRA_ERRORS[exercise][kind].items():
        i = ANGLES.index(angle)
        out[:, i] = rest[i] + factor * (correct[:, i] - rest[i])
    return out


def error_angles(exercise: str, phase: np.ndarray, kind: str, severity: float = 1.0,
                 parts: Sequence[str] | None = None, window: tuple[float, float] = (0.0, 1.0),
                 amplitude: float = 1.0, ramp: float = 0.05) -> tuple[np.ndarray, np.ndarray]:
    """Anatomical angles ``(T, 11)`` of a repetition with an error, and the deviation applied ``(T, 11)``.

    :param kind: an error kind of the exercise (``ERRORS`` or ``EXTRA_ERRORS``).
    :param severity: fraction of the kind's deviation from the correct movement.
    :param parts: the body parts it is applied to (default: all).
    :param window: the phase window it is applied in, ramped in and out over ``ramp``.
    """
    correct = exercise_angles(exercise, phase, "correct", amplitude)
    if kind in EXTRA_ERRORS.get(exercise, {}):
        wrong = _extra_angles(exercise, kind, phase, amplitude)
    elif kind in ERRORS.get(exercise, []):
        wrong = exercise_angles(exercise, phase, kind, amplitude)
    else:
        raise ConfigError(f"{exercise} has no error kind {kind!r} (has {ERRORS.get(exercise, [])} and "
                          f"{sorted(EXTRA_ERRORS.get(exercise, {}))})")
    chosen = list(parts) if parts is not None else list(PART_ANGLES)
    columns = np.zeros(len(ANGLES))
    for part in chosen:
        columns[[ANGLES.index(a) for a in PART_ANGLES[part]]] = 1.0
    lo, hi = window
    phase = np.asarray(phase, dtype=np.float64)
    up = np.clip((phase - lo) / ramp + 0.5, 0.0, 1.0) if lo > 0 else np.ones_like(phase)
    down = np.clip((hi - phase) / ramp + 0.5, 0.0, 1.0) if hi < 1 else np.ones_like(phase)
    weight = np.minimum(up, down)[:, None]
    deviation = float(severity) * weight * columns * (wrong - correct)
    return correct + deviation, deviation


def excess_deviation(exercise: str, phase: np.ndarray, angles: np.ndarray, low: float, high: float,
                     steps: int = 41) -> float:
    """Degrees by which a repetition's angles lie outside the correct repetitions' natural spread.

    The least, over correct repetitions of the same timing and any amplitude in ``[low, high]`` (the
    spread the generator draws correct repetitions from), of the largest absolute angle difference:
    an error whose excess is about the sensor's noise cannot be told from a correct repetition by
    any score, whatever the model.
    """
    return float(min(np.abs(angles - exercise_angles(exercise, phase, "correct", a)).max()
                     for a in np.linspace(low, high, steps)))


def _affected(deviation: np.ndarray, threshold_deg: float = 1.0) -> list[str]:
    peak = np.abs(deviation).max(axis=0)
    return [p for p, angles in PART_ANGLES.items() if max(peak[ANGLES.index(a)] for a in angles) > threshold_deg]


def _variants(exercise: str, kind: str) -> list[tuple[list[str] | None, tuple[float, float]]]:
    """Whole error, each affected part alone, and the error in one half of the movement only."""
    phase = np.linspace(0, 1, 200)
    _, dev = error_angles(exercise, phase, kind)
    parts = _affected(dev)
    out: list[tuple[list[str] | None, tuple[float, float]]] = [(None, (0.0, 1.0))]
    if len(parts) > 1:
        out += [([p], (0.0, 1.0)) for p in parts]
    out += [(None, (0.0, 0.5)), (None, (0.5, 1.0))]
    return out


def error_repetitions(exercise: str, label: str, n: int, subject: Subject = THERAPIST, seed: int = 0,
                      severity: float = 1.0, **options: float) -> list[AssessmentCase]:
    """``n`` repetitions of one label (``"correct"`` or an error kind, whole and on every part it concerns)."""
    cases = generate_assessment_set(seed=seed, n_correct=n if label == "correct" else 0,
                                    severities=(severity,) * (0 if label == "correct" else n),
                                    exercises=[exercise], subject=subject, extra_errors=label != "correct", **options)
    return [c for c in cases if c.label == label and c.window == (0.0, 1.0) and "all" in c.name.split(":")]


def generate_assessment_set(seed: int = 0, n_correct: int = 4, severities: Sequence[float] = (0.3, 0.6, 1.0),
                            exercises: Iterable[str] | None = None, subject: Subject = THERAPIST,
                            fps: float = 30.0, extra_errors: bool = True, noise: bool = True,
                            amplitude_variability: float = 0.1, duration_variability: float = 0.15
                            ) -> list[AssessmentCase]:
    """Labelled test repetitions for assessment.

    Per exercise: ``n_correct`` correct repetitions; for every error kind and severity, the
    whole error, each part it concerns alone, and the error over the first or the second half
    of the movement only (a half that does not deviate is left out).

    :param seed: the seed (its own stream: the training data's draws are not changed).
    :param severities: fractions of each kind's deviation, small ones included.
    :param subject: who performs them (default the therapist; :data:`~rehabgp.data.synthetic.PATIENT` for a patient).
    :param extra_errors: also the kinds of :data:`EXTRA_ERRORS`, which training has no example of.
    """
    rng = np.random.default_rng([int(seed), _SALT])
    chosen = list(exercises or EXERCISES)
    cases: list[AssessmentCase] = []
    for ex in chosen:
        if ex not in EXERCISES:
            raise ConfigError(f"unknown exercise {ex!r}; have {sorted(EXERCISES)}")
        jobs: list[tuple[str, float, list[str] | None, tuple[float, float], bool]] = [
            ("correct", 0.0, None, (0.0, 1.0), True) for _ in range(n_correct)]
        kinds = [(k, True) for k in ERRORS[ex]] + ([(k, False) for k in EXTRA_ERRORS.get(ex, {})] if extra_errors
                                                    else [])
        for kind, known in kinds:
            for severity in severities:
                jobs += [(kind, float(severity), parts, window, known) for parts, window in _variants(ex, kind)]
        for k, (label, severity, parts, window, known) in enumerate(jobs):
            duration = DURATIONS[ex] * float(rng.uniform(1.0 - duration_variability, 1.0 + duration_variability))
            n = int(round(duration * fps)) + 1
            phase = _warp(n, rng)
            amplitude = subject.amplitude * float(rng.uniform(1.0 - amplitude_variability,
                                                              1.0 + amplitude_variability))
            if label == "correct":
                angles, dev = exercise_angles(ex, phase, "correct", amplitude), np.zeros((n, len(ANGLES)))
            else:
                angles, dev = error_angles(ex, phase, label, severity, parts, window, amplitude)
            frames = human_skeleton(angles, subject)
            if noise:
                frames = _kinect_noise(frames, rng)
            size = np.abs(dev).max(axis=1)
            mask = size >= 0.5 * size.max() if size.max() > 0 else np.zeros(n, dtype=bool)
            affected = _affected(dev) if label != "correct" else []
            tag = "all" if parts is None else "+".join(parts)
            low, high = (subject.amplitude * (1.0 + f * amplitude_variability) for f in (-1.0, 1.0))
            excess = 0.0 if label == "correct" else excess_deviation(ex, phase, angles, low, high)
            meta = {"exercise": ex, "label": label, "role": subject.name, "subject": subject.name,
                    "excess_deg": excess,
                    "source": f"assess:{subject.name}:{ex}:{label}:{severity:g}:{tag}:{window[0]:g}-{window[1]:g}:{k}",
                    "severity": severity, "parts": affected, "amplitude": amplitude}
            human = Recording(frames, fps, KINECT_V2_JOINTS, kind="skeleton", metadata=meta)
            if label != "correct" and not affected:
                continue  # this window of the movement does not deviate (e.g. a rest phase)
            cases.append(AssessmentCase(ex, label, affected, severity, window, human, mask, known, excess))
    return cases
