"""The assessor on a shrunk model: calibration on the demonstrations alone, verdicts, parts, spans, errors."""
from __future__ import annotations

import numpy as np
import pytest

from rehabgp.assessment import (Assessor, DataGMMScore, DTWMeanScore, IdealPoseScore, LatentGMRScore, align_index,
                                assess, build_assessor, smooth)
from rehabgp.data.synthetic_assessment import error_repetitions, generate_assessment_set
from rehabgp.errors import ConfigError, DataError


def test_smoothing_runs_and_alignment():
    np.testing.assert_allclose(smooth(np.array([0.0, 3.0, 0.0, 0.0]), 3), [1.5, 1.0, 1.0, 0.0])
    ref = np.sin(np.linspace(0, 3, 60))[:, None]
    slow = np.sin(np.linspace(0, 3, 90))[:, None]
    index = align_index(ref, slow, "dtw", window=0.2)
    assert index.shape == (90,) and index[0] == 0 and index[-1] == 59 and np.all(np.diff(index) >= 0)
    np.testing.assert_allclose(align_index(ref, slow, "resample"), np.linspace(0, 59, 90))
    with pytest.raises(ConfigError):
        align_index(ref, slow, "euclid")
    with pytest.raises(ConfigError):
        Assessor(IdealPoseScore(), false_alarm=0.7)
    with pytest.raises(ConfigError, match="span_floor"):
        Assessor(IdealPoseScore(), span_floor=0.0)


def test_calibrated_on_the_demonstrations_left_out(fitted, shrunk):
    assert set(fitted.scales) == {"left_arm", "right_arm", "spine"} and fitted.threshold == 1.0
    assert fitted.part_thresholds == fitted.scales  # per part, in raw units: the calibrated threshold is 1
    assert len(fitted.left_out_raw) == 3  # one score per demonstration left out
    for part, scale in fitted.scales.items():
        raw = np.log([lo[part] for lo in fitted.left_out_raw])
        assert scale > np.exp(raw.mean())  # a part's threshold lies above its left-out scores' geometric mean
    assert max(fitted.left_out) < 3.0
    assert set(fitted.error_references) == {"arms_not_raised"}
    # one threshold over the parts' maximum instead: scores in units of each part's median left-out score
    from rehabgp.assessment import Assessor, IdealPoseScore

    overall = Assessor(IdealPoseScore(candidates=[2, 3, 4]), calibration="overall").fit(*_trained(shrunk))
    assert np.median(overall.left_out) >= 1.0 - 1e-9 and overall.threshold > 1.0
    assert overall.part_thresholds == pytest.approx({p: v * overall.threshold for p, v in overall.scales.items()})
    # each part its own location, one log-spread pooled over the parts: every threshold a common factor above it
    pooled = Assessor(IdealPoseScore(candidates=[2, 3, 4]), calibration="pooled").fit(*_trained(shrunk))
    ratios = [np.log(pooled.scales[p]) - np.log([lo[p] for lo in pooled.left_out_raw]).mean() for p in pooled.scales]
    assert pooled.threshold == 1.0 and np.ptp(ratios) < 1e-9 and ratios[0] > 0
    with pytest.raises(ConfigError, match="calibration"):
        Assessor(IdealPoseScore(), calibration="median")


def test_the_threshold_is_a_prediction_bound_on_the_pooled_spread(shrunk):
    """bound=student: mean log left-out score + t(1 - rate, parts * (n - 1)) * pooled spread * sqrt(1 + 1/n), the
    same left-out scores as the plug-in normal bound; the per-part (two degrees of freedom) bound lies far above."""
    from scipy import stats

    from rehabgp.assessment import Assessor, IdealPoseScore

    fits = {(c, b): Assessor(IdealPoseScore(candidates=[2, 3, 4]), calibration=c, bound=b).fit(*_trained(shrunk))
            for c, b in (("pooled", "student"), ("pooled", "normal"), ("parts", "student"))}
    student = fits["pooled", "student"]
    logs = {p: np.log([lo[p] for lo in student.left_out_raw]) for p in student.scales}
    n, k = len(student.left_out_raw), len(logs)
    spread = max(np.sqrt(sum(((v - v.mean()) ** 2).sum() for v in logs.values()) / (k * (n - 1))), student.min_spread)
    rate = student.false_alarm / k
    for p, v in logs.items():
        assert np.log(student.scales[p]) == pytest.approx(
            v.mean() + stats.t.ppf(1 - rate, k * (n - 1)) * spread * np.sqrt(1 + 1 / n))
        assert np.log(fits["pooled", "normal"].scales[p]) == pytest.approx(v.mean() + stats.norm.ppf(1 - rate) * spread)
    assert fits["pooled", "normal"].left_out_raw == student.left_out_raw
    assert all(fits["parts", "student"].scales[p] > student.scales[p] for p in logs if logs[p].std() > spread)
    with pytest.raises(ConfigError, match="bound"):
        Assessor(IdealPoseScore(), bound="t")


