"""The sensor registry's look-up: unknown names, and a plugin still registered the way sensors were before specs."""
from __future__ import annotations

import pytest

from rehabgp.errors import PluginError
from rehabgp.spaces.sensor import LEGACY_SPACE_GROUP, load_sensor


def test_an_unknown_sensor_lists_the_registered_ones():
    with pytest.raises(PluginError, match="no sensor named 'no_such_camera'.*kinect_v2"):
        load_sensor("no_such_camera")


def test_a_plugin_under_the_old_entry_point_group_is_told_what_changed(tmp_path, monkeypatch):
    dist = tmp_path / "old_camera_plugin-0.1.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: old-camera-plugin\nVersion: 0.1\n")
    (dist / "entry_points.txt").write_text(f"[{LEGACY_SPACE_GROUP}]\nold_camera = old_camera:OldCameraSpace\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    with pytest.raises(PluginError, match="old_camera.*'rehabgp.spaces'.*SensorSpec under 'rehabgp.sensors'"):
        load_sensor("old_camera")
