"""Building blocks shared by the commands: spaces, data, model, training, loading.

Everything is built from a composed Hydra config; nothing here parses the command line.
"""
from __future__ import annotations

import functools
import logging
import os
import time
from pathlib import Path
from typing import Any

import numpy as np
import torch
from omegaconf import DictConfig, OmegaConf

from rehabgp.data.datasets import PairedSource, select, training_arrays
from rehabgp.errors import ConfigError, DataError, ModelFileError
from rehabgp.models.body_parts import BodyPartModel, resolve_parts
from rehabgp.paths import output_path as resolve_output
from rehabgp.robots.registry import resolve_robot
from rehabgp.spaces.base import ObservationSpace
from rehabgp.spaces.robot import RobotJointSpace
from rehabgp.threadpolicy import auto_threads

__all__ = ["imitation_settings", "resolve_output", "build_checked", "configure_threads", "build_human_space",
           "build_robot_space", "build_source", "build_model",
           "training_source", "train", "TrainedModel", "load_trained", "container"]

log = logging.getLogger("rehabgp")


def container(node: Any) -> Any:
    """A plain resolved Python object from a config node."""
    if isinstance(node, DictConfig) or OmegaConf.is_config(node):
        return OmegaConf.to_container(node, resolve=True)
    return node


def configure_threads(cfg: DictConfig) -> int | None:
    """Set torch's and BLAS's thread counts from ``cfg.threads``.

    ``null``: :func:`~rehabgp.threadpolicy.auto_threads`, the cores of the process' affinity (all of an
    allocation's), divided among a Hydra multirun's parallel jobs (``hydra.launcher.n_jobs``) so that they do
    not oversubscribe the machine.
    """
    threads = cfg.get("threads")
    if threads is not None and (isinstance(threads, bool) or not isinstance(threads, int) or threads < 1):
        raise ConfigError(f"threads must be an integer >= 1, or null for the CPU affinity's cores, got {threads!r}")
    if not threads:
        threads = auto_threads()
        try:
            from hydra.core.hydra_config import HydraConfig
            from hydra.types import RunMode

            hc = HydraConfig.get()
            if hc.mode == RunMode.MULTIRUN:
                n_jobs = int(hc.launcher.get("n_jobs", 1) or 1)
                threads = auto_threads(jobs=n_jobs)
        except Exception:  # not running under Hydra
            pass
    if threads:
        torch.set_num_threads(int(threads))
        try:
            from threadpoolctl import threadpool_limits

            threadpool_limits(int(threads))
        except ImportError:  # pragma: no cover - threadpoolctl is a dependency
            pass
    return int(threads) if threads else None


def build_checked(node: Any, group: str, expected: type, what: str) -> Any:
    """The object a ``_target_`` config node builds, refused in one line unless it is an ``expected``.

    :param group: the config group, for the messages (``"sensor"``).
    :param what: what the target must name, for the messages (``"an observation space class"``).
    """
    data = container(node)
    if not isinstance(data, dict) or "_target_" not in data:
        raise ConfigError(f"{group} config needs a _target_ naming {what}, got {data!r}")
    built = _instantiate(data)
    if not isinstance(built, expected):
        raise ConfigError(f"{group} config built {type(built).__name__}, not an {expected.__name__}")
    return built


def build_human_space(sensor_cfg: Any) -> ObservationSpace:
    """The human observation space from a ``sensor`` config node (``_target_`` + arguments)."""
    return build_checked(sensor_cfg, "sensor", ObservationSpace, "an observation space class")


def build_robot_space(robot_cfg: Any) -> RobotJointSpace:
    """The robot joint space from a ``robot`` config node (``name`` plus plugin arguments)."""
    node = container(robot_cfg)
    motors = node.get("motors") if isinstance(node, dict) else None
    return RobotJointSpace(resolve_robot(node), motors=motors)


def build_source(data_cfg: Any, sensor: ObservationSpace | None = None, robot: Any = None) -> PairedSource:
    """The paired dataset from a ``data`` config node (``_target_`` + arguments).

    :param sensor: the human space already built, given to a source that takes a ``sensor`` instead of
        its config node (so the space is built once).
    :param robot: likewise the robot spec, for a source that takes a ``robot``.
    """
    node = {k: v for k, v in dict(container(data_cfg)).items() if k not in ("stride", "name")}
    if sensor is not None and node.get("modality"):
        _check_modality(str(node["modality"]), sensor)
    built = {}
    for key, obj in (("sensor", sensor), ("robot", robot)):
        if obj is not None and key in node:
            node.pop(key)
            built[key] = obj
    return _instantiate(node, **built)


