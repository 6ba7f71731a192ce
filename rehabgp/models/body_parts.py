"""One shared GP-LVM per body part, composed into a model of whole poses.

Bodies move their parts independently, so the default model has one 2-D latent
space per part (left arm, right arm, spine). Each part reads its own human
feature columns and predicts its own robot motors; the robot columns of the
parts partition the robot space, so full robot poses are reassembled exactly.
The partition comes from a ``body_parts`` config mapped through the spaces'
item names to column lists (see :func:`resolve_parts`), never hand-indexed.
"""
from __future__ import annotations

from typing import Any, Mapping, Sequence

import numpy as np
import torch
from threadpoolctl import threadpool_limits
from torch import nn

from rehabgp.concurrency import part_workers
from rehabgp.errors import ConfigError, DataError
from rehabgp.models.device import resolve_device
from rehabgp.models.gplvm import SharedGPLVM
from rehabgp.models.inference import finite as _finite
from rehabgp.models.part_specs import BodyPart, part_spec, resolve_parts
from rehabgp.models.persistence import ModelFile
from rehabgp.models.progress import FitProgress
from rehabgp.models.refine import refine_latent

__all__ = ["BodyPart", "BodyPartModel", "resolve_parts"]


def _refine_options(refine: Any) -> dict[str, Any] | None:
    """:func:`~rehabgp.models.refine.refine_latent` options of a ``refine`` argument (``None``: off)."""
    if refine is None or refine is False:
        return None
    if refine is True:
        return {}
    if hasattr(refine, "items"):
        return dict(refine)
    raise ConfigError(f"refine must be null, true/false or a mapping of refine_latent options, got {refine!r}")


