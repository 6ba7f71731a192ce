"""The fit's progress: one report for every part, ``part k/n`` and the time left; once per update off a terminal."""
from __future__ import annotations

import io

import torch
from gp_helpers import BODY_PARTS, body_part_data

from rehabgp.models import BodyPartModel
from rehabgp.models.progress import FitProgress


def test_plain_lines_name_the_part_and_the_time_left_for_the_whole_fit():
    out = io.StringIO()
    bar = FitProgress(["left_arm", "right_arm", "spine"], 10, file=out, interval=3600.0)
    assert not bar.tty  # a StringIO is not a terminal
    for part in bar.parts:
        bar.start(part)
        for _ in range(4):
            bar.update(part, 1, nll=-12.5)
        bar.finish(part)  # stopped early: the rest of its budget counts as done
    bar.close()
    lines = out.getvalue().splitlines()
    # the first line says it began, then one line per finished part (the interval is never reached)
    assert len(lines) == 4, lines
    assert lines[0].startswith("fit part 1/3 left_arm: 0/30 iterations")
    assert lines[1].startswith("fit part 1/3 left_arm done: 10/30 iterations (33%)")
    assert lines[3].startswith("fit part 3/3 spine done: 30/30 iterations (100%)")
    assert all(" left" in ln and "\r" not in ln for ln in lines)
    assert len(set(lines)) == len(lines)  # no update printed twice


def test_update_never_counts_past_a_part_budget_and_time_left_shrinks():
    bar = FitProgress(["a", "b"], [5, 5], file=io.StringIO(), interval=3600.0)
    assert bar.seconds_left() is None
    bar.start("a")
    bar.update("a", 3)
    assert bar.seconds_left() is not None and bar.done["a"] == 3
    bar.update("a", 10)
    assert bar.done["a"] == 5
    bar.start("b")
    assert bar.description() == "fit parts 1,2/2 a, b"


def test_a_body_part_fit_reports_every_part_once(monkeypatch):
    out = io.StringIO()
    monkeypatch.setattr("sys.stderr", out)
    human, robot = body_part_data()
    model = BodyPartModel(BODY_PARTS, {"latent_dim": 2, "max_iter": 4}, human_view="therapist", human_dim=6,
                          robot_names=["a", "b", "c", "d"])
    model.fit(human, robot, progress=True, workers=1)
    lines = out.getvalue().splitlines()
    assert [ln.split(":")[0] for ln in lines if " done:" in ln] == ["fit part 1/2 left done", "fit part 2/2 right done"]
    assert lines[-1].split(": ")[1].startswith("8/8 iterations")


def test_concurrent_parts_fit_exactly_as_one_after_the_other():
    human, robot = body_part_data(n=40)
    states = []
    before = torch.get_num_threads()
    try:
        for threads, workers in ((1, 1), (2, 2)):
            torch.set_num_threads(threads)
            model = BodyPartModel(BODY_PARTS, {"latent_dim": 2, "max_iter": 8}, human_view="therapist",
                                  human_dim=6, robot_names=["a", "b", "c", "d"])
            model.fit(human, robot, workers=workers)
            assert torch.get_num_threads() == threads  # restored after the concurrent fit
            assert (model.fit_workers, model.fit_threads) == (workers, 1)
            states.append(model.state_dict())
    finally:
        torch.set_num_threads(before)
    assert states[0].keys() == states[1].keys()
    for key in states[0]:
        assert torch.equal(states[0][key], states[1][key]), key


def test_more_parts_than_threads_are_fitted_all_at_once_and_exactly():
    """Three parts on two threads: three workers of one thread (no idle core in a last round), the same fit."""
    human, robot = body_part_data(n=40)
    parts = {"left": {"human": [0, 1], "robot": [0, 1]}, "middle": {"human": [2, 3], "robot": [2]},
             "right": {"human": [4, 5], "robot": [3]}}
    states = []
    before = torch.get_num_threads()
    try:
        for threads, workers, expected in ((1, None, 1), (2, None, 3), (2, 2, 2)):
            torch.set_num_threads(threads)
            model = BodyPartModel(parts, {"latent_dim": 1, "max_iter": 6}, human_view="therapist",
                                  human_dim=6, robot_names=["a", "b", "c", "d"])
            model.fit(human, robot, workers=workers)
            assert (model.fit_workers, model.fit_threads) == (expected, 1)
            states.append(model.state_dict())
    finally:
        torch.set_num_threads(before)
    for state in states[1:]:
        for key in states[0]:
            assert torch.equal(states[0][key], state[key]), key