def _trained(shrunk):
    from rehabgp.assessment import training_examples

    _, trained, source, _ = shrunk
    demos, _, fps = training_examples(trained, "CTK", source)
    return trained, demos, "CTK", fps


def test_verdicts_parts_spans_and_errors(shrunk, fitted):
    _, trained, _, _ = shrunk
    encode = trained.human_space.encode
    cases = generate_assessment_set(seed=5, n_correct=3, severities=(1.0,), exercises=["CTK"], extra_errors=False)
    results = {c.name: (c, fitted.assess(encode(c.human), name=c.name)) for c in cases}
    for c, r in results.values():
        assert (r.label == "incorrect") == (r.score > r.threshold)
        raw = fitted.strategy.frame_scores(fitted.reference, trained, encode(c.human))
        for p, v in fitted._smoothed(raw).items():  # the contract in raw units: out of bounds above the part's own
            assert (v.max() > r.part_thresholds[p]) == (r.body_parts[p] > r.threshold)
        assert r.score == pytest.approx(max(r.body_parts.values()))
        assert set(r.frame_scores) == set(r.body_parts) and all(len(v) == c.human.n_frames
                                                                for v in r.frame_scores.values())
    correct = [r for c, r in results.values() if c.label == "correct"]
    assert sum(r.label == "correct" for r in correct) >= 2
    assert all(r.body_part is None and r.error is None and not r.segments for r in correct if r.label == "correct")
    whole = [(c, r) for c, r in results.values() if c.label != "correct" and c.window == (0.0, 1.0)]
    assert whole and all(r.label == "incorrect" for _, r in whole)
    for c, r in whole:
        assert r.body_part in c.parts
        overlap = (r.mask(c.human.n_frames) & c.mask).sum() / c.mask.sum()
        assert overlap > 0.5, (c.name, overlap)
    assert any(r.error == "arms_not_raised" for _, r in whole)
    # each kind's parts are those its training example is out of bounds on; a recognised error names one of them
    assert set(fitted.error_parts) == {"arms_not_raised"} and fitted.error_parts["arms_not_raised"]
    assert all(r.body_part in fitted.error_parts[r.error] for _, r in results.values() if r.error)
    for c, r in results.values():  # the spans hold every frame above the threshold
        above = np.zeros(c.human.n_frames, dtype=bool)
        for v in r.frame_scores.values():
            above |= v > r.threshold
        assert not (above & ~r.mask(c.human.n_frames)).any()
    report = whole[0][1].to_dict()
    assert set(report) == {"input", "exercise", "fps", "label", "score", "threshold", "part_thresholds",
                           "body_parts", "body_part", "error", "segments", "frame_scores"}
    assert all(set(s) == {"start_s", "end_s", "body_part"} and s["end_s"] > s["start_s"] for s in report["segments"])


@pytest.mark.parametrize("strategy", [LatentGMRScore(candidates=[2, 3]), DataGMMScore(candidates=[2, 3]),
                                      DTWMeanScore()], ids=lambda s: s.name)
def test_every_strategy_scores_every_part(shrunk, strategy):
    cfg, trained, source, _ = shrunk
    from rehabgp.assessment import training_examples

    demos, errors, fps = training_examples(trained, "CTK", source)
    assessor = Assessor(strategy).fit(trained, demos, "CTK", fps=fps)
    wrong = error_repetitions("CTK", "arms_not_raised", 1, seed=2)[0]
    result = assessor.assess(trained.human_space.encode(wrong.human))
    assert set(result.frame_scores) == set(trained.model.part_names)
    assert all(np.all(v >= 0) and np.all(np.isfinite(v)) for v in result.frame_scores.values())
    assert result.score > np.median(assessor.left_out)


def test_a_patient_role_equal_to_the_therapist(shrunk, fitted):
    """An unchanged constraint: the latent score is the same; the ideal-pose score judges the model's reading."""
    from rehabgp.adaptation import NoAdaptation
    from rehabgp.workflow import TrainedModel

    _, trained, _, _ = shrunk
    rep = error_repetitions("CTK", "arms_not_raised", 1, seed=4)[0]
    features = trained.human_space.encode(rep.human)
    same = NoAdaptation().adapt(trained.model, [features], [trained.model.latent(features)], role="patient")
    patient = TrainedModel(same, trained.human_space, trained.robot_space, trained.metadata)
    latent = Assessor(LatentGMRScore(candidates=[2, 3])).fit(patient, *_examples(shrunk))
    a, b = latent.assess(features), latent.assess(features, role="patient")
    for part in a.frame_scores:
        np.testing.assert_allclose(a.frame_scores[part], b.frame_scores[part], rtol=1e-6, atol=1e-9)
    pose = build_assessor(fitted).fit(patient, *_examples(shrunk))
    therapist, read = pose.assess(features), pose.assess(features, role="patient")
    assert therapist.label == read.label == "incorrect"  # the error the constraint does not adapt stays an error
    assert set(read.body_parts) == set(therapist.body_parts) and read.body_part in rep.parts


