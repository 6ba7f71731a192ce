"""The one entry-point registry robots, sensors, formats and experiments share."""
from __future__ import annotations

from dataclasses import dataclass
from importlib import metadata

import pytest

from rehabgp.entry_points import EntryPointRegistry
from rehabgp.errors import ConfigError, PluginError


@dataclass
class Thing:
    name: str
    version: int = 1


def _registry(monkeypatch, entry_points=()) -> EntryPointRegistry:
    eps = list(entry_points)
    monkeypatch.setattr(metadata, "entry_points", lambda group: [e for e in eps if e.group == group])
    return EntryPointRegistry("widget", "rehabgp.test_widgets", expected=Thing)


def test_entry_point_value_stays_a_string_until_looked_up(monkeypatch):
    fake = metadata.EntryPoint(name="lazy", value="no_such_module_for_rehabgp:make", group="rehabgp.test_widgets")
    reg = _registry(monkeypatch, [fake])
    assert reg.names() == ["lazy"]                 # listing imports nothing
    assert reg.targets["lazy"] == fake.value
    with pytest.raises(PluginError, match="widget plugin 'lazy'.*no_such_module_for_rehabgp"):
        reg.build("lazy")


def test_a_registration_wins_over_an_entry_point_of_the_same_name(monkeypatch):
    fake = metadata.EntryPoint(name="w", value="no_such_module_for_rehabgp:make", group="rehabgp.test_widgets")
    reg = _registry(monkeypatch, [fake])
    reg.register("w", lambda: Thing("w"))
    assert reg.build("w") == Thing("w")


def test_factory_errors_name_the_plugin(monkeypatch):
    reg = _registry(monkeypatch)

    def raising(**kwargs):
        raise RuntimeError("table missing")

    reg.register("raising", raising)
    reg.register("wrong_type", lambda: {"name": "x"})
    reg.register("strict", lambda: Thing("strict"))
    with pytest.raises(PluginError, match="'raising' failed to build: RuntimeError: table missing"):
        reg.build("raising")
    with pytest.raises(PluginError, match="'wrong_type' returned dict, expected Thing"):
        reg.build("wrong_type")
    with pytest.raises(PluginError, match="'strict' rejected its arguments \\['wings'\\]"):
        reg.build("strict", wings=True)


def test_versioned_names(monkeypatch):
    reg = _registry(monkeypatch)
    reg.register("w", lambda: Thing("w", 2))
    assert reg.split("w-v2") == ("w", 2) and reg.split("w") == ("w", None)
    assert reg.build("w-v2").version == 2
    with pytest.raises(PluginError, match="'w' is version 2, asked for v1"):
        reg.build("w-v1")
    reg.register("x-v3", lambda: Thing("x-v3"))     # a registered name is never split
    assert reg.split("x-v3") == ("x-v3", None)


def test_unknown_names_list_the_registered_ones(monkeypatch):
    reg = _registry(monkeypatch)
    reg.register("alpha", lambda: Thing("alpha"))
    with pytest.raises(PluginError, match="no widget named 'beta' \\(registered: alpha\\)"):
        reg.build("beta")
    with pytest.raises(PluginError, match="no widget named 'beta-v1'"):
        reg.resolve("beta-v1")
    users = EntryPointRegistry("choice", None, unknown_error=ConfigError)
    with pytest.raises(ConfigError, match="registered: none"):
        users.resolve("nope")


def test_double_registration_is_refused(monkeypatch):
    reg = _registry(monkeypatch)
    reg.register("twice", lambda: Thing("a"))
    with pytest.raises(PluginError, match="already registered"):
        reg.register("twice", lambda: Thing("b"))
    reg.register("twice", lambda: Thing("b"), overwrite=True)
    assert reg.build("twice").name == "b"


def test_resolve_returns_the_callable_and_caches_it(monkeypatch):
    reg = _registry(monkeypatch)
    reg.register("path", "os.path:join")
    import os

    assert reg.resolve("path") is os.path.join and reg.targets["path"] is os.path.join
    reg.register("constant", "os:sep", overwrite=True)
    with pytest.raises(PluginError, match="is not callable"):
        reg.resolve("constant")


def test_a_name_bound_to_data_is_returned_as_it_is(monkeypatch):
    reg = _registry(monkeypatch)
    thing = Thing("data", 3)
    reg.register("data", thing)
    reg.register("by_path", "tests_entry_points_data_module:THING")
    assert reg.build("data") is thing and reg.build("data-v3") is thing
    with pytest.raises(PluginError, match="registered as data and takes no arguments \\['x'\\]"):
        reg.build("data", x=1)
    import sys
    import types

    module = types.ModuleType("tests_entry_points_data_module")
    module.THING = thing
    monkeypatch.setitem(sys.modules, module.__name__, module)
    assert reg.build("by_path") is thing
