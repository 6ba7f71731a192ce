"""The commands' top-level settings as typed dataclasses: their defaults live here, once.

Each command's primary config (``conf/<command>.yaml``) starts its defaults list with its schema
(``<command>_schema``, registered in Hydra's ConfigStore by :func:`register`: a command registers
only its own, code that composes configs itself registers what it composes), then the shared
base defaults (``conf/base/``), then its own file. The config groups (``data``, ``model``, ...)
keep their settings in their YAML files; a schema only says that they are there. A key that no
schema or group file names, or a value of the wrong type (``threads=abc``), fails when the
config is composed, before any work; :func:`rehabgp.cli.validate.prepare` turns it into one line.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, ClassVar, Dict, List, Optional

from omegaconf import MISSING

__all__ = ["SCHEMAS", "register"]


def _default(value: Any) -> Any:
    """A mutable default (a list or a dict) for a dataclass field."""
    return field(default_factory=lambda: value.copy())


@dataclass
class Run:
    """What every command has: where it reads and writes (``conf/paths``)."""

    paths: Any = MISSING


@dataclass
class Tracked(Run):
    """A command whose runs are MLflow runs (``conf/tracking``)."""

    tracking: Any = MISSING


@dataclass
class Job(Tracked):
    """A command that writes files and computes."""

    overwrite: bool = False  # replace existing outputs
    threads: Optional[int] = None  # torch and BLAS threads; null: the CPU affinity's cores (a sweep: cores // n_jobs)


@dataclass
class Training(Job):
    """A command that trains (or may train) the body-part model: its groups and the training settings."""

    data: Any = MISSING
    sensor: Any = MISSING
    robot: Any = MISSING
    body_parts: Any = MISSING
    kernel: Any = MISSING
    model: Any = MISSING
    seed: int = 0
    human_role: str = "therapist"  # the view the model's back constraint reads
    progress: bool = True  # a progress report of the fit


@dataclass
class Train(Training):
    #: a relative ``output`` goes into the run directory (each job of a sweep its own)
    OUTPUT_IN_RUN_DIR: ClassVar[bool] = True
    output: str = "model.pt"  # relative paths go into the run directory


@dataclass
class Imitation(Training):
    OUTPUT_IN_RUN_DIR: ClassVar[bool] = True
    imitation: Any = MISSING
    output: str = "model.pt"
    experiments: List[str] = _default(["imitation"])


@dataclass
class Demo(Imitation):
    adaptation: Any = MISSING
    assessment: Any = MISSING
    experiments: List[str] = _default(["mapping", "imitation", "transfer", "assessment"])


@dataclass
class Imitate(Training):
    #: the keys a default output's name is made of (``output`` unset): a sweep must vary one of them
    DEFAULT_OUTPUT_FROM: ClassVar[tuple] = ("exercise",)
    imitation: Any = MISSING
    experiments: List[str] = _default(["imitation"])
    exercise: Optional[str] = None
    model_path: Optional[str] = None  # null: train a model on the configured data first
    demos: Optional[str] = None  # new demonstrations: a recording, a folder of recordings or a glob (human only)
    rate: float = 30.0  # Hz of the written motion
    output: Optional[str] = None  # null: ideal_<exercise>.json in the launch directory
    safety: str = "limit"  # limit: clip to the joint limits and slow what is above max_speed; strict: refuse
    max_speed: Any = None  # deg/s: null (the robot's rated speeds), a number for every motor, or {motor: deg/s}


@dataclass
class Keraal(Training):
    results: str = "keraal_results.json"  # written into the run directory
    save_model: bool = False  # also write the trained model (model.pt) into the run directory
    gmr: Any = MISSING
    gpr: Any = MISSING
    holdout_folds: int = 3  # blocked k-fold hold-out of the frame-wise mappings (0: off)
    holdout_protocol: str = "blocks"  # blocks of every recording, or whole recordings (two of an exercise needed)
    reference_model: Optional[str] = None  # a model file trained elsewhere (the embedded default's): its row


@dataclass
class Predict(Job):
    model_path: str = MISSING
    input: str = MISSING  # a recording; - for frame lines (the model's sensor's text format) on standard input
    output: Optional[str] = None  # batch: the Move JSON to write (required); stream: JSON lines file (default stdout)
    role: Optional[str] = None  # back constraint to read the human with (therapist by default)
    fps: Optional[float] = None  # output frame rate; default the input's (stream: the sensor format's)
    safety: str = "limit"
    max_speed: Any = None
    stream: bool = False  # one frame per line, Kinect or Vicon text (also when follow is true or input is -)
    follow: bool = False  # tail a growing file until it has not grown for idle_timeout seconds
    idle_timeout: float = 2.0
    scale: Optional[float] = None  # fixed body scale (trunk length, metres); null: calibrate on the first frames
    calibration_frames: int = 30
    # batch: each frame's latent point refined on the human GP from the back constraint's (better on real
    # recordings unlike the training frames, docs/real_data.md; ~2 ms a frame); not with stream
    refine: bool = False


@dataclass
class Ideal:
    """The ideal latent trajectory X* an adaptation aims at."""

    alignment: str = "resample"  # X* against the patient's frames: resample (time normalisation) | dtw
    window: Optional[int] = None  # Sakoe-Chiba half-width for dtw
    n_components: Any = "bic"  # GMM components of the ideal trajectory (an int or bic)
    candidates: List[int] = _default(list(range(2, 11)))  # the numbers of components bic chooses from
    seed: int = 0


@dataclass
class Adapt(Job):
    OUTPUT_IN_RUN_DIR: ClassVar[bool] = True
    adaptation: Any = MISSING
    model_path: str = MISSING  # a model written by rehabgp-train (or an earlier rehabgp-adapt)
    patient: Any = MISSING  # the patient's recording(s): a file, a directory, or a list [a.txt,b.txt]
    exercise: str = MISSING
    role: str = "patient"  # the back constraint to fit (rehabgp-predict role=patient reads it)
    demonstrations: Any = None  # the therapist's correct recordings for X*; null: from the model's data source
    ideal: Ideal = field(default_factory=Ideal)
    reset: bool = False  # restart from the therapist's constraint even if the role exists
    output: str = "adapted.pt"  # relative paths go into the run directory
    seed: int = 0


@dataclass
class Assess(Job):
    assessment: Any = MISSING
    model_path: str = MISSING
    exercise: str = MISSING
    input: str = MISSING  # a recording, a directory of recordings or a glob ("recs/*.txt")
    output: str = MISSING  # one input: the report (.json; .anvil and .png beside it); several: a folder
    role: Optional[str] = None
    demonstrations: Any = None  # the therapist's correct recordings to calibrate on; null: the model's data source
    figures: bool = True  # a figure per repetition
    progress: bool = True  # a progress bar over several inputs
    seed: int = 0


@dataclass
class Camera:
    """The replay's camera: front, slightly from above; yaw > 0 moves towards the robot's left."""

    distance: Optional[float] = None  # null: framed to the robot's size
    yaw: float = 12.0
    pitch: float = -12.0
    target: Optional[List[float]] = None  # [x, y, z] metres; null: framed to the robot
    fov: float = 45.0


@dataclass
class Replay(Tracked):
    robot: Any = MISSING
    input: str = MISSING  # a Move JSON, a Poppy mov/exo, a .npz/.csv trajectory or a skeleton recording
    output_dir: str = "${paths.output_dir}"
    name: Optional[str] = None  # output file stem (default: the input's)
    motors: Optional[List[str]] = None  # replay only these motors (the others stay at 0 degrees)
    exo_fps: float = 30.0  # sampling rate of an exo program's trajectory
    fps: float = 20.0  # rendered frames per second (the report checks every trajectory frame)
    width: int = 320
    height: int = 240
    camera: Camera = field(default_factory=Camera)
    skeleton: Optional[str] = None  # a skeleton recording shown with the robot
    skeleton_mode: str = "side"  # side: second panel, same camera; overlay: drawn over the robot
    renderer: str = "auto"  # auto (TinyRenderer on CPU, EGL with a GPU) | tiny | egl
    gui: bool = False  # open the PyBullet GUI (needs a display) and play in real time
    gif: bool = True
    mp4: bool = True
    frames: bool = False  # also write every rendered frame as PNG
    collisions: bool = True  # check self-collisions at every trajectory frame
    progress: Optional[bool] = None  # a progress bar; null: for long replays, on a terminal
    overwrite: bool = False


@dataclass
class Samples(Run):
    data: Any = MISSING
    seed: int = 0
    output_dir: str = MISSING  # the folder to write into (relative to the launch directory); empty or new
    overwrite: bool = False


_HEADLINE = {
    "demo": ["imitation.mean.nrmse", "imitation.mean.rmse_deg", "baselines.no_latent.imitation_nrmse",
             "baselines.mean_demo.imitation_nrmse", "seconds"],
    "train": ["log_likelihood", "train_frames", "train_seconds"],
    "predict": ["frames", "safety.speed_limited_steps", "safety.clipped_angles", "unfamiliar"],
    "imitate": ["frames", "seconds", "mean_std_deg", "safety.speed_limited_steps"],
    "replay": ["replay.frames", "replay.limit_violations", "replay.speed_violation_runs", "replay.max_speed_ratio"],
    "adapt": ["frames", "seconds"],
}


@dataclass
class Compare(Tracked):
    metrics: Optional[List[str]] = None  # the columns; null: each listed command's headline metrics
    sort: Optional[str] = None  # a metric to sort by (added to the columns); null: newest first
    descending: bool = False
    limit: int = 100
    command: Optional[str] = None  # only the runs of this command (demo, train, predict, ...)
    status: Optional[str] = None  # only runs of this MLflow status (FINISHED, FAILED, RUNNING)
    run_name: Optional[str] = None  # the former name of command
    headline: Dict[str, List[str]] = field(default_factory=lambda: {k: list(v) for k, v in _HEADLINE.items()})


#: ``{primary config name: its schema}``
SCHEMAS: dict[str, type] = {"train": Train, "demo": Demo, "imitation": Imitation, "imitate": Imitate,
                            "keraal": Keraal, "predict": Predict, "adapt": Adapt, "assess": Assess,
                            "replay": Replay, "samples": Samples, "compare": Compare}


def register(*commands: str) -> None:
    """Store the schemas of ``commands`` in Hydra's ConfigStore as ``<command>_schema`` (idempotent).

    With no argument, every schema (for code that composes several configs, e.g. the tests). A
    command stores only its own (:func:`rehabgp.cli.app.hydra_command`): Hydra deep-copies the
    store's repository each time it reads a config group, over a hundred times for ``--help``, so
    each schema stored slows every composition.

    :raises ValueError: a name that is not in :data:`SCHEMAS`.
    """
    from hydra.core.config_store import ConfigStore

    unknown = [name for name in commands if name not in SCHEMAS]
    if unknown:
        raise ValueError(f"no schema for {', '.join(unknown)} (known: {', '.join(sorted(SCHEMAS))})")
    store = ConfigStore.instance()
    for name in commands or SCHEMAS:
        store.store(name=f"{name}_schema", node=SCHEMAS[name])