def _examples(shrunk):
    from rehabgp.assessment import training_examples

    _, trained, source, _ = shrunk
    demos, errors, fps = training_examples(trained, "CTK", source)
    return demos, "CTK", fps, errors


def test_the_python_api(shrunk):
    _, trained, source, path = shrunk
    rep = error_repetitions("CTK", "arms_not_raised", 1, seed=7)[0]
    result = assess(str(path), "CTK", rep.human, source=source)
    assert result.label == "incorrect" and result.exercise == "CTK"
    with pytest.raises(ConfigError, match="role 'patient'"):
        assess(trained, "CTK", rep.human, role="patient", source=source)
    with pytest.raises(ConfigError, match="not in the model's data"):
        assess(trained, "ELK", rep.human, source=source)
    with pytest.raises(DataError, match="no correct demonstrations"):
        Assessor(IdealPoseScore()).fit(trained, [], "CTK")


def test_smoothing_keeps_the_length_of_a_short_repetition():
    values = np.arange(10, dtype=float)
    out = smooth(values, 15)  # a window wider than the repetition
    assert out.shape == values.shape and np.isfinite(out).all()


def test_the_spread_is_chosen_by_the_labelled_training_errors(shrunk):
    """spread_window=auto: both spreads calibrated on the correct demonstrations, the one kept is the one under
    which training's labelled error scores highest over its threshold; each alone is that variant's assessor."""
    from rehabgp.assessment import Assessor, IdealPoseScore

    trained, demos, ex, fps = _trained(shrunk)
    errors = _examples(shrunk)[3]
    auto = Assessor(IdealPoseScore(candidates=[2, 3, 4])).fit(trained, demos, ex, fps, errors)  # auto: the default
    assert set(auto.variant_margins) == {"pooled", "moment"}
    assert auto.variant == max(auto.variant_margins, key=auto.variant_margins.get)
    pooled = Assessor(IdealPoseScore(candidates=[2, 3, 4], spread_window=None)).fit(trained, demos, ex, fps, errors)
    moment = Assessor(IdealPoseScore(candidates=[2, 3, 4], spread_window=0.05)).fit(trained, demos, ex, fps, errors)
    assert pooled.variant == "pooled" and moment.variant == "moment" and not pooled.variant_margins
    example = next(iter(errors.values()))[0]
    for alone in (pooled, moment):
        assert auto.variant_margins[alone.variant] == pytest.approx(alone.assess(example).score / alone.threshold)
    chosen = pooled if auto.variant == "pooled" else moment
    assert auto.scales == pytest.approx(chosen.scales)
    assert auto.assess(example).score == pytest.approx(chosen.assess(example).score)
    # the two spreads differ: per moment, the demonstrations' variance follows the movement
    var = {v: IdealPoseScore.with_variant(auto.reference, v)["left_arm"]["var"] for v in ("pooled", "moment")}
    assert np.ptp(var["pooled"], axis=0).max() < np.ptp(var["moment"], axis=0).max()
    # without labelled errors there is nothing to choose by: pooled, as before
    assert Assessor(IdealPoseScore(candidates=[2, 3, 4], spread_window="auto")).fit(trained, demos, ex, fps).variant \
        == "pooled"
    with pytest.raises(ConfigError, match="spread_window"):
        IdealPoseScore(spread_window=2.0)


