"""The robot registry: lazy entry points, broken plugins named in the error, versioned names."""
from __future__ import annotations

import subprocess
import sys
from importlib import metadata

import pytest

from rehabgp.errors import PluginError
from rehabgp.robots import registry
from rehabgp.robots import load_robot, register, registered_robots
from rehabgp.testing.robot_contract import RobotPluginContract  # noqa: F401  (the package ships it)


@pytest.fixture
def clean_registry(monkeypatch):
    """A registry with its state restored afterwards."""
    monkeypatch.setattr(registry, "_factories", dict(registry._factories))
    return registry


def test_poppy_is_an_installed_entry_point():
    eps = {ep.name: ep.value for ep in metadata.entry_points(group="rehabgp.robots")}
    assert eps.get("poppy_humanoid") == "rehabgp_plugins.poppy_humanoid:make_spec"
    assert "poppy_humanoid" in registered_robots()


def test_entry_points_are_loaded_lazily():
    code = ("import sys, rehabgp.robots as r; names = r.registered_robots(); "
            "print('poppy_humanoid' in names, 'rehabgp_plugins.poppy_humanoid' in sys.modules); "
            "r.load_robot('poppy_humanoid'); print('rehabgp_plugins.poppy_humanoid' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=True)
    assert out.stdout.split() == ["True", "False", "True"]


def test_entry_point_value_stays_a_string_until_looked_up(clean_registry, monkeypatch):
    fake = metadata.EntryPoint(name="lazy_bot", value="no_such_module_for_rehabgp:make_spec",
                               group="rehabgp.robots")
    monkeypatch.setattr(clean_registry, "_entry_points_loaded", False)
    monkeypatch.setattr(clean_registry.metadata, "entry_points", lambda group: [fake])
    assert "lazy_bot" in clean_registry.registered_robots()        # listing imports nothing
    assert clean_registry._factories["lazy_bot"] == fake.value
    with pytest.raises(PluginError, match="lazy_bot"):
        load_robot("lazy_bot")


def test_broken_plugin_names_itself(clean_registry):
    register("broken_import_bot", "rehabgp_plugins.no_such_plugin:make_spec")
    with pytest.raises(PluginError, match="broken_import_bot") as err:
        load_robot("broken_import_bot")
    assert "no_such_plugin" in str(err.value)


def test_factory_that_raises_names_itself(clean_registry):
    def bad_factory(**kwargs):
        raise RuntimeError("motor table missing")

    register("raising_bot", bad_factory)
    with pytest.raises(PluginError, match="raising_bot.*motor table missing"):
        load_robot("raising_bot")


def test_factory_returning_the_wrong_type(clean_registry):
    register("wrong_type_bot", lambda **kw: {"name": "x"})
    with pytest.raises(PluginError, match="wrong_type_bot.*RobotSpec"):
        load_robot("wrong_type_bot")


def test_unknown_arguments_are_a_plugin_error():
    with pytest.raises(PluginError, match="poppy_humanoid"):
        load_robot("poppy_humanoid", wings=True)


def test_versioned_names():
    assert load_robot("poppy_humanoid-v1").name == "poppy_humanoid"
    with pytest.raises(PluginError, match="version 1"):
        load_robot("poppy_humanoid-v2")
    with pytest.raises(PluginError, match="no robot named"):
        load_robot("no_such_robot-v1")


def test_unknown_robot_lists_the_registered_ones():
    with pytest.raises(PluginError, match="poppy_humanoid"):
        load_robot("no_such_robot")


def test_double_registration_is_refused(clean_registry):
    register("twice_bot", lambda **kw: None)
    with pytest.raises(PluginError, match="already registered"):
        register("twice_bot", lambda **kw: None)
    register("twice_bot", lambda **kw: None, overwrite=True)
