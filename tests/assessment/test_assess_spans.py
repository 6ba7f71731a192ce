"""The time spans of an out-of-bound part (rehabgp.assessment.spans)."""
from __future__ import annotations

import numpy as np

from rehabgp.assessment.spans import error_spans, runs


def test_runs_merge_across_short_gaps():
    assert runs(np.array([1, 1, 0, 0, 1, 0, 0, 0, 1], bool), gap=2) == [(0, 4), (8, 8)]
    assert runs(np.zeros(4, bool), gap=1) == []


def test_an_error_span_lasts_while_the_deviation_is_at_least_half_its_peak():
    # a deviation rising and falling linearly, peak 2 at frame 10; the score is its square
    deviation = np.clip(2.0 - np.abs(np.arange(21) - 10) * 0.2, 0.0, None)
    scores = deviation ** 2
    assert runs(scores > 2.0, 0) == [(8, 12)]  # the threshold alone marks the peak
    # widened to where the deviation is above half its peak (score above a quarter of 4)
    assert error_spans(scores, 2.0, gap=0) == [(6, 14)]
    assert error_spans(scores, 2.0, gap=0, fraction=1.0) == [(8, 12)]
    assert error_spans(scores, 2.0, gap=0, floor=1.0) == [(8, 12)]
    # the floor: a small error's span never reaches down into what correct repetitions do
    small = 0.3 + (scores / 4.0) * 0.9  # peak 1.2 over a base of 0.3
    (a, b), = error_spans(small, 1.0, gap=0)
    assert small[a:b + 1].min() > 0.5 and small[a - 1] <= 0.5 and small[b + 1] <= 0.5
    assert error_spans(np.full(5, 0.9), 1.0, gap=0) == []  # nothing above the threshold: no span


def test_two_runs_widened_into_one_are_one_span():
    scores = np.array([0, 0.6, 2.0, 0.6, 0.6, 0.6, 2.0, 0.6, 0], float)
    assert runs(scores > 1.0, 0) == [(2, 2), (6, 6)]
    assert error_spans(scores, 1.0, gap=0) == [(1, 7)]
