"""Movement assessment: is a repetition correct, which error, which body part, when.

>>> from rehabgp.assessment import assess
>>> result = assess("model.pt", "CTK", "patient_ctk.txt")            # doctest: +SKIP
>>> result.label, result.body_part, result.segments                   # doctest: +SKIP

A strategy (:mod:`rehabgp.assessment.strategies`, Hydra group ``assessment``) scores each frame
and body part against what the therapist's correct demonstrations taught; the
:class:`~rehabgp.assessment.assessor.Assessor` calibrates those scores on the demonstrations
alone (left out one at a time) and turns them into the verdict, the part most responsible,
its out-of-bound time spans and, where training holds labelled incorrect examples, the error.
"""
from __future__ import annotations

import os
from typing import Any, Mapping

import numpy as np

from rehabgp.assessment.annotated import UNKNOWN_LABELS
from rehabgp.assessment.assessor import Assessment, Assessor, smooth
from rehabgp.assessment.baselines import DataGMMScore, DTWMeanScore
from rehabgp.assessment.ideal_pose import IdealPoseScore
from rehabgp.assessment.strategies import LatentGMRScore, ScoreStrategy, align_index
from rehabgp.errors import ConfigError, DataError

__all__ = ["assess", "build_assessor", "training_examples", "NOT_ERROR_KINDS", "fitted_assessor", "Assessment",
           "Assessor", "ScoreStrategy", "LatentGMRScore", "IdealPoseScore", "DataGMMScore", "DTWMeanScore",
           "align_index", "smooth"]


#: training labels that are not a kind of error to recognise
NOT_ERROR_KINDS = UNKNOWN_LABELS | {"incorrect"}


def build_assessor(node: Any = None) -> Assessor:
    """An assessor from an ``assessment`` config node (``_target_`` + arguments), an assessor, or ``None`` (default)."""
    if isinstance(node, Assessor):
        return node
    if node is None:
        return Assessor(IdealPoseScore())
    from rehabgp.workflow import build_checked

    return build_checked(node, "assessment", Assessor, "an assessor class")


def training_examples(trained: Any, exercise: str, source: Any = None
                      ) -> tuple[list[np.ndarray], dict[str, list[np.ndarray]], float]:
    """The model's training sequences of an exercise: correct demonstrations, ``{error: [...]}`` and the frame rate.

    Labels that name no kind of error (:data:`NOT_ERROR_KINDS`: unlabelled, disputed, ``incorrect``) give no
    error example.

    Read from ``source``, or else from the data source the model file records (the embedded
    synthetic default is regenerated from its seed).
    """
    from rehabgp.data.datasets import select
    from rehabgp.workflow import build_source

    if source is None:
        data_cfg = ((trained.metadata or {}).get("config") or {}).get("data")
        if not data_cfg:
            raise ConfigError("the model file does not record its data source; give the demonstrations")
        source = build_source(data_cfg)
    if exercise not in source.exercises:
        raise ConfigError(f"exercise {exercise!r} is not in the model's data (it has {source.exercises})")
    role = (trained.metadata or {}).get("human_role") or trained.model.human_view
    seqs = select(source.sequences(), role=role, exercise=exercise, split="train")
    demos = [trained.human_space.encode(s.human) for s in seqs if s.label == "correct"]
    if not demos:
        raise DataError(f"the model's data has no correct {role} training sequence of {exercise}")
    errors: dict[str, list[np.ndarray]] = {}
    for s in seqs:
        # an unlabelled, disputed or merely "incorrect" recording is no example of a kind of error
        if s.label != "correct" and s.label not in NOT_ERROR_KINDS:
            errors.setdefault(s.label, []).append(trained.human_space.encode(s.human))
    return demos, errors, float(seqs[0].human.fps)


def fitted_assessor(trained: Any, exercise: str, assessor: Any = None, source: Any = None,
                    demonstrations: Any = None, errors: Mapping[str, Any] | None = None, fps: float | None = None
                    ) -> Assessor:
    """An assessor fitted on the exercise's training examples (or the ``demonstrations`` given)."""
    built = build_assessor(assessor)
    if demonstrations is None:
        demonstrations, found, rate = training_examples(trained, exercise, source)
        errors = found if errors is None else errors
        fps = fps or rate
    return built.fit(trained, demonstrations, exercise=exercise, fps=fps or 30.0, errors=errors)


def assess(model: Any, exercise: str, recording: Any, role: str | None = None, assessor: Any = None,
           **examples: Any) -> Assessment:
    """Assess one repetition of an exercise.

    :param model: a model file path or a :class:`~rehabgp.workflow.TrainedModel`.
    :param recording: a recording file path or a :class:`~rehabgp.data.recording.Recording`.
    :param role: the back constraint to read it with (``"patient"`` after ``rehabgp-adapt``).
    :param assessor: an :class:`Assessor`, an ``assessment`` config node or ``None`` (the default).
    :param examples: ``source``, ``demonstrations``, ``errors``, ``fps`` for :func:`fitted_assessor`.
    """
    from rehabgp.data.loaders import load_recording
    from rehabgp.workflow import load_trained

    trained = load_trained(model) if isinstance(model, (str, os.PathLike)) else model
    rec = load_recording(recording) if isinstance(recording, (str, os.PathLike)) else recording
    if role is not None and role not in trained.model.roles:
        raise ConfigError(f"role {role!r} is not in the model (it has {trained.model.roles}); adapt it first")
    fitted = fitted_assessor(trained, exercise, assessor, **examples)
    fitted.fps = float(rec.fps)
    name = str(recording) if isinstance(recording, (str, os.PathLike)) else str(rec.metadata.get("source", ""))
    return fitted.assess(trained.human_space.encode(rec), role=role, name=name, frames=rec.source_frames())
