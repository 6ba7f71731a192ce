"""The body-part model: its partition, its checks, and the mapping it learns on synthetic data."""
from __future__ import annotations

import re
from importlib import resources

import numpy as np
import pytest
import yaml
from gp_helpers import BODY_PARTS, body_part_data, fitted_body_parts

from rehabgp.data.datasets import SyntheticSource, select, training_arrays
from rehabgp.errors import ConfigError, DataError
from rehabgp.evaluation import rmse
from rehabgp.models import BodyPartModel, resolve_parts
from rehabgp.spaces import KinectV2Space, RobotJointSpace


def paper_parts() -> dict:
    text = resources.files("rehabgp_conf").joinpath("body_parts/paper.yaml").read_text(encoding="utf-8")
    return yaml.safe_load(text)


@pytest.fixture(scope="module")
def spaces():
    return KinectV2Space(), RobotJointSpace("poppy_humanoid")


# ---------------------------------------------------------------------- mapping quality
def test_learned_mapping_beats_the_mean_pose_on_the_patient(spaces):
    human_space, robot_space = spaces
    source = SyntheticSource(seed=0, n_train_reps=1, n_error_reps=0, n_test_reps=0, n_patient_reps=1)
    parts = resolve_parts(paper_parts(), human_space, robot_space)
    H, R = training_arrays(select(source.sequences(), role="therapist", split="train"), human_space, robot_space,
                           stride=6)
    model = BodyPartModel(parts, {"latent_dim": 2, "max_iter": 40}, human_view="therapist", human_dim=human_space.dim,
                          robot_names=robot_space.motors, human_names=human_space.feature_names).fit(H, R)
    mean_pose = R.mean(0)
    patient = select(source.sequences(), role="patient", label="correct")
    assert sorted(s.exercise for s in patient) == ["CTK", "ELK", "RTK"]
    assert {s.subject for s in patient} == {"patient"}
    for seq in patient:  # another morphology, placement and orientation than the therapist
        truth = robot_space.encode(seq.robot)
        mean, var = model.map_to_robot(human_space.encode(seq.human))
        assert mean.shape == truth.shape and var.shape == truth.shape and np.all(var >= 0)
        learned = rmse(mean, truth)
        baseline = rmse(np.broadcast_to(mean_pose, truth.shape), truth)
        assert learned < 0.4 * baseline, (seq.exercise, learned, baseline)
    corrupt = human_space.encode(patient[0].human)[:3].copy()
    corrupt[1, 5] = np.nan
    with pytest.raises(DataError, match="NaN or infinite values \\(first at row 1\\)"):
        model.map_to_robot(corrupt)  # a refusal, not NaN robot angles
    with pytest.raises(DataError, match="fit needs \\(N, D\\) arrays of paired frames"):
        BodyPartModel(parts, {"latent_dim": 2, "max_iter": 2}, human_dim=human_space.dim,
                      robot_names=robot_space.motors).fit(H[:, 0], R)  # a column is no training set
    some = {k: v for k, v in model.latent(corrupt[[0, 2]]).items() if k != "spine"}
    with pytest.raises(ConfigError, match=re.escape("missing ['spine']")):
        model.predict_robot(some)


# ---------------------------------------------------------------------- partition
def test_resolve_parts_from_the_paper_config(spaces):
    human_space, robot_space = spaces
    parts = resolve_parts(paper_parts(), human_space, robot_space)
    assert list(parts) == ["left_arm", "right_arm", "spine"]
    robot_cols = sorted(c for p in parts.values() for c in p["robot"])
    assert robot_cols == list(range(len(robot_space.motors)))  # a partition of the robot space
    assert [robot_space.motors[c] for c in parts["left_arm"]["robot"]] == \
        ["l_shoulder_y", "l_shoulder_x", "l_arm_z", "l_elbow_y"]
    for p in parts.values():
        assert p["human"] == human_space.columns(p["human_items"])
        assert all(0 <= c < human_space.dim for c in p["human"])


def test_resolve_parts_accepts_lists_and_all(spaces):
    human_space, robot_space = spaces
    parts = resolve_parts({"whole": {"human": "all", "robot": "all", "latent_dim": 3}}, human_space, robot_space)
    assert parts["whole"]["human"] == list(range(human_space.dim))
    assert parts["whole"]["latent_dim"] == 3
    parts = resolve_parts({"a": {"human": ["SpineMid"], "robot": ["abs_y", "abs_x"]}}, human_space, robot_space)
    assert parts["a"]["human"] == human_space.item_columns("SpineMid")
    assert parts["a"]["robot"] == [0, 1]


