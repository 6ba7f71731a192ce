"""Streaming works for every sensor: frame by frame, StreamingPredictor gives the batch path's angles
(a small model fitted per sensor on its KERAAL sample, or on the embedded synthetic Kinect data)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from rehabgp.data.repair import missing_mask
from rehabgp.models import BodyPartModel
from rehabgp.models.body_parts import resolve_parts
from rehabgp.models.fastpredict import StreamingPredictor
from rehabgp.spaces import RobotJointSpace, SensorSpace
from rehabgp.spaces.skeleton import trunk_length
from rehabgp.workflow import TrainedModel

KERAAL = Path(__file__).resolve().parents[2] / ".." / "shared" / "data" / "keraal" / "group3"
SAMPLES = {"kinect_v2": KERAAL / "kinect" / "G3-Kinect-ELK-P1T1-Unknown-C-0.txt",
           "vicon": KERAAL / "vicon" / "G3-Vicon-ELK-P1T1-Unknown-C-0.txt",
           "blazepose": KERAAL / "blazepose" / "G3-BP-ELK-P1T1-Unknown-C-0.json",
           "openpose": KERAAL / "openpose" / "G3-OP-ELK-P1T1-Unknown-C-0.json"}


def _recording(source: str):
    if source == "synthetic":
        from rehabgp.data.synthetic import generate_dataset

        return generate_dataset(0, exercises=["ELK"]).sequences[0].human
    if not SAMPLES[source].is_file():
        pytest.skip(f"KERAAL sample {SAMPLES[source]} absent (shared, read-only data)")
    from rehabgp.data.loaders import load_recording

    return load_recording(SAMPLES[source])


def _trained(space: SensorSpace, H: np.ndarray) -> TrainedModel:
    """A three-part model fitted in a few iterations on ``H`` and angles that are a smooth function of it."""
    robot = RobotJointSpace("poppy_humanoid")
    parts = resolve_parts({p: {} for p in ("left_arm", "right_arm", "spine")}, space, robot)
    W = np.random.default_rng(0).standard_normal((H.shape[1], robot.dim))
    R = 30.0 * np.tanh(H @ W / np.sqrt(H.shape[1]))
    model = BodyPartModel(parts, {"latent_dim": 2, "max_iter": 5}, human_dim=space.dim, robot_names=robot.motors,
                          human_names=space.feature_names).fit(H[::3], R[::3])
    return TrainedModel(model, space, robot, {})


@pytest.mark.parametrize("sensor, source", [("kinect_v2", "synthetic"), ("kinect_v2", "kinect_v2"),
                                            ("vicon", "vicon"), ("blazepose", "blazepose"),
                                            ("openpose", "openpose")])
def test_streaming_gives_the_batch_angles(sensor, source):
    space = SensorSpace(sensor)
    rec = _recording(source)
    joints = list(space.spec.joints)
    derived = space.with_derived(rec)
    scale = trunk_length(derived.frames, [derived.index(j) for j in space.trunk_chain])
    H = space.encode(rec, scale=scale)
    trained = _trained(space, H)
    sp = StreamingPredictor(trained, scale=scale)
    frames = rec.select(joints).frames
    clean = np.flatnonzero(~missing_mask(frames).any(1))  # the batch path interpolates gaps with future frames
    assert len(clean) > 0.5 * rec.n_frames
    streamed = np.array([sp.predict_frame(frames[t]) for t in clean])
    np.testing.assert_allclose(streamed, sp.predict_batch(H[clean]), rtol=0, atol=1e-9)
    np.testing.assert_array_equal(np.stack([sp.features(frames[t]) for t in clean[:5]]), H[clean[:5]])
