"""The imitation experiment (Table 1) on a shrunk synthetic set, with its figures and Move files."""
from __future__ import annotations

import json

import numpy as np
import pytest

from rehabgp.concurrency import can_fork
from rehabgp.data.move import load_move

SHRUNK = ["model.max_iter=25", "data.stride=6", "data.n_train_reps=2", "data.n_error_reps=0",
          "data.exercises=[CTK,RTK]", "progress=false", "tracking.enabled=false", "imitation.candidates=[2,3,4]",
          "imitation.replay=false"]


@pytest.fixture(scope="module")
def trained(tmp_path_factory, train_demo):
    out = tmp_path_factory.mktemp("imitation")
    cfg, model, source = train_demo(SHRUNK, out)
    return cfg, model, source, out


def test_table_and_baselines(trained):
    from rehabgp_experiments.imitation import evaluate

    cfg, model, source, out = trained
    results, table = evaluate(cfg, model, source, logger=None, out_dir=out)
    assert set(results["imitation"]) == {"CTK", "RTK", "mean"}
    for ex in ("CTK", "RTK"):
        entry = results["imitation"][ex]
        assert 0 < entry["rmse_deg"] < 30 and 0 < entry["nrmse"] < 1.5
    assert results["imitation"]["mean"]["nrmse"] == pytest.approx(
        np.mean([results["imitation"][e]["nrmse"] for e in ("CTK", "RTK")]))
    assert set(results["baselines"]) == {"no_latent", "mean_demo", "linear_latent"}
    for b in results["baselines"].values():
        assert np.isfinite(b["imitation_rmse_deg"]) and np.isfinite(b["imitation_nrmse"])
    assert "Normalised RMSE" in table and "Exercise 1 (CTK)" in table and "linear_latent" in table
    # the reference: the demonstrations' own robot angles, time-normalised and averaged
    from rehabgp.data.datasets import select
    from rehabgp.evaluation import normalised_rmse, resample_to

    ref = results["references"]["demo_robot_mean"]
    seqs = select(source.sequences(), role="therapist", exercise="RTK", label="correct", split="train")
    truth = model.robot_space.encode(source.ideal_robot("RTK"))
    mean_robot = np.mean([resample_to(model.robot_space.encode(s.robot), len(truth)) for s in seqs], axis=0)
    assert ref["per_exercise"]["RTK"]["nrmse"] == pytest.approx(normalised_rmse(mean_robot, truth))
    assert "reference demo_robot_mean" in table
    # the mixtures' component counts, cross-validated among imitation.candidates by default
    assert set(results["gmr_components"]) == {"CTK", "RTK"}
    assert all(set(k) == {"left_arm", "right_arm", "spine"} and all(1 <= n <= 4 for n in k.values())
               for k in results["gmr_components"].values())
    json.dumps({k: v for k, v in results.items() if not k.startswith("_")})  # JSON-serialisable

    # figures: one latent space per part and the pose sheet
    for part in ("left_arm", "right_arm", "spine"):
        assert (out / f"latent_{part}.png").stat().st_size > 10_000
    assert (out / "poses.png").stat().st_size > 10_000
    for ex in ("CTK", "RTK"):  # the ideal robot motion over its ground truth, motor by motor
        assert (out / f"robot_{ex}.png").stat().st_size > 10_000
    # the ideal motion as a Move JSON that reads back with the ground truth's length
    move = load_move(out / "ideal_CTK.json")
    assert move.n_frames == source.ideal_robot("CTK").n_frames
    assert move.names == model.robot_space.motors


def test_ideal_motion_variance_carries_latent_uncertainty(trained):
    from rehabgp.data.datasets import select
    from rehabgp.motion import ideal_robot_motion

    cfg, model, source, _ = trained
    demos = [model.human_space.encode(s.human) for s in
             select(source.sequences(), role="therapist", exercise="CTK", label="correct", split="train")]
    with_latent = ideal_robot_motion(model.model, demos, n_out=50, candidates=[2, 3], variance_samples=16)
    gp_only = ideal_robot_motion(model.model, demos, n_out=50, candidates=[2, 3], variance_samples=0)
    np.testing.assert_allclose(with_latent.robot_mean, gp_only.robot_mean)
    assert np.all(with_latent.robot_var > 0)
    assert with_latent.robot_var.mean() > gp_only.robot_var.mean()


@pytest.mark.skipif(not can_fork(), reason="worker processes are forked on Linux only")
def test_parts_fitted_at_once_give_the_motion_of_one_after_the_other(trained):
    """The parts' mixtures and robot columns in forked workers: the ideal motion of the loop (BLAS rounding aside)."""
    from rehabgp.data.datasets import select
    from rehabgp.motion import ideal_robot_motion

    cfg, model, source, _ = trained
    demos = [model.human_space.encode(s.human) for s in
             select(source.sequences(), role="therapist", exercise="CTK", label="correct", split="train")]
    kw = dict(n_out=40, candidates=[2, 3], variance_samples=4)
    alone = ideal_robot_motion(model.model, demos, workers=1, **kw)
    forked = ideal_robot_motion(model.model, demos, workers=2, **kw)
    np.testing.assert_allclose(forked.robot_mean, alone.robot_mean, rtol=0, atol=1e-9)
    np.testing.assert_allclose(forked.robot_var, alone.robot_var, rtol=1e-9, atol=1e-12)
    for part in alone.motions:
        assert forked.motions[part].gmm.n_components_ == alone.motions[part].gmm.n_components_
        np.testing.assert_allclose(forked.latents[part], alone.latents[part], rtol=0, atol=1e-9)


