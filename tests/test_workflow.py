"""rehabgp.workflow helpers that do not need a trained model."""
from __future__ import annotations

import pytest
import torch
from omegaconf import OmegaConf

from rehabgp.threadpolicy import available_cores
from rehabgp.workflow import configure_threads


def test_configure_threads_sets_torch_and_follows_the_thread_policy_when_unset():
    before = torch.get_num_threads()
    try:
        assert configure_threads(OmegaConf.create({"threads": 1})) == 1
        assert torch.get_num_threads() == 1
        auto = configure_threads(OmegaConf.create({"threads": None}))  # rehabgp.threadpolicy.auto_threads
        assert 1 <= auto <= available_cores() and torch.get_num_threads() == auto
    finally:
        torch.set_num_threads(before)


def test_a_model_file_records_its_data_paths_absolute(tmp_path, monkeypatch):
    """A relative data.root (or data.manifest) is recorded as the folder it named from where training ran: the
    commands that read the training data again run from other folders."""
    from omegaconf import OmegaConf

    from rehabgp.workflow import _recorded_config

    monkeypatch.chdir(tmp_path)
    cfg = OmegaConf.create({"data": {"root": "data/keraal", "manifest": None, "stride": 3},
                            "paths": {"launch_dir": str(tmp_path)}, "seed": 0})
    recorded = _recorded_config(cfg)
    assert recorded["data"]["root"] == str(tmp_path.resolve() / "data" / "keraal")
    assert recorded["data"]["manifest"] is None and recorded["data"]["stride"] == 3 and "paths" not in recorded
    absolute = OmegaConf.create({"data": {"manifest": str(tmp_path / "m.csv")}})
    assert _recorded_config(absolute)["data"]["manifest"] == str(tmp_path / "m.csv")


def test_recordings_of_another_sensor_name_the_sensor_to_pass(tmp_path):
    """data.modality=vicon through the Kinect space: one line naming sensor=vicon (was: the Kinect joints the Vicon
    files lack), before any recording is read."""
    from rehabgp.errors import ConfigError
    from rehabgp.spaces.sensor import SensorSpace
    from rehabgp.workflow import build_source

    node = {"_target_": "rehabgp.data.keraal.KeraalSource", "root": str(tmp_path), "modality": "vicon",
            "sensor": None}
    with pytest.raises(ConfigError, match="data.modality=vicon reads vicon recordings, but the sensor is kinect_v2: "
                                          "pass sensor=vicon"):
        build_source(node, sensor=SensorSpace("kinect_v2"))
    assert build_source(node, sensor=SensorSpace("vicon")).modality == "vicon"  # the right sensor: built
    with pytest.raises(ConfigError, match="data.modality=vicon reads vicon recordings"):  # any case, as read
        build_source({**node, "modality": "Vicon"}, sensor=SensorSpace("kinect_v2"))