def test_the_spread_is_that_of_demonstrations_the_ideal_has_not_seen(shrunk):
    """spread_estimate=held_out: the full reference's spread is the variance of each demonstration's residual
    about the ideal fitted without it; each fold's the same (fold_spread=shared) or that of the other left-out
    demonstrations, not its own (fold_spread=others)."""
    from rehabgp.assessment import IdealPoseScore

    trained, demos, _, _ = _trained(shrunk)
    strategy = IdealPoseScore(candidates=[2, 3, 4], spread_window=None)
    reference = strategy.fit(trained, demos)
    in_sample = reference["left_arm"]["var"].copy()
    held_out = [(strategy.fit(trained, [d for j, d in enumerate(demos) if j != i]), demos[i]) for i in range(3)]
    left_out = [strategy.residuals(ref, trained, d)["left_arm"][0] for ref, d in held_out]
    strategy.share_held_out(trained, reference, held_out)
    gp = reference["left_arm"]["var_gp"]
    assert reference["left_arm"]["var"] == pytest.approx(gp + np.vstack(left_out).var(axis=0)[None])
    fold = held_out[0][0]["left_arm"]
    assert fold["var"] == pytest.approx(fold["var_gp"] + np.vstack(left_out[1:]).var(axis=0)[None])
    # fold_spread=shared: every fold takes all the held-out residuals, its own left-out demonstration's too
    shared = IdealPoseScore(candidates=[2, 3, 4], spread_window=None, fold_spread="shared")
    folds = [(shared.fit(trained, [d for j, d in enumerate(demos) if j != i]), demos[i]) for i in range(3)]
    shared.share_held_out(trained, shared.fit(trained, demos), folds)
    for ref, _ in folds:
        assert ref["left_arm"]["var"] == pytest.approx(ref["left_arm"]["var_gp"] + np.vstack(left_out).var(axis=0)[None])
    # a demonstration the ideal has not seen lies further from it than one it has
    assert (reference["left_arm"]["var"] - gp).mean() > (in_sample - gp).mean()
    # in_sample: the references are left as fitted
    plain = IdealPoseScore(candidates=[2, 3, 4], spread_window=None, spread_estimate="in_sample")
    reference = plain.fit(trained, demos)
    before = reference["left_arm"]["var"].copy()
    plain.share_held_out(trained, reference, held_out)
    assert np.array_equal(reference["left_arm"]["var"], before)
    with pytest.raises(ConfigError, match="spread_estimate"):
        IdealPoseScore(spread_estimate="both")
    with pytest.raises(ConfigError, match="fold_spread"):
        IdealPoseScore(fold_spread="own")


def test_a_config_naming_the_former_module_still_builds():
    """``IdealPoseScore`` moved to :mod:`rehabgp.assessment.ideal_pose`; configs written before name it in strategies."""
    from rehabgp.assessment import IdealPoseScore, build_assessor

    node = {"_target_": "rehabgp.assessment.Assessor",
            "strategy": {"_target_": "rehabgp.assessment.strategies.IdealPoseScore", "window": 0.2}}
    assessor = build_assessor(node)
    assert type(assessor.strategy) is IdealPoseScore and assessor.strategy.window == 0.2


def test_times_are_on_the_files_clock_where_the_loader_dropped_frames(shrunk, fitted, tmp_path):
    """A repetition whose file has an untracked gap the loader drops: the verdict is that of the same rows, and
    every segment and the figure's axis are on the file's own clock (the frames after the gap keep their times)."""
    from dataclasses import replace

    from rehabgp.data.kinect import save_kinect
    from rehabgp.data.loaders import load_recording

    cfg, trained, source, _ = shrunk
    rep = error_repetitions("CTK", "arms_not_raised", 1, seed=7)[0].human
    frames = rep.frames.copy()
    frames[10:40] = 0.0  # 30 untracked frames near the start: dropped, not interpolated
    path = tmp_path / "gap.txt"
    save_kinect(replace(rep, frames=frames, metadata={}), path)
    rec = load_recording(path)
    index = rec.source_frames()
    assert rec.n_frames == rep.n_frames - 30 and index[10] == 40
    features = trained.human_space.encode(rec)
    plain = fitted.assess(features)
    timed = fitted.assess(features, frames=index)
    assert timed.label == plain.label == "incorrect" and timed.error == plain.error
    assert timed.score == pytest.approx(plain.score) and timed.body_part == plain.body_part
    fps = fitted.fps
    for s, t in zip(timed.segments, plain.segments, strict=True):
        a, b = round(t["start_s"] * fps), round(t["end_s"] * fps) - 1  # the rows of the segment
        assert s["start_s"] == pytest.approx(index[a] / fps, abs=1e-4)
        assert s["end_s"] == pytest.approx((index[b] + 1) / fps, abs=1e-4)
    assert timed.segments != plain.segments  # the rows after the gap are a second later on the file's clock
    assert all(type(s["start_s"]) is float and type(s["end_s"]) is float for s in timed.segments)
    np.testing.assert_allclose(timed.times, index / fps)
    assert timed.to_dict()["frame_index"] == index.tolist() and "frame_index" not in plain.to_dict()
    assert len(timed.mask()) == index[-1] + 1
    api = assess(trained, "CTK", str(path), assessor=cfg.assessment, source=source)  # the clock read from the file
    assert api.segments == timed.segments
    with pytest.raises(DataError, match="increasing frame indices"):
        fitted.assess(features, frames=index[::-1])