def _check_modality(modality: str, sensor: ObservationSpace) -> None:
    """The recordings a source reads (``data.modality``) must be the configured sensor's: Vicon files read
    through the Kinect space lack its joints, and the error would name joints, not the fix."""
    from rehabgp.spaces.registry import reads_format, sensor_of_format

    spec = getattr(sensor, "spec", None)
    if spec is None or reads_format(spec, modality):
        return
    other = sensor_of_format(modality)
    if other is not None:
        modality = modality.lower()  # as the sources read it (data.modality=Vicon is vicon)
        raise ConfigError(f"data.modality={modality} reads {other.name} recordings, but the sensor is "
                          f"{spec.name}: pass sensor={other.name}")


def _instantiate(node: Any, **objects: Any) -> Any:
    """``hydra.utils.instantiate`` that lets the project's own errors through unwrapped.

    :param objects: arguments that are built objects, not config nodes.
    """
    from hydra.errors import InstantiationException
    from hydra.utils import instantiate

    from rehabgp.errors import RehabgpError

    try:
        if objects:  # built objects stay out of OmegaConf (it would turn a dataclass spec into a config)
            build = instantiate({**node, "_partial_": True})
            try:
                return build(**objects)
            except TypeError as exc:
                raise ConfigError(f"cannot build {node.get('_target_')!r} from the config: {exc}") from exc
        return instantiate(node)
    except InstantiationException as exc:
        cause = exc.__cause__
        if isinstance(cause, RehabgpError):
            raise cause from None
        raise ConfigError(f"cannot build {node.get('_target_')!r} from the config: {cause or exc}") from exc


def build_model(cfg: DictConfig, human_space: ObservationSpace, robot_space: RobotJointSpace) -> BodyPartModel:
    """The body-part model of ``cfg.body_parts`` over the built spaces.

    ``cfg.model`` is built here, once: its ``_target_`` (a :class:`~rehabgp.models.SharedGPLVM` class) with
    its arguments, ``_partial_`` since the data and each part's latent dimension come at run time; every
    body part is one such model.
    """
    from rehabgp.models import SharedGPLVM

    parts = resolve_parts(container(cfg.body_parts), human_space, robot_space)
    node = container(cfg.model)
    if not isinstance(node, dict) or "_target_" not in node:
        raise ConfigError(f"model config needs a _target_ naming the SharedGPLVM class, got {node!r}")
    factory = _instantiate({**node, "_partial_": True, "_convert_": "all"})
    if not (isinstance(factory, functools.partial) and isinstance(factory.func, type)
            and issubclass(factory.func, SharedGPLVM)):
        raise ConfigError(f"model config's _target_ {node['_target_']!r} is not SharedGPLVM (the model of each body part)")
    return BodyPartModel(parts, dict(factory.keywords), human_view=str(cfg.human_role), robot_view="robot",
                         human_dim=human_space.dim, robot_names=robot_space.motors,
                         human_names=human_space.feature_names)


