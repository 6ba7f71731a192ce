"""Sensors as data: a :class:`SensorSpec` says everything rehabgp knows of a skeleton sensor.

A sensor is its joint table, its body frame (root, hips, up axis, scale), its body parts, the
anatomical role of its joints, and the file formats it writes (a loader and how a file of it
is recognised). :class:`SensorSpace` turns any spec into the skeleton observation space; the
specs are registered by name (:data:`SENSORS`, entry-point group ``rehabgp.sensors``), as
robots are; :mod:`rehabgp.spaces.registry` holds the functions around it. See ``docs/sensor_plugins.md``.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

from rehabgp.data.recording import RecordingFormat
from rehabgp.entry_points import EntryPointRegistry
from rehabgp.errors import ConfigError, PluginError
from rehabgp.spaces.skeleton import SkeletonSpace

__all__ = ["SensorSpec", "SensorSpace", "SENSORS", "load_sensor", "check_sensor", "sensor_space_class"]


@dataclass(frozen=True)
class SensorSpec:
    """A skeleton sensor, as data.

    :param name: registry name (``name-v<version>`` also resolves).
    :param joints: the joints its files hold, in file order.
    :param root: the joint at the origin of the body frame.
    :param left_hip: the joint giving the pelvis' left side (the lateral axis runs from ``right_hip``).
    :param right_hip: the joint giving the pelvis' right side.
    :param trunk_chain: joints whose bone lengths sum to the body scale.
    :param up: the sensor's vertical in its own coordinates.
    :param nominal_scale: a typical trunk length in the sensor's units (decoding writes at it).
    :param feature_joints: the joints that become model features by default.
    :param body_parts: ``{part: [joints]}``, with the parts ``left_arm``, ``right_arm``, ``spine``.
    :param joint_roles: ``{role: joint}`` for robot retargeting and pose features (``root``,
        ``spine_mid``, ``spine_top``, ``neck``, ``head``, ``shoulder_``/``elbow_``/``wrist_``/
        ``hand_``/``thumb_`` + ``left``/``right``): the roles it has.
    :param midpoints: ``{derived joint: (a, b)}``: joints it lacks, computed as midpoints.
    :param limb_frame: the chest frame arm joints are read in (``left``, ``right``, ``bottom``,
        ``top``, ``roots``: ``{joint: its limb's root}``), or ``None``: every joint in the body frame.
    :param max_gap: longest run of untracked frames interpolated per joint.
    :param bones: ``(parent, child)`` pairs, for drawing.
    :param bone_tolerance: how far (a fraction) a limb bone's length may stray from the recording's
        median before a robot's retargeting treats the frame as a tracking error (``None``: never).
    :param formats: the file formats it writes.
    :param version: the spec's version.
    """

    name: str
    joints: tuple[str, ...]
    root: str
    left_hip: str
    right_hip: str
    trunk_chain: tuple[str, ...]
    up: tuple[float, float, float]
    nominal_scale: float
    feature_joints: tuple[str, ...]
    body_parts: Mapping[str, Sequence[str]]
    joint_roles: Mapping[str, str]
    midpoints: Mapping[str, tuple[str, str]] = field(default_factory=dict)
    limb_frame: Mapping[str, Any] | None = None
    max_gap: int = 15
    bones: tuple[tuple[str, str], ...] = ()
    bone_tolerance: float | None = 0.2
    formats: tuple[RecordingFormat, ...] = ()
    version: int = 1

    @property
    def all_joints(self) -> list[str]:
        """The file's joints, then the derived ones."""
        return list(self.joints) + [j for j in self.midpoints if j not in self.joints]


#: the sensors' registry: name -> a :class:`SensorSpec` (or a function returning one), group ``rehabgp.sensors``
SENSORS: EntryPointRegistry[SensorSpec] = EntryPointRegistry("sensor", "rehabgp.sensors", expected=SensorSpec)
# the core's own sensor (its embedded synthetic data and the Kinect text format) needs no installed metadata
SENSORS.register("kinect_v2", "rehabgp.spaces.kinect:KINECT_V2")


#: the entry-point group sensor plugins used before sensors became specs (they registered space classes)
LEGACY_SPACE_GROUP = "rehabgp.spaces"


def load_sensor(name: str) -> SensorSpec:
    """The :class:`SensorSpec` registered as ``name`` (``name-vN`` checks the version).

    :raises PluginError: also, naming the change, for a plugin still registered under the old group.
    """
    try:
        return SENSORS.build(name)
    except SENSORS.unknown_error:
        from importlib import metadata

        if any(ep.name == name for ep in metadata.entry_points(group=LEGACY_SPACE_GROUP)):
            raise PluginError(f"sensor {name!r} is registered under the entry-point group {LEGACY_SPACE_GROUP!r}, "
                              f"which registered space classes; a sensor is now a SensorSpec under "
                              f"{SENSORS.group!r} (docs/sensor_plugins.md)") from None
        raise


def check_sensor(spec: SensorSpec) -> None:
    """Check that a spec is usable by rehabgp; raise :class:`PluginError` saying what is wrong."""
    problems = []
    joints = spec.all_joints
    if len(set(joints)) != len(joints):
        problems.append("duplicate joint names")
    named = [spec.root, spec.left_hip, spec.right_hip, *spec.trunk_chain, *spec.feature_joints,
             *spec.joint_roles.values(), *(j for js in spec.body_parts.values() for j in js),
             *(j for pair in spec.midpoints.values() for j in pair), *(j for bone in spec.bones for j in bone)]
    if spec.limb_frame:
        lf = spec.limb_frame
        named += [lf["left"], lf["right"], lf["bottom"], lf["top"], *lf["roots"], *lf["roots"].values()]
    unknown = sorted({j for j in named if j not in joints})
    if unknown:
        problems.append(f"names joints it does not have: {unknown}")
    if len(spec.up) != 3 or not any(spec.up):
        problems.append(f"up {tuple(spec.up)} is not a 3-D direction")
    if spec.bone_tolerance is not None and not spec.bone_tolerance > 0:
        problems.append(f"bone_tolerance {spec.bone_tolerance} is not positive (or None)")
    if not spec.nominal_scale > 0:
        problems.append(f"nominal_scale {spec.nominal_scale} is not positive")
    if len(spec.trunk_chain) < 2:
        problems.append("trunk_chain needs two joints or more")
    missing = [p for p in ("left_arm", "right_arm", "spine") if p not in spec.body_parts]
    if missing:
        problems.append(f"body parts {missing} are missing")
    for fmt in spec.formats:
        if not isinstance(fmt, RecordingFormat) or not callable(fmt.load):
            problems.append(f"format {fmt!r} is not a RecordingFormat with a load function")
        elif not fmt.text_widths and fmt.json_detect is None:
            problems.append(f"format {fmt.name!r} says neither its text widths nor how to detect its JSON")
    if not spec.formats:
        problems.append("no file format")
    if problems:
        raise PluginError(f"sensor {spec.name!r}: " + "; ".join(problems))


class SensorSpace(SkeletonSpace):
    """The skeleton observation space of a sensor spec (its joints in the view-invariant body frame).

    :param sensor: a :class:`SensorSpec` or a registered sensor's name (``"vicon"``, ``"kinect_v2-v1"``).
    :param feature_joints: joints that become features (default: the spec's).
    :param name: the space's name (default: the sensor's).
    :param arm_frame: ``"chest"``: arm joints relative to their shoulder in the chest frame (needs a
        spec with a ``limb_frame``); ``"body"``: every joint in the pelvis frame; ``None``: the spec's.
    :param max_gap: longest untracked run interpolated (default: the spec's).
    :param smoothing: temporal Gaussian smoothing, seconds (see :class:`SkeletonSpace`).
    """

    def __init__(self, sensor: SensorSpec | str, feature_joints: Sequence[str] | None = None,
                 name: str | None = None, arm_frame: str | None = None, max_gap: int | None = None,
                 smoothing: float | None = None):
        if not isinstance(sensor, SensorSpec):
            sensor = load_sensor(str(sensor))
        if arm_frame not in (None, "chest", "body"):
            raise ConfigError(f"arm_frame must be 'chest', 'body' or null, got {arm_frame!r}")
        if arm_frame == "chest" and not sensor.limb_frame:
            raise ConfigError(f"sensor {sensor.name!r} has no chest frame: use arm_frame=body or null")
        self.spec = sensor
        self.joint_roles = dict(sensor.joint_roles)
        self.bone_tolerance = sensor.bone_tolerance
        limb = None if arm_frame == "body" or not sensor.limb_frame else dict(sensor.limb_frame)
        super().__init__(
            name=name or sensor.name, joints=sensor.all_joints, root=sensor.root, left_hip=sensor.left_hip,
            right_hip=sensor.right_hip, trunk_chain=list(sensor.trunk_chain), up=tuple(sensor.up),
            feature_joints=list(feature_joints or sensor.feature_joints), nominal_scale=sensor.nominal_scale,
            joint_parts={p: list(js) for p, js in sensor.body_parts.items()},
            max_gap=sensor.max_gap if max_gap is None else max_gap, limb_frame=limb, smoothing=smoothing,
            midpoints=sensor.midpoints)


def sensor_space_class(class_name: str, sensor: "SensorSpec | str", doc: str) -> type[SensorSpace]:
    """A :class:`SensorSpace` fixed to one registered sensor, for code and model files that name a class.

    :param class_name: the class' name.
    :param sensor: the spec, or a registered sensor's name.
    :param doc: the class' docstring.
    """

    def __init__(self: SensorSpace, **kwargs: Any) -> None:
        SensorSpace.__init__(self, sensor, **kwargs)

    return type(class_name, (SensorSpace,), {"__init__": __init__, "__doc__": doc})