class BodyPartModel(ModelFile, nn.Module):
    """A :class:`SharedGPLVM` per body part over a human view and a robot view.

    :param parts: ``{part: {"human": [cols], "robot": [cols], "latent_dim": int | None}}``.
    :param model: :class:`SharedGPLVM` constructor arguments shared by all parts.
    :param human_view: name of the human (back-constrained) view, e.g. ``"therapist"``.
    :param robot_view: name of the robot view.
    :param human_dim: number of human feature columns.
    :param robot_names: robot motor names (column order of the robot space).
    :param human_names: human feature names.
    """

    def __init__(self, parts: Mapping[str, Mapping[str, Any]], model: Mapping[str, Any] | None = None,
                 human_view: str = "therapist", robot_view: str = "robot", human_dim: int | None = None,
                 robot_names: Sequence[str] | None = None, human_names: Sequence[str] | None = None):
        super().__init__()
        if not parts:
            raise ConfigError("a body-part model needs at least one part")
        self.part_specs = {p: part_spec(p, s, human_dim, None if robot_names is None else len(robot_names))
                           for p, s in parts.items()}
        self.model_config = {k: v for k, v in dict(model or {}).items() if not str(k).startswith("_")}
        self.human_view = human_view
        self.robot_view = robot_view
        self.robot_names = list(robot_names) if robot_names is not None else None
        self.human_names = list(human_names) if human_names is not None else None
        n_robot = max(c for s in self.part_specs.values() for c in s["robot"]) + 1
        self.robot_dim = len(self.robot_names) if self.robot_names is not None else n_robot
        self.human_dim = human_dim if human_dim is not None else (
            max(c for s in self.part_specs.values() for c in s["human"]) + 1)
        covered = sorted(c for s in self.part_specs.values() for c in s["robot"])
        if covered != list(range(self.robot_dim)):
            raise ConfigError(f"body parts must cover every robot column exactly once; they cover {covered} "
                              f"of {self.robot_dim}")
        self.parts = nn.ModuleDict()
        for name, spec in self.part_specs.items():
            cfg = dict(self.model_config)
            if spec["latent_dim"]:
                cfg["latent_dim"] = int(spec["latent_dim"])
            self.parts[name] = SharedGPLVM(**cfg)

    @property
    def part_names(self) -> list[str]:
        return list(self.part_specs)

    def _check(self, array: Any, dim: int, what: str) -> np.ndarray:
        arr = np.asarray(array, dtype=np.float64)
        if arr.ndim == 1:
            arr = arr[None, :]
        if arr.ndim != 2 or arr.shape[1] != dim:
            raise DataError(f"{what}: expected (T, {dim}) features, got shape {arr.shape}")
        _finite(arr, what)
        return arr

    def fit(self, human: Any, robot: Any, max_iter: int | None = None, progress: bool = False,
            workers: int | None = None) -> "BodyPartModel":
        """Fit every part on paired human features ``(N, D_h)`` and robot angles ``(N, D_r)``.

        The parts are independent, so they are fitted concurrently: ``workers`` threads (default: one per
        part where the parts number at most twice torch's threads, else torch's thread count), each running
        its linear algebra on ``threads // workers`` threads (at least one). Every part's arithmetic is the same whatever the number of workers (a single-threaded
        factorisation does not depend on what runs beside it), so the fit is deterministic.

        :param progress: one bar (or, off a terminal, one line per update) for the whole fit: ``part k/n``
            and the time left.
        :param workers: parts fitted at once (``1``: one after the other with all threads).
        """
        if np.ndim(human) != 2 or np.ndim(robot) != 2:  # one frame is no training set: no (D,) shorthand here
            raise DataError(f"fit needs (N, D) arrays of paired frames, got shapes {np.shape(human)} and "
                            f"{np.shape(robot)}")
        human = self._check(human, self.human_dim, "human features")
        robot = self._check(robot, self.robot_dim, "robot angles")
        if human.shape[0] != robot.shape[0]:
            raise DataError(f"{human.shape[0]} human frames but {robot.shape[0]} robot frames (rows must be paired)")
        threads = torch.get_num_threads()
        if workers is None:
            workers = part_workers(len(self.part_specs), threads)
        workers = min(len(self.part_specs), max(1, int(workers)))
        names = list(self.part_specs)
        budget = [self.parts[n].max_iter if max_iter is None else int(max_iter) for n in names]
        bar = FitProgress(names, budget) if progress else None
        #: how the last fit ran: parts at once, and torch threads per part
        self.fit_workers, self.fit_threads = workers, threads if workers == 1 else max(1, threads // workers)

        def fit_part(name: str, part_threads: int | None) -> None:
            if part_threads is not None:  # per thread: OpenMP's team size is a property of the calling thread
                torch.set_num_threads(part_threads)
            spec = self.part_specs[name]

            def report(n: int, nll: float) -> None:
                bar.update(name, n, nll)

            if bar is not None:
                bar.start(name)
            try:
                self.parts[name].fit({self.human_view: human[:, spec["human"]],
                                      self.robot_view: robot[:, spec["robot"]]},
                                     back_view=self.human_view, max_iter=max_iter,
                                     progress=report if bar is not None else False)
            finally:
                if bar is not None:
                    bar.finish(name)

        try:
            if workers == 1:
                for name in names:
                    fit_part(name, None)
            else:
                from concurrent.futures import ThreadPoolExecutor

                per = max(1, threads // workers)
                with threadpool_limits(per), ThreadPoolExecutor(workers, thread_name_prefix="part") as pool:
                    futures = [pool.submit(fit_part, name, per) for name in names]
                    for future in futures:  # in order: the first part's error is raised
                        future.result()
        finally:
            torch.set_num_threads(threads)
            if bar is not None:
                bar.close()
        return self

    def to_device(self, device: str = "cpu") -> "BodyPartModel":
        """Move every part to ``device`` (:meth:`SharedGPLVM.to_device`), in place; a part already there is left as
        it is. Returns the model."""
        target = resolve_device(device)
        for part in self.parts.values():
            if part.device != target:
                part.to_device(target)
        return self

    def log_likelihood(self) -> float:
        return float(sum(m.log_likelihood() for m in self.parts.values()))

    def latent(self, human: Any, role: str | None = None, refine: Any = None) -> dict[str, np.ndarray]:
        """``{part: (T, Q_part)}`` latent points of human features through the ``role`` back constraint.

        :param refine: ``None`` / ``False`` (default): the back constraint's points; ``True`` or a mapping of
            :func:`~rehabgp.models.refine.refine_latent` options (``steps``, ``objective``, ``anchor``): each
            frame's point refined from there on its part's human GP (the view the role's constraint reads).
        """
        role = role or self.human_view
        human = self._check(human, self.human_dim, "human features")
        options = _refine_options(refine)
        out = {}
        for name, spec in self.part_specs.items():
            part, features = self.parts[name], human[:, spec["human"]]
            X = part.latent({role: features})
            if options is not None:
                X = refine_latent(part, features, X, view=part.back_data_view(role), **options)
            out[name] = X
        return out

    def predict_robot(self, latents: Mapping[str, np.ndarray], include_noise: bool = False
                      ) -> tuple[np.ndarray, np.ndarray]:
        """Full robot poses: mean and variance ``(T, D_r)`` reassembled from the parts."""
        missing = [name for name in self.part_specs if name not in latents]
        if missing:
            raise ConfigError(f"latent points of every part are needed; missing {missing} (have {sorted(latents)})")
        parts = {name: self.parts[name].predict(self.robot_view, latents[name], include_noise=include_noise)
                 for name in self.part_specs}
        return (self.robot_columns({name: mv[0] for name, mv in parts.items()}),
                self.robot_columns({name: mv[1] for name, mv in parts.items()}))

    def robot_columns(self, per_part: Mapping[str, np.ndarray]) -> np.ndarray:
        """``(..., T, D_r)`` full robot arrays from each part's ``(..., T, d_part)`` columns (``{part: array}``)."""
        first = next(iter(per_part.values()))
        out = np.zeros((*first.shape[:-1], self.robot_dim))
        for name, spec in self.part_specs.items():
            out[..., spec["robot"]] = per_part[name]
        return out

    def expected_robot(self, latents: Mapping[str, np.ndarray], covs: Mapping[str, np.ndarray]) -> np.ndarray:
        """Full robot poses ``(T, D_r)``: each part's expected mean at ``x_t ~ N(latents_t, covs_t)``."""
        return self.robot_columns({name: self.parts[name].predict_expected(self.robot_view, latents[name], covs[name])
                                    for name in self.part_specs})

    def map_to_robot(self, human: Any, role: str | None = None, refine: Any = None) -> tuple[np.ndarray, np.ndarray]:
        """Human features -> latent points (``refine``: see :meth:`latent`) -> robot mean and variance."""
        return self.predict_robot(self.latent(human, role, refine=refine))

    def sample_robot(self, latents: Mapping[str, np.ndarray], n_samples: int = 10, seed: int = 0) -> np.ndarray:
        """Joint posterior samples of whole robot sequences, ``(n_samples, T, D_r)``."""
        return self.robot_columns({name: self.parts[name].sample(self.robot_view, latents[name], n_samples,
                                                                  seed=seed + 7919 * k)
                                    for k, name in enumerate(self.part_specs)})

    def predict_human(self, latents: Mapping[str, np.ndarray]) -> np.ndarray:
        """Human features reconstructed from latent points (columns shared by parts are averaged)."""
        T = next(iter(latents.values())).shape[0]
        total = np.zeros((T, self.human_dim))
        count = np.zeros(self.human_dim)
        for name, spec in self.part_specs.items():
            mu, _ = self.parts[name].predict(self.human_view, latents[name])
            total[:, spec["human"]] += mu
            count[spec["human"]] += 1
        count[count == 0] = np.nan
        return total / count

    def add_back_constraint(self, name: str, source: str | None = None, parts: Sequence[str] | None = None) -> None:
        """Add a back constraint ``name`` (e.g. ``"patient"``) to every part (or to ``parts``)."""
        for part in parts or self.part_names:
            self.parts[part].add_back_constraint(name, source or self.human_view)

    @property
    def roles(self) -> list[str]:
        """Back-constrained roles available in every part."""
        sets = [set(m.back_constraints) for m in self.parts.values()]
        return sorted(set.intersection(*sets))

    # ------------------------------------------------------------------ persistence
    def state(self) -> dict[str, Any]:
        tensors = {}
        structure = {"parts": {}, "human_view": self.human_view, "robot_view": self.robot_view,
                     "human_dim": self.human_dim, "robot_names": self.robot_names, "human_names": self.human_names,
                     "part_specs": self.part_specs}
        for name, model in self.parts.items():
            st = model.state()
            structure["parts"][name] = {"config": st["config"], "structure": st["structure"]}
            tensors.update({f"{name}/{k}": v for k, v in st["tensors"].items()})
        return {"config": self.model_config, "structure": structure, "tensors": tensors}

    @classmethod
    def from_state(cls, state: Mapping[str, Any]) -> "BodyPartModel":
        s = state["structure"]
        model = cls(s["part_specs"], state["config"], human_view=s["human_view"], robot_view=s["robot_view"],
                    human_dim=s["human_dim"], robot_names=s["robot_names"], human_names=s["human_names"])
        for name, info in s["parts"].items():
            prefix = f"{name}/"
            tensors = {k[len(prefix):]: v for k, v in state["tensors"].items() if k.startswith(prefix)}
            model.parts[name] = SharedGPLVM.from_state({"config": info["config"], "structure": info["structure"],
                                                        "tensors": tensors})
        return model
