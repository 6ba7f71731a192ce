"""Adaptation strategies on a tiny RTK model: what each one changes, and what none may change."""
from __future__ import annotations

import numpy as np
import pytest
import torch
from adapt_helpers import assert_same, robot_rmse, snapshot

from rehabgp.adaptation import (AdaptationStrategy, AffectedPartsAdaptation, NoAdaptation, PaperAdaptation,
                                align_ideal, build_strategy, therapist_state)
from rehabgp.adaptation.base import PartProblem
from rehabgp.errors import ConfigError, DataError

FAST = dict(max_iter=40)


def _weights(model, part, role):
    bc = model.parts[part].back_constraints[role]
    return bc.weights.detach().clone(), bc.bias.detach().clone()


def test_none_changes_nothing(tiny, rtk, targets):
    trained, _, _ = tiny
    model = trained.model
    f = rtk["arms_not_raised"][0]
    before = snapshot(model, f)
    adapted = NoAdaptation().adapt(model, rtk["arms_not_raised"], targets)
    assert "patient" in adapted.roles and "patient" not in model.roles
    for part in model.part_names:
        W_T, b_T = _weights(model, part, "therapist")
        W_P, b_P = _weights(adapted, part, "patient")
        assert torch.equal(W_T, W_P) and torch.equal(b_T, b_P)
    # the patient role predicts exactly what the therapist's does, and the therapist is unchanged
    assert_same(snapshot(adapted, f, "patient"), before)
    assert_same(snapshot(adapted, f, "therapist"), before)
    assert_same(snapshot(model, f), before)


def test_paper_maps_the_patient_onto_the_ideal(tiny, rtk, targets):
    trained, _, _ = tiny
    model = trained.model
    strategy = PaperAdaptation(**FAST)
    adapted = strategy.adapt(model, rtk["arms_not_raised"], targets)
    report = strategy.report
    assert report["strategy"] == "paper" and report["frames"] == rtk["arms_not_raised"][0].shape[0]
    for part in ("left_arm", "right_arm"):
        entry = report["parts"][part]
        assert entry["adapted"]
        assert entry["loss_after"] < entry["loss_before"]
        assert entry["discrepancy_after"] < 0.5 * entry["discrepancy_before"]
        W_T, _ = _weights(model, part, "therapist")
        W_P, _ = _weights(adapted, part, "patient")
        assert not torch.equal(W_T, W_P)
    f = rtk["arms_not_raised"][0]
    before = robot_rmse(model, f, "therapist", rtk["truth"])
    after = robot_rmse(adapted, f, "patient", rtk["truth"])
    assert after < 0.6 * before


def test_update_leaves_therapist_predictions_bit_identical(tiny, rtk, targets):
    trained, _, _ = tiny
    model = trained.model
    probes = [rtk["correct"][0], rtk["arms_not_outstretched"][0]]
    before = [snapshot(model, f) for f in probes]
    state = therapist_state(model, "patient")
    adapted = PaperAdaptation(**FAST).adapt(model, rtk["arms_not_raised"], targets)
    for f, snap in zip(probes, before):
        assert_same(snapshot(model, f), snap)      # the input model is not modified
        assert_same(snapshot(adapted, f), snap)    # nor the therapist's side of the adapted copy
    after = therapist_state(adapted, "patient")
    assert all(torch.equal(state[k], after[k]) for k in state)
    # in place: the same guarantee on the model itself
    clone = AffectedPartsAdaptation(parts=["left_arm"], **FAST)
    import copy

    own = copy.deepcopy(model)
    same = clone.adapt(own, rtk["arms_not_raised"], targets, inplace=True)
    assert same is own and "patient" in own.roles
    for f, snap in zip(probes, before):
        assert_same(snapshot(own, f), snap)


def test_parts_adapts_only_the_named_or_affected_parts(tiny, rtk, targets):
    trained, _, _ = tiny
    model = trained.model
    adapted = AffectedPartsAdaptation(parts=["left_arm"], **FAST).adapt(model, rtk["arms_not_raised"], targets)
    for part in ("right_arm", "spine"):
        assert all(torch.equal(a, b) for a, b in zip(_weights(model, part, "therapist"),
                                                     _weights(adapted, part, "patient")))
    assert not torch.equal(_weights(model, "left_arm", "therapist")[0], _weights(adapted, "left_arm", "patient")[0])
    auto = AffectedPartsAdaptation(threshold=5.0, **FAST)
    auto.adapt(model, rtk["arms_not_raised"], targets)
    parts = auto.report["parts"]
    assert {p for p, e in parts.items() if e["adapted"]} == {p for p, e in parts.items()
                                                            if e["discrepancy_before"] >= 5.0}
    assert parts["left_arm"]["adapted"] and parts["right_arm"]["adapted"]   # the arms are what RTK's error is about
    with pytest.raises(ConfigError, match="unknown body parts"):
        AffectedPartsAdaptation(parts=["tail"]).adapt(model, rtk["arms_not_raised"], targets)


