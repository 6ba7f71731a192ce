"""The single-frame path: the same angles as the batch model, frame by frame, with a fixed body scale."""
from __future__ import annotations

import numpy as np
import pytest

from rehabgp.data.datasets import select
from rehabgp.data.repair import missing_mask
from rehabgp.errors import ConfigError, DataError
from rehabgp.models.fastpredict import StreamingPredictor
from rehabgp.spaces.skeleton import trunk_length

SMALL = ["model.max_iter=10", "data.stride=8", "data.n_train_reps=1", "data.n_error_reps=0", "data.exercises=[CTK]",
         "progress=false", "tracking.enabled=false", "threads=1"]


def _train(*extra):
    from hydra import compose, initialize_config_module

    from rehabgp.workflow import train

    with initialize_config_module("rehabgp_conf", version_base="1.3"):
        cfg = compose("train", overrides=SMALL + list(extra))
    trained, _, source = train(cfg, progress=False)
    return trained, source


@pytest.fixture(scope="module")
def exact():
    return _train()


@pytest.fixture(scope="module")
def sparse():
    return _train("model.inducing=12")


def recording(source, role="therapist"):
    return select(source.sequences(), role=role, split="test")[0].human


def frames_and_scale(trained, rec):
    space = trained.human_space
    order = [rec.names.index(j) for j in space.joints]
    idx = {j: k for k, j in enumerate(rec.names)}
    return rec.frames[:, order], trunk_length(rec.frames, [idx[j] for j in space.trunk_chain])


@pytest.mark.parametrize("which", ["exact", "sparse"])
def test_frame_by_frame_equals_the_batch_model(which, request):
    trained, source = request.getfixturevalue(which)
    rec = recording(source)
    mean, _ = trained.map_recording(rec)
    low, high = trained.robot_space.spec.limit_arrays(trained.robot_space.motors)
    mean = np.clip(mean, low, high)
    frames, scale = frames_and_scale(trained, rec)
    sp = StreamingPredictor(trained, scale=scale)
    out = np.array([sp.predict_frame(f) for f in frames])
    assert out.shape == (rec.n_frames, len(trained.robot_space.motors))
    clean = ~missing_mask(rec.frames).any(1)  # the batch path interpolates gaps with future frames
    assert clean.sum() > 0.8 * len(clean)
    np.testing.assert_allclose(out[clean], mean[clean], rtol=1e-9, atol=1e-8)
    H = trained.human_space.encode(rec)
    np.testing.assert_allclose(sp.predict_batch(H), mean, rtol=1e-9, atol=1e-8)


def test_features_of_one_frame_equal_the_space_encoding(exact):
    trained, source = exact
    rec = recording(source, role="patient")
    frames, scale = frames_and_scale(trained, rec)
    H = trained.human_space.encode(rec, scale=scale)
    sp = StreamingPredictor(trained, scale=scale)
    for t in np.flatnonzero(~missing_mask(rec.frames).any(1))[:20]:
        np.testing.assert_allclose(sp.features(frames[t]), H[t], rtol=1e-12, atol=1e-12)


def test_scale_is_calibrated_on_the_first_frames_then_fixed(exact):
    trained, source = exact
    frames, _ = frames_and_scale(trained, recording(source))
    sp = StreamingPredictor(trained, calibration_frames=5)
    trunks = [sp.encoder.trunk(f) for f in frames[:5]]
    for f in frames[:4]:
        sp.predict_frame(f)
        assert sp.scale is None
    sp.predict_frame(frames[4])
    assert sp.scale == pytest.approx(float(np.median(trunks)))
    sp.predict_frame(frames[5])
    assert sp.scale == pytest.approx(float(np.median(trunks)))


def test_an_untracked_joint_keeps_its_last_position(exact):
    trained, source = exact
    frames, scale = frames_and_scale(trained, recording(source))
    a, b = StreamingPredictor(trained, scale=scale), StreamingPredictor(trained, scale=scale)
    a.predict_frame(frames[0])
    b.predict_frame(frames[0])
    hand = trained.human_space.joints.index("HandLeft")
    held = frames[1].copy()
    held[hand] = frames[0][hand]
    dropped = frames[1].copy()
    dropped[hand] = 0.0
    np.testing.assert_allclose(a.predict_frame(dropped), b.predict_frame(held), rtol=1e-12, atol=1e-12)


def test_bad_frames_and_roles_are_refused(exact):
    trained, _ = exact
    sp = StreamingPredictor(trained, scale=0.5)
    with pytest.raises(DataError, match=r"\(25, 3\)"):
        sp.predict_frame(np.ones((24, 3)))
    with pytest.raises(DataError):
        StreamingPredictor(trained, scale=0.5).predict_frame(np.zeros((25, 3)))
    with pytest.raises(ConfigError, match="patient"):
        StreamingPredictor(trained, role="patient")


def test_feature_rows_are_checked_as_map_to_robot_checks_them(exact):
    """Rows of the wrong width, or holding NaN, are refused (were: NaN angles, extra columns ignored, an
    IndexError) by the batch and the one-row paths alike."""
    trained, _ = exact
    sp = StreamingPredictor(trained, scale=0.5)
    d = trained.model.human_dim
    H = np.zeros((3, d))
    for bad, match in ((np.full((1, d), np.nan), "NaN"), (np.zeros((3, d + 5)), rf"\(T, {d}\)"),
                       (np.zeros((3, d - 1)), rf"\(T, {d}\)")):
        with pytest.raises(DataError, match=match):
            sp.predict_batch(bad)
        with pytest.raises(DataError, match=match):
            trained.model.map_to_robot(bad)
    with pytest.raises(DataError, match="NaN"):
        sp.predict_features(np.full(d, np.inf))
    with pytest.raises(DataError, match=rf"\({d},\)"):
        sp.predict_features(np.zeros(d + 1))
    np.testing.assert_allclose(sp.predict_batch(H)[0], sp.predict_features(H[0]), rtol=1e-12, atol=1e-12)


def test_a_model_whose_sensor_smooths_in_time_is_not_streamed(exact):
    import copy

    from rehabgp.spaces.kinect import KinectV2Space

    trained, _ = exact
    smoothed = copy.copy(trained)
    smoothed.human_space = KinectV2Space(smoothing=0.05)
    with pytest.raises(ConfigError, match="sensor.smoothing=null"):
        StreamingPredictor(smoothed)
