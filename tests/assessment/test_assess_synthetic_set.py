"""The labelled assessment set: known error, body part and time span; the training data's draws untouched."""
from __future__ import annotations

import numpy as np
import pytest

from rehabgp.data.synthetic import ANGLES, ERRORS, PATIENT, generate_dataset
from rehabgp.data.synthetic_assessment import (PART_ANGLES, error_angles, error_repetitions,
                                               generate_assessment_set)
from rehabgp.errors import ConfigError


def test_a_part_alone_and_a_window_alone():
    phase = np.linspace(0, 1, 300)
    _, dev = error_angles("CTK", phase, "arms_not_raised", parts=["left_arm"])
    moved = {ANGLES[i] for i in np.flatnonzero(np.abs(dev).max(0) > 0)}
    assert moved and moved <= set(PART_ANGLES["left_arm"])
    _, dev = error_angles("CTK", phase, "arms_not_raised", window=(0.0, 0.5), ramp=0.05)
    assert np.abs(dev[phase > 0.53]).max() == 0 and np.abs(dev[phase < 0.45]).max() > 10
    _, small = error_angles("CTK", phase, "arms_not_raised", severity=0.3)
    _, full = error_angles("CTK", phase, "arms_not_raised")
    np.testing.assert_allclose(small, 0.3 * full)
    with pytest.raises(ConfigError, match="no error kind"):
        error_angles("CTK", phase, "arm_not_tilted")


def test_cases_know_their_truth():
    cases = generate_assessment_set(seed=3, n_correct=2, severities=(0.3, 1.0), exercises=["CTK", "RTK"])
    again = generate_assessment_set(seed=3, n_correct=2, severities=(0.3, 1.0), exercises=["CTK", "RTK"])
    assert [c.name for c in cases] == [c.name for c in again]
    np.testing.assert_array_equal(cases[-1].human.frames, again[-1].human.frames)
    correct = [c for c in cases if c.label == "correct"]
    assert len(correct) == 4 and all(not c.parts and not c.mask.any() for c in correct)
    wrong = [c for c in cases if c.label != "correct"]
    assert {c.label for c in wrong} >= set(ERRORS["CTK"]) | set(ERRORS["RTK"])
    assert any(c.parts == ["left_arm"] for c in wrong) and any(c.parts == ["spine"] for c in wrong)
    assert any(c.window == (0.0, 0.5) for c in wrong) and {c.severity for c in wrong} == {0.3, 1.0}
    assert all(c.mask.any() and c.mask.shape == (c.human.n_frames,) for c in wrong)
    assert {c.known for c in wrong} == {True, False}  # kinds training has examples of, and one it has not


def test_the_training_data_draws_as_before():
    before = generate_dataset(seed=0)
    generate_assessment_set(seed=0, n_correct=1, severities=(1.0,))
    after = generate_dataset(seed=0)
    for a, b in zip(before.sequences, after.sequences):
        np.testing.assert_array_equal(a.human.frames, b.human.frames)
    # the assessment stream is not the training stream: its first correct CTK repetition differs
    first = generate_assessment_set(seed=0, n_correct=1, severities=(), exercises=["CTK"])[0]
    assert not any(s.human.n_frames == first.human.n_frames and np.allclose(s.human.frames, first.human.frames)
                   for s in before.sequences)


def test_error_repetitions_are_whole_errors():
    reps = error_repetitions("RTK", "arms_not_outstretched", 3, subject=PATIENT)
    assert len(reps) == 3 and all(r.parts == ["left_arm", "right_arm"] and r.window == (0.0, 1.0) for r in reps)
    assert all(r.human.metadata["subject"] == "patient" for r in reps)


def test_how_far_each_error_lies_outside_the_correct_spread():
    from rehabgp.data.synthetic import exercise_angles
    from rehabgp.data.synthetic_assessment import excess_deviation

    phase = np.linspace(0, 1, 200)
    # a correct repetition of any amplitude inside the spread has no excess; one outside it has
    assert excess_deviation("CTK", phase, exercise_angles("CTK", phase, "correct", 1.05), 0.9, 1.1) < 0.5
    assert excess_deviation("CTK", phase, exercise_angles("CTK", phase, "correct", 1.3), 0.9, 1.1) > 10
    cases = generate_assessment_set(seed=3, n_correct=1, severities=(0.3, 1.0), exercises=["CTK"])
    excess = {(c.label, c.severity): c.excess_deg for c in cases if "all:0-1" in c.name}
    assert excess[("correct", 0.0)] == 0.0
    assert 0 < excess[("arms_not_raised", 0.3)] < excess[("arms_not_raised", 1.0)]
    assert all(c.human.metadata["excess_deg"] == c.excess_deg for c in cases)