def test_whitened_optimum_is_the_documented_objective(tiny, rtk, targets):
    """The optimiser works in whitened coordinates; its loss must be the objective in (W_P, b_P)."""
    trained, _, _ = tiny
    model = trained.model
    strategy = PaperAdaptation(**FAST)
    adapted = strategy.adapt(model, rtk["arms_not_raised"], targets)
    part = "left_arm"
    sub = adapted.parts[part]
    cols = model.part_specs[part]["human"]
    reference = model.parts[part].back_constraints["therapist"].copy()
    inputs = [sub._standardise("therapist", torch.as_tensor(f[:, cols])) for f in rtk["arms_not_raised"]]
    problem = PartProblem(part, sub, sub.back_constraints["patient"], reference, inputs,
                          [torch.as_tensor(t[part]) for t in targets])
    loss = strategy.objective(problem)
    W, b = _weights(adapted, part, "patient")
    with torch.no_grad():
        value = float(loss(W, b))
        start = float(loss(reference.weights, reference.bias))
    entry = strategy.report["parts"][part]
    assert value == pytest.approx(entry["loss_after"], rel=1e-8)
    assert start == pytest.approx(entry["loss_before"], rel=1e-8)


@pytest.mark.parametrize("settings", [
    dict(optimizer="adam", lr=0.05, max_iter=30, gp_weight=0.0, latent_weight=1.0, anchor_weight=0.0),
    dict(max_iter=30, robot_weight=1.0, anchor_space="latent", anchor_sharpness=2.0),
    dict(max_iter=30, anchor_space="both", adapt_bias=False, weight_decay=0.0),
])
def test_other_settings_reduce_their_objective(tiny, rtk, targets, settings):
    trained, _, _ = tiny
    strategy = PaperAdaptation(**settings)
    adapted = strategy.adapt(trained.model, rtk["arms_not_raised"], targets)
    for entry in strategy.report["parts"].values():
        assert entry["loss_after"] <= entry["loss_before"]
    if not settings.get("adapt_bias", True):
        for part in trained.model.part_names:
            assert torch.equal(_weights(adapted, part, "patient")[1], _weights(trained.model, part, "therapist")[1])


def test_existing_role_is_adapted_further_unless_reset(tiny, rtk, targets):
    trained, _, _ = tiny
    model = trained.model
    first = PaperAdaptation(**FAST).adapt(model, rtk["arms_not_raised"], targets)
    kept = NoAdaptation().adapt(first, rtk["arms_not_raised"], targets)
    reset = NoAdaptation().adapt(first, rtk["arms_not_raised"], targets, reset=True)
    for part in model.part_names:
        assert torch.equal(_weights(kept, part, "patient")[0], _weights(first, part, "patient")[0])
        assert torch.equal(_weights(reset, part, "patient")[0], _weights(model, part, "therapist")[0])


def test_bad_inputs(tiny, rtk, targets):
    trained, _, _ = tiny
    model = trained.model
    f = rtk["arms_not_raised"]
    with pytest.raises(ConfigError, match="differ from the therapist"):
        NoAdaptation().adapt(model, f, targets, role="therapist")
    with pytest.raises(DataError, match="ideal latent targets"):
        NoAdaptation().adapt(model, f, targets * 2)
    short = [{p: x[:-1] for p, x in targets[0].items()}]
    with pytest.raises(DataError, match="one latent point per patient frame"):
        NoAdaptation().adapt(model, f, short)
    with pytest.raises(DataError, match="features"):
        NoAdaptation().adapt(model, [f[0][:, :5]], targets)
    with pytest.raises(ConfigError):
        PaperAdaptation(gp_weight=0.0, robot_weight=0.0, latent_weight=0.0)
    with pytest.raises(ConfigError):
        PaperAdaptation(optimizer="sgd")
    with pytest.raises(ConfigError):
        PaperAdaptation(anchor_space="pose")


def test_align_ideal(tiny, rtk, ideal):
    trained, _, _ = tiny
    seqs = rtk["arms_not_raised"] + rtk["correct"]
    resampled = align_ideal(ideal, seqs)
    for f, t in zip(seqs, resampled):
        assert set(t) == set(trained.model.part_names)
        assert all(x.shape == (f.shape[0], trained.model.parts[p].latent_dim) for p, x in t.items())
    # the ends of the time-normalised target are the ideal's ends, whatever the length
    for p in trained.model.part_names:
        np.testing.assert_allclose(resampled[0][p][0], resampled[1][p][0])
    warped = align_ideal(ideal, seqs[:1], trained.model, alignment="dtw", window=40)
    assert all(warped[0][p].shape == resampled[0][p].shape for p in trained.model.part_names)
    with pytest.raises(ConfigError):
        align_ideal(ideal, seqs, alignment="spline")


@pytest.mark.parametrize("name, cls", [("paper", PaperAdaptation), ("none", NoAdaptation),
                                       ("parts", AffectedPartsAdaptation)])
def test_strategies_from_hydra(tmp_path, name, cls):
    from hydra import compose, initialize_config_module

    with initialize_config_module("rehabgp_conf", version_base="1.3"):
        cfg = compose("adapt", overrides=[f"adaptation={name}", "model_path=m.pt", "patient=p.txt", "exercise=RTK",
                                          f"paths.output_dir={tmp_path}", f"paths.launch_dir={tmp_path}"])
    strategy = build_strategy(cfg.adaptation)
    assert isinstance(strategy, cls) and isinstance(strategy, AdaptationStrategy)
    assert strategy.config()["name"] == name
    assert isinstance(build_strategy(None), PaperAdaptation)
    with pytest.raises(ConfigError):
        build_strategy({"_target_": "rehabgp.models.SharedGPLVM"})
