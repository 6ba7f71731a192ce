"""The sensor registry: :class:`~rehabgp.spaces.sensor.SensorSpec` factories found by name.

Packages declare ``[project.entry-points."rehabgp.sensors"] name = "module:factory"`` (the
factory returns a spec); entry points are read lazily, as the robots' are, and ``name-vN``
checks the spec's version. :func:`load_space` builds the observation space of a sensor.
"""
from __future__ import annotations

from typing import Any

from rehabgp.entry_points import EntryPointRegistry
from rehabgp.spaces.sensor import SensorSpace, SensorSpec, check_sensor

__all__ = ["SENSOR_ENTRY_POINT_GROUP", "SENSORS", "register_sensor", "load_sensor", "registered_sensors",
           "check_sensor", "load_space", "registered_spaces"]

SENSOR_ENTRY_POINT_GROUP = "rehabgp.sensors"
#: the sensors' registry: name -> factory returning a :class:`SensorSpec`
SENSORS: EntryPointRegistry[SensorSpec] = EntryPointRegistry("sensor", SENSOR_ENTRY_POINT_GROUP,
                                                             expected=SensorSpec)
# the core's own sensor (its embedded synthetic data and the Kinect text format) needs no installed metadata
SENSORS.register("kinect_v2", "rehabgp.spaces.kinect:KINECT_V2")


def register_sensor(name: str, factory: Any, overwrite: bool = False) -> None:
    """Register a sensor: ``factory()`` (a callable or ``"module:attr"``) returns its :class:`SensorSpec`."""
    SENSORS.register(name, factory, overwrite)


def registered_sensors() -> list[str]:
    """Names of every registered sensor (entry points included); imports nothing."""
    return SENSORS.names()


def load_sensor(name: str) -> SensorSpec:
    """The :class:`SensorSpec` registered as ``name`` (``name-vN`` checks the version)."""
    return SENSORS.build(name)


def load_space(name: str, **kwargs: Any) -> SensorSpace:
    """The skeleton space of the sensor registered as ``name`` (``kwargs``: :class:`SensorSpace`'s)."""
    return SensorSpace(load_sensor(name), **kwargs)


#: the names :func:`load_space` accepts
registered_spaces = registered_sensors