class TrainedModel:
    """A fitted body-part model with the spaces it reads and writes."""

    def __init__(self, model: BodyPartModel, human_space: ObservationSpace, robot_space: RobotJointSpace,
                 metadata: dict[str, Any]):
        self.model = model
        self.human_space = human_space
        self.robot_space = robot_space
        self.metadata = metadata

    def map_recording(self, recording: Any, role: str | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Robot angles (mean, variance) of a human recording."""
        return self.model.map_to_robot(self.human_space.encode(recording), role)

    def save(self, path: str | os.PathLike, overwrite: bool = False) -> None:
        self.model.save(path, overwrite=overwrite, metadata=self.metadata)


def training_source(cfg: DictConfig) -> PairedSource:
    """``cfg.data``'s source with every recording read and at least one training sequence of ``cfg.human_role``:
    what a command calls before it opens its run, so that bad data is said in one line and no failed run is
    left behind. Give it to :func:`train` (``source=``)."""
    configure_threads(cfg)  # reading and pairing the recordings keep to threads= as the fit does
    human_space = build_human_space(cfg.sensor)
    robot_space = build_robot_space(cfg.robot)
    source = build_source(cfg.data, sensor=human_space, robot=robot_space.spec)
    role = str(cfg.human_role)
    if not select(source.sequences(), role=role, split="train"):
        raise DataError(f"the data have no {role} training sequence (human_role={role})")
    data_stride(cfg)
    build_model(cfg, human_space, robot_space)  # its arguments are checked as it is built
    return source


def data_stride(cfg: DictConfig) -> int:
    """``cfg.data.stride``: every stride-th frame trains (an integer ``>= 1``; absent or null: 1)."""
    stride = cfg.data.get("stride", 1)
    if stride is None:
        return 1
    if isinstance(stride, bool) or not isinstance(stride, int) or stride < 1:
        raise ConfigError(f"data.stride must be an integer >= 1 (every stride-th frame trains), got {stride!r}")
    return stride


def train(cfg: DictConfig, source: PairedSource | None = None, progress: bool | None = None
          ) -> tuple[TrainedModel, dict[str, float], PairedSource]:
    """Fit the body-part model on the training sequences of ``cfg.data``'s role.

    :returns: the trained model, training metrics, and the data source.
    """
    configure_threads(cfg)
    torch.manual_seed(int(cfg.seed))
    human_space = build_human_space(cfg.sensor)
    robot_space = build_robot_space(cfg.robot)
    source = source or build_source(cfg.data, sensor=human_space, robot=robot_space.spec)
    role = str(cfg.human_role)
    train_seqs = select(source.sequences(), role=role, split="train")
    stride = data_stride(cfg)
    H, R = training_arrays(train_seqs, human_space, robot_space, stride=stride)
    model = build_model(cfg, human_space, robot_space)
    show = bool(cfg.progress) if progress is None else progress
    start = time.perf_counter()
    model.fit(H, R, progress=show)
    seconds = time.perf_counter() - start
    # fitted on a GPU (model.device): the rest of the run (adaptation, the small-batch numpy path, the model file)
    # works on the CPU, so the fitted parts come back to it
    model.to_device("cpu")
    metrics: dict[str, float] = {"train_frames": float(H.shape[0]), "train_seconds": seconds,
                                 "log_likelihood": model.log_likelihood(), "threads": float(torch.get_num_threads()),
                                 "fit_workers": float(model.fit_workers), "fit_threads": float(model.fit_threads)}
    for name, part in model.parts.items():
        fr = part.fit_result
        metrics[f"{name}.log_likelihood"] = fr.log_likelihood
        metrics[f"{name}.iterations"] = float(fr.iterations)
        metrics[f"{name}.seconds"] = fr.seconds
    from rehabgp.evaluation.coverage import FeatureDensity, training_summary

    metadata = {"sensor": container(cfg.sensor), "robot": container(cfg.robot),
                "body_parts": container(cfg.body_parts), "human_role": role,
                "trained_on": training_summary(train_seqs, container(cfg.data), str(human_space.name),
                                               stride, H.shape[0]),
                "human_density": FeatureDensity.fit(H).to_dict(),
                "config": _recorded_config(cfg)}
    return TrainedModel(model, human_space, robot_space, metadata), metrics, source


#: the data config's keys that name a file or folder (read relative to the working directory)
DATA_PATH_KEYS = ("root", "manifest")


def _recorded_config(cfg: DictConfig) -> dict[str, Any]:
    """The config a model file records, its data paths made absolute: the commands that read the training data
    again (assess, adapt, imitate without ``demos=``) run from other folders than ``rehabgp-train`` did."""
    config = container(cfg) if "paths" not in cfg else {k: container(v) for k, v in cfg.items() if k != "paths"}
    data = config.get("data") if isinstance(config, dict) else None
    if isinstance(data, dict):
        for key in DATA_PATH_KEYS:
            value = data.get(key)
            if isinstance(value, str) and value not in ("", "???") and not os.path.isabs(os.path.expanduser(value)):
                data[key] = str(Path(os.path.expanduser(value)).resolve())
    return config


def load_trained(path: str | os.PathLike) -> TrainedModel:
    """A model file written by ``rehabgp-train`` with the spaces named in its metadata."""
    model = BodyPartModel.load(path)
    meta = getattr(model, "file_metadata", {}) or {}
    if "sensor" not in meta or "robot" not in meta:
        raise ModelFileError(f"{path}: model file lacks its sensor and robot description (not written by rehabgp-train)")
    human_space = build_human_space(meta["sensor"])
    robot_space = build_robot_space(meta["robot"])
    if human_space.dim != model.human_dim:
        raise ModelFileError(f"{path}: the model reads {model.human_dim} human features but its sensor space gives "
                             f"{human_space.dim}")
    return TrainedModel(model, human_space, robot_space, meta)


def imitation_settings(cfg: DictConfig) -> dict[str, Any]:
    """The GMM/GMR settings of the ideal motion and Table 1: ``cfg.imitation`` (``conf/imitation/``), resolved."""
    if cfg.get("imitation") is None:
        raise ConfigError("this config has no imitation settings (the imitation group, e.g. imitation=gmr)")
    return dict(container(cfg.imitation))