@pytest.mark.skipif(not can_fork(), reason="worker processes are forked on Linux only")
def test_the_figures_drawn_at_once_are_the_files_drawn_one_after_the_other(trained, tmp_path):
    """imitation_figures in forked workers writes the same PNG files, byte for byte, as in this process; and with
    two threads or more every part's mixture is fitted at once (the default workers)."""
    import torch

    from rehabgp.data.datasets import select
    from rehabgp.motion import ideal_robot_motion
    from rehabgp.plots import imitation_figures

    cfg, model, source, _ = trained
    demos = [model.human_space.encode(s.human) for s in
             select(source.sequences(), role="therapist", exercise="CTK", label="correct", split="train")]
    ideal = ideal_robot_motion(model.model, demos, n_out=40, candidates=[2, 3], variance_samples=2, workers=1,
                               exercise="CTK")
    (tmp_path / "one").mkdir()
    (tmp_path / "forked").mkdir()
    one = imitation_figures(model.model, model.robot_space.motors, ideal, tmp_path / "one", workers=1)
    forked = imitation_figures(model.model, model.robot_space.motors, ideal, tmp_path / "forked", workers=2)
    assert [p.name for p in one] == [p.name for p in forked] == [
        *(f"latent_{part}.png" for part in model.model.part_names), "robot_CTK.png"]
    assert all(a.read_bytes() == b.read_bytes() for a, b in zip(one, forked))
    before = torch.get_num_threads()
    try:
        torch.set_num_threads(2)
        default = ideal_robot_motion(model.model, demos, n_out=40, candidates=[2, 3], variance_samples=2)
    finally:
        torch.set_num_threads(before)
    np.testing.assert_allclose(default.robot_mean, ideal.robot_mean, rtol=0, atol=1e-9)


def test_per_part_baseline_and_unknown_baselines(trained):
    from omegaconf import OmegaConf

    from rehabgp.errors import ConfigError
    from rehabgp_experiments.imitation import evaluate

    cfg, model, source, _ = trained
    cfg = OmegaConf.merge(cfg, {"imitation": {"baselines": ["mean_demo_parts"], "figures": False}})
    results, table = evaluate(cfg, model, source)
    entry = results["baselines"]["mean_demo_parts"]
    assert set(entry["per_exercise"]) == {"CTK", "RTK"} and 0 < entry["imitation_nrmse"] < 1.5
    assert "mean_demo_parts: normalised RMSE" in table
    bad = OmegaConf.merge(cfg, {"imitation": {"baselines": ["mean_demo", "nearest_neighbour"]}})
    with pytest.raises(ConfigError, match="nearest_neighbour"):
        evaluate(bad, model, source)


def test_robot_mean_over_the_ideal_latent_uncertainty(trained):
    from rehabgp.data.datasets import select
    from rehabgp.errors import ConfigError
    from rehabgp.motion import ideal_robot_motion

    cfg, model, source, _ = trained
    demos = [model.human_space.encode(s.human) for s in
             select(source.sequences(), role="therapist", exercise="RTK", label="correct", split="train")]
    kw = dict(n_out=40, candidates=[2, 3], variance_samples=0)
    plain = ideal_robot_motion(model.model, demos, latent_uncertainty="none", **kw)
    np.testing.assert_array_equal(plain.robot_mean, model.model.predict_robot(plain.latents)[0])
    se = ideal_robot_motion(model.model, demos, latent_uncertainty="standard_error", **kw)
    spread = ideal_robot_motion(model.model, demos, latent_uncertainty="spread", **kw)
    np.testing.assert_array_equal(se.latents["left_arm"], plain.latents["left_arm"])  # same GMR
    expected = model.model.expected_robot(se.latents, {p: c / len(demos) for p, c in se.latent_covs.items()})
    np.testing.assert_allclose(se.robot_mean, expected)
    # the wider the latent uncertainty, the further from the point projection
    gap_se = np.abs(se.robot_mean - plain.robot_mean).mean()
    assert 0 < gap_se < np.abs(spread.robot_mean - plain.robot_mean).mean()
    with pytest.raises(ConfigError, match="latent_uncertainty"):
        ideal_robot_motion(model.model, demos, latent_uncertainty="full", **kw)
    # one demonstration has no standard error: the point projection
    one = ideal_robot_motion(model.model, demos[:1], latent_uncertainty="standard_error", **kw)
    np.testing.assert_array_equal(one.robot_mean, model.model.predict_robot(one.latents)[0])


def test_demonstrations_and_the_baselines_regressions(trained):
    from rehabgp_experiments.imitation import demonstrations, fit_regressions

    cfg, model, source, _ = trained
    data = demonstrations(model, source, "RTK")
    assert len(data.sequences) == 2  # data.n_train_reps
    assert all(s.label == "correct" and s.exercise == "RTK" and s.role == "therapist" for s in data.sequences)
    assert [d.shape[1] for d in data.human] == [model.human_space.dim] * 2
    assert [r.shape for r in data.robot] == [(d.shape[0], model.robot_space.dim) for d in data.human]
    np.testing.assert_array_equal(data.truth, model.robot_space.encode(source.ideal_robot("RTK")))

    H, R, joint, parts = fit_regressions(cfg, model, source, joint=True, parts=True)
    assert H.shape[0] == R.shape[0] and R.shape[1] == model.robot_space.dim
    assert set(parts) == set(model.model.part_names)
    # the regressions fit their training rows far better than the motors' own spread
    assert np.sqrt(np.mean((joint.predict(H)[0] - R) ** 2)) < 0.3 * R.std(0).mean()
    left = model.model.part_specs["left_arm"]
    own = parts["left_arm"].predict(H[:, left["human"]])[0]
    assert own.shape == (H.shape[0], len(left["robot"]))
    H2, _, none, no_parts = fit_regressions(cfg, model, source, joint=False)
    assert none is None and no_parts == {} and np.array_equal(H, H2)