@pytest.mark.parametrize("config", [
    {"a": {"human": "tail", "robot": "spine"}},
    {"a": {"human": ["NoSuchJoint"], "robot": "spine"}},
    {"a": {"human": "spine", "robot": ["no_such_motor"]}},
    {"a": {"human": "spine", "robot": "spine"}, "b": {"human": "left_arm", "robot": ["abs_y"]}},
    {"a": "spine"},
])
def test_resolve_parts_rejects_bad_configs(spaces, config):
    with pytest.raises(ConfigError):
        resolve_parts(config, *spaces)


def test_parts_must_cover_the_robot_space():
    with pytest.raises(ConfigError, match="cover every robot column"):
        BodyPartModel({"a": {"human": [0], "robot": [0, 2]}})
    with pytest.raises(ConfigError, match="cover every robot column"):
        BodyPartModel({"a": {"human": [0], "robot": [0, 1]}}, robot_names=["x", "y", "z"])
    with pytest.raises(ConfigError):
        BodyPartModel({})


@pytest.mark.parametrize("spec, words", [
    ({"a": {"human": [0]}}, "its 'robot' is None"),
    ({"a": {"human": [], "robot": [0]}}, "human columns must be a non-empty list of integers"),
    ({"a": {"human": [0.5], "robot": [0]}}, "human columns must be a non-empty list of integers"),
    ({"a": {"human": [-1], "robot": [0]}}, "human columns [-1] are not distinct columns"),
    ({"a": {"human": [0, 0], "robot": [0]}}, "human columns [0, 0] are not distinct columns"),
    ({"a": 1}, "expected {human: [columns], robot: [columns]}"),
])
def test_a_part_spec_that_names_no_columns_is_refused(spec, words):
    with pytest.raises(ConfigError, match=re.escape(words)):
        BodyPartModel(spec)
    with pytest.raises(ConfigError, match=re.escape("human columns [3] are not distinct columns of 0..2")):
        BodyPartModel({"a": {"human": [3], "robot": [0]}}, human_dim=3)


def test_parts_read_only_their_own_columns(body_parts):
    model, human, robot = body_parts
    before = model.map_to_robot(human)[0]
    changed = human.copy()
    changed[:, 3:] += 0.5  # the right part's columns only
    after = model.map_to_robot(changed)[0]
    np.testing.assert_array_equal(after[:, :2], before[:, :2])
    assert not np.allclose(after[:, 2:], before[:, 2:])


def test_latents_samples_and_reconstruction_shapes(body_parts):
    model, human, robot = body_parts
    latents = model.latent(human)
    assert {k: v.shape for k, v in latents.items()} == {"left": (20, 2), "right": (20, 1)}
    samples = model.sample_robot(latents, n_samples=3, seed=1)
    assert samples.shape == (3, 20, 4)
    np.testing.assert_array_equal(samples, model.sample_robot(latents, n_samples=3, seed=1))
    rec = model.predict_human(latents)
    assert rec.shape == (20, 6)
    assert np.sqrt(np.mean((rec - human) ** 2)) < 0.5 * human.std()
    mean, _ = model.map_to_robot(human)
    assert rmse(mean, robot) < 0.3 * rmse(np.broadcast_to(robot.mean(0), robot.shape), robot)


def test_body_part_model_validates_its_inputs(body_parts):
    model, human, robot = body_parts
    fresh = BodyPartModel(BODY_PARTS, {"max_iter": 2}, human_dim=6, robot_names=list("abcd"))
    with pytest.raises(DataError):
        fresh.fit(human[:, :5], robot)
    with pytest.raises(DataError):
        fresh.fit(human, robot[:, :3])
    with pytest.raises(DataError, match="paired"):
        fresh.fit(human, robot[:-1])
    with pytest.raises(DataError):
        fresh.fit(np.where(np.eye(20, 6) > 0, np.nan, human), robot)
    with pytest.raises(DataError):
        model.latent(human[:, :4])
    with pytest.raises(ConfigError):
        model.latent(human, role="patient")


def test_adapted_role_is_listed(body_parts):
    model, human, _ = fitted_body_parts(max_iter=2)
    assert model.roles == ["therapist"]
    model.add_back_constraint("patient", parts=["left"])
    assert model.roles == ["therapist"]  # not in every part yet
    model.add_back_constraint("patient", parts=["right"])
    assert model.roles == ["patient", "therapist"]
    np.testing.assert_allclose(model.map_to_robot(human, "patient")[0], model.map_to_robot(human)[0], atol=1e-12)


def test_two_part_data_helper_is_paired():
    human, robot = body_part_data()
    assert human.shape == (20, 6) and robot.shape == (20, 4)
