"""The pairing the dataset sources use: :func:`~rehabgp.data.pairing.align_pair` with fixed options."""
from __future__ import annotations

import logging
from typing import Any, Mapping

from rehabgp.data.pairing import _FEATURES, ALIGNMENTS, align_pair, resolve_robot, robot_pose_features
from rehabgp.data.recording import Recording
from rehabgp.errors import ConfigError

__all__ = ["PairAligner"]

# the pairing's own logger: its messages read as they did when this lived in rehabgp.data.pairing
log = logging.getLogger("rehabgp.data.pairing")


class PairAligner:
    """:func:`align_pair` with fixed options, for the dataset sources.

    :param alignment: ``"resample"`` or ``"dtw"``.
    :param robot: the robot (a name, a config mapping or a spec; see :func:`rehabgp.robots.resolve_robot`);
        DTW needs one, for its retargeting.
    :param features: DTW features, ``"angles"`` or ``"pose"`` (``"pose"`` falls back to
        ``"angles"``, with a log message, for a robot that offers no pose features).
    :param mirror: ``False``, ``True`` or ``"auto"`` (DTW only: time normalisation never mirrors).
    :param window: DTW band half-width (frames).
    :param sensor: a skeleton space (or its config) for the retargeting, if not Kinect v2.
    """

    def __init__(self, alignment: str = "resample", robot: Any = None, features: str = "angles",
                 mirror: bool | str = False, window: int | None = None, sensor: Any = None):
        if alignment not in ALIGNMENTS:
            raise ConfigError(f"alignment must be one of {list(ALIGNMENTS)}, got {alignment!r}")
        if features not in _FEATURES:
            raise ConfigError(f"dtw_features must be one of {list(_FEATURES)}, got {features!r}")
        if isinstance(mirror, str) and mirror.lower() in ("true", "false"):
            mirror = mirror.lower() == "true"
        if mirror not in (True, False, "auto"):
            raise ConfigError(f"mirror must be true, false or 'auto', got {mirror!r}")
        self.alignment, self.features, self.mirror, self.window = alignment, features, mirror, window
        self._robot_cfg = robot
        self._spec = None
        self.sensor = _space(sensor)

    @property
    def spec(self) -> Any:
        if self._spec is None:
            self._spec = resolve_robot(self._robot_cfg)
        return self._spec

    def _dtw_spec(self) -> Any:
        spec = self.spec
        if spec is None:
            raise ConfigError("DTW pairing needs a robot (robot=<name>) for its retargeting; or alignment=resample")
        return spec

    def __call__(self, human: Recording, robot: Recording) -> Recording:
        if self.alignment == "resample":
            return align_pair(human, robot, "resample")
        spec = self._dtw_spec()
        features = self.features
        if features == "pose" and robot_pose_features(spec) is None:
            log.info("robot %s offers no pose features: DTW on motor angles", spec.name)
            features = "angles"
        return align_pair(human, robot, "dtw", spec, features=features, mirror=self.mirror, window=self.window,
                          space=self.sensor)


def _space(sensor: Any) -> Any:
    """A skeleton space for the retargeting from a space, a ``_target_`` config or ``None``.

    The space returned does not smooth in time, whatever the sensor config says (see the comment below).
    """
    if sensor is None:
        return None
    try:
        from omegaconf import OmegaConf

        if OmegaConf.is_config(sensor):
            sensor = OmegaConf.to_container(sensor, resolve=True)
    except ImportError:  # pragma: no cover
        pass
    if isinstance(sensor, Mapping):
        if "_target_" not in sensor:
            raise ConfigError(f"sensor config needs a _target_, got {dict(sensor)!r}")
        from hydra.utils import instantiate

        sensor = instantiate(dict(sensor))
    if not hasattr(sensor, "body_positions"):
        return None  # not a skeleton space the retargeting can read positions from
    if getattr(sensor, "smoothing", None):
        # the pairing aligns the recorded positions: a model's input filter must not move its ground truth
        import copy

        sensor = copy.copy(sensor)
        sensor.smoothing = None
    return sensor
