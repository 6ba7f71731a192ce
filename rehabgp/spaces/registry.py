"""The sensor registry: :class:`~rehabgp.spaces.sensor.SensorSpec` instances found by name.

Packages declare ``[project.entry-points."rehabgp.sensors"] name = "module:SPEC"`` (a spec, or a
function returning one); entry points are read lazily, as the robots' are, and ``name-vN``
checks the spec's version. :func:`load_space` builds the observation space of a sensor.
"""
from __future__ import annotations

from typing import Any

from rehabgp.errors import PluginError
from rehabgp.spaces.sensor import SENSORS, SensorSpace, check_sensor, load_sensor

__all__ = ["SENSOR_ENTRY_POINT_GROUP", "SENSORS", "register_sensor", "load_sensor", "registered_sensors",
           "check_sensor", "load_space", "registered_spaces", "reads_format", "sensor_of_format",
           "space_of_recording"]

SENSOR_ENTRY_POINT_GROUP = SENSORS.group


def register_sensor(name: str, spec: Any, overwrite: bool = False) -> None:
    """Register a sensor: a :class:`~rehabgp.spaces.sensor.SensorSpec`, a function returning one, or
    ``"module:attr"`` naming either."""
    SENSORS.register(name, spec, overwrite)


def registered_sensors() -> list[str]:
    """Names of every registered sensor (entry points included); imports nothing."""
    return SENSORS.names()


def load_space(name: str, **kwargs: Any) -> SensorSpace:
    """The skeleton space of the sensor registered as ``name`` (``kwargs``: :class:`SensorSpace`'s)."""
    return SensorSpace(load_sensor(name), **kwargs)


#: the names :func:`load_space` accepts
registered_spaces = registered_sensors


def reads_format(spec: Any, modality: str) -> bool:
    """Whether the sensor ``spec`` writes the file format ``modality`` (its name or an alias, any case)."""
    modality = modality.lower()
    return any(modality in {f.name.lower(), *(a.lower() for a in f.aliases)} for f in spec.formats)


def sensor_of_format(modality: str) -> Any | None:
    """The spec of the registered sensor that writes the file format ``modality``, or ``None`` where none does."""
    for name in registered_sensors():
        try:
            spec = load_sensor(name)
        except PluginError:  # a broken plugin must not stop the others (as recording_formats skips it)
            continue
        if reads_format(spec, modality):
            return spec
    return None


def space_of_recording(recording: Any) -> SensorSpace | None:
    """The space of the registered sensor whose file format read ``recording`` (its ``modality``), or ``None``
    where none declares that format (an array built in memory, a format no sensor claims)."""
    modality = (getattr(recording, "metadata", None) or {}).get("modality")
    spec = sensor_of_format(str(modality)) if modality else None
    return None if spec is None else SensorSpace(spec)
