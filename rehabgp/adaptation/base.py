"""Therapist -> patient adaptation of the back constraint (paper, section 3.3).

The model holds one GP-LVM per body part; each part maps the human features to its latent
space with an RBF back constraint ``X = h(Y; W) = K(Y, C) W + b`` over the therapist's
standardised training inputs ``C``. A *patient space* is one more back constraint per part,
stored as the entry ``role`` (``"patient"``) of the part's ``back_constraints``: same centres
and bandwidth as the therapist's, its own weights ``W_P`` and bias ``b_P``, and it reads
patient features standardised like the therapist's. Everything else (the therapist's back
constraint, every GP view, its hyperparameters and training data) is shared and left
untouched, so therapist predictions stay bit-identical after an update.

A strategy (:class:`AdaptationStrategy`) fits ``W_P`` from the patient's sequences of one
exercise and their *ideal latent targets* ``X*``: the therapist's ideal trajectory of the
exercise (GMM/GMR over the therapist's demonstrations in each latent space, section 3.2)
evaluated at the patient sequence's own length (time normalisation, :func:`align_ideal`;
DTW optional). :func:`~rehabgp.adaptation.targets.fit_ideal` and
:func:`~rehabgp.adaptation.targets.align_ideal` build those targets.

Copy semantics: :meth:`AdaptationStrategy.adapt` returns an adapted **deep copy** of the
model by default (``inplace=False``), so the model it was given is never modified; with
``inplace=True`` it adds or updates the role's back constraints of the given model and
returns it. Either way only ``back_constraints[role]`` of each part can change, which
:meth:`AdaptationStrategy.adapt` checks bit for bit before returning.

A role that already exists is adapted further from its current weights (and regularised
towards them), so adapting one exercise after another keeps the earlier updates;
``reset=True`` restarts from the therapist's back constraint.
"""
from __future__ import annotations

import copy
import time
from abc import ABC, abstractmethod
from contextlib import contextmanager
from typing import Any, Iterator, Mapping, Sequence

import numpy as np
import torch

from rehabgp.errors import ConfigError, DataError

__all__ = ["AdaptationStrategy", "PartProblem", "gp_mean", "build_strategy", "therapist_state", "torch_threads"]


@contextmanager
def torch_threads(n: int | None) -> Iterator[None]:
    """Run a block with ``n`` torch intra-op threads (``None``: unchanged), restoring the count after.

    Adaptation problems are small (a few hundred frames, one back constraint): one thread is
    faster than a thread pool, by far on a busy machine where pool threads wait on each other.
    """
    if not n:
        yield
        return
    previous = torch.get_num_threads()
    torch.set_num_threads(int(n))
    try:
        yield
    finally:
        torch.set_num_threads(previous)


def gp_mean(view: Any, X: torch.Tensor) -> torch.Tensor:
    """The posterior mean of a conditioned :class:`~rehabgp.models.gplvm.GPView` at ``X``, differentiable in ``X``.

    Standardised units, ``(M, D)``. Uses the view's cached factorisation (the training fit).
    """
    if view._cache is None:
        raise ConfigError(f"view {view.name!r} is not conditioned: fit the model first")
    X_train, _, alpha = view._cache
    return view._k(X, X_train) @ alpha


def therapist_state(model: Any, role: str) -> dict[str, torch.Tensor]:
    """Every tensor of a body-part model except the back constraint ``role`` (for bit-identity checks)."""
    skip = f"back_constraints.{role}."
    out = {}
    for part, sub in model.parts.items():
        for key, value in sub.state_dict().items():
            if not key.startswith(skip):
                out[f"{part}/{key}"] = value.detach().clone()
        for name in sub.view_names:
            out[f"{part}/mean.{name}"] = sub._means[name].clone()
            out[f"{part}/std.{name}"] = sub._stds[name].clone()
    return out


class PartProblem:
    """One body part's adaptation problem, in the part's standardised units.

    :ivar part: the part's name.
    :ivar model: the part's :class:`~rehabgp.models.gplvm.SharedGPLVM`.
    :ivar constraint: the role's back constraint being adapted (``RBFBackConstraint``).
    :ivar reference: the back constraint the update starts from and is pulled towards (a frozen
        copy: the therapist's for a new role, else the role's weights before this update).
    :ivar view: the human GP view the back constraint's data belong to (the therapist's).
    :ivar inputs: the patient sequences, standardised, ``[(T_i, D_part)]``.
    :ivar targets: their ideal latent targets ``[(T_i, Q)]``.
    """

    def __init__(self, part: str, model: Any, constraint: Any, reference: Any, inputs: list[torch.Tensor],
                 targets: list[torch.Tensor]):
        self.part = part
        self.model = model
        self.constraint = constraint
        self.reference = reference
        self.view = model.views[model.back_data_view(model.back_view)]
        self.inputs = inputs
        self.targets = targets
        self.features = [constraint.features(Y) for Y in inputs]

    def latent(self, W: torch.Tensor, b: torch.Tensor, k: int) -> torch.Tensor:
        """``h_P(Y_k) = K(Y_k, C) W + b`` for sequence ``k``."""
        return self.features[k] @ W + b

    def reference_latent(self, k: int) -> torch.Tensor:
        ref = self.reference
        return self.features[k] @ ref.weights.detach() + ref.bias.detach()

    def discrepancy(self, W: torch.Tensor | None = None, b: torch.Tensor | None = None) -> float:
        """How far the sequences' latent points are from ``X*`` as the human GP sees it.

        The mean over frames and human features of ``(mu_Y(h(y_t)) - mu_Y(x*_t))^2`` in units of
        the human GP's noise variance (``W``/``b`` default: the reference constraint's).
        """
        with torch.no_grad():
            total, count = 0.0, 0
            for k, target in enumerate(self.targets):
                X = self.reference_latent(k) if W is None else self.latent(W, b, k)
                diff = gp_mean(self.view, X) - gp_mean(self.view, target)
                total += float((diff ** 2).sum())
                count += diff.numel()
            return total / max(count, 1) / float(self.view.noise.detach())


class AdaptationStrategy(ABC):
    """A way to fit a patient's back constraint ``W_P`` (subclasses say what they optimise).

    Subclasses implement :meth:`adapt_part` (one body part, in place on ``problem.constraint``)
    and may override :meth:`select_parts`. :meth:`adapt` handles the copy, the role's creation,
    the data checks and the bit-identity check of everything else; after a call
    :attr:`report` describes what was done per part.
    """

    #: the strategy's name (as in ``conf/adaptation/<name>.yaml``)
    name: str = "base"
    #: torch threads while adapting (see :func:`torch_threads`; ``None``: leave torch's setting)
    threads: int | None = 1

    def __init__(self) -> None:
        self.report: dict[str, Any] = {}

    def config(self) -> dict[str, Any]:
        """The strategy's settings (JSON-serialisable), stored with an adapted model."""
        return {"name": self.name}

    # ------------------------------------------------------------------ to override
    @abstractmethod
    def adapt_part(self, problem: PartProblem) -> dict[str, Any]:
        """Update ``problem.constraint`` in place; return facts for the report."""

    def select_parts(self, problems: Mapping[str, PartProblem]) -> list[str]:
        """The parts to adapt (default: every part); the others keep the reference constraint."""
        return list(problems)

    # ------------------------------------------------------------------ driver
    def adapt(self, model: Any, patient_features: Sequence[np.ndarray],
              ideal_latents: Sequence[Mapping[str, np.ndarray]], role: str = "patient", *,
              inplace: bool = False, reset: bool = False, source: str | None = None) -> Any:
        """Fit the back constraint ``role`` of a :class:`~rehabgp.models.body_parts.BodyPartModel`.

        :param model: a fitted body-part model (therapist back constraint ``model.human_view``).
        :param patient_features: the patient's sequences of one exercise, human features
            ``(T_i, D_h)`` as the model's human space encodes them.
        :param ideal_latents: per sequence ``{part: (T_i, Q_part)}``: the latent points each frame
            should have (see :func:`align_ideal`).
        :param role: the patient's back constraint name; it must differ from the therapist's.
        :param inplace: modify ``model`` instead of returning an adapted deep copy.
        :param reset: start from the therapist's constraint even if ``role`` already exists.
        :param source: the back constraint a new role copies (default: the therapist's).
        :returns: the adapted model (``model`` itself with ``inplace``).
        """
        source = source or model.human_view
        if role == source or role == model.human_view:
            raise ConfigError(f"the patient role must differ from the therapist's ({model.human_view!r}); got {role!r}")
        feats, targets = self._check(model, patient_features, ideal_latents)
        with torch_threads(self.threads):
            return self._adapt(model, feats, targets, role, inplace, reset, source)

    def _adapt(self, model: Any, feats: list[np.ndarray], targets: list[dict], role: str, inplace: bool,
               reset: bool, source: str) -> Any:
        out = model if inplace else copy.deepcopy(model)
        before = therapist_state(out, role)
        start = time.perf_counter()
        problems: dict[str, PartProblem] = {}
        for part, spec in out.part_specs.items():
            sub = out.parts[part]
            if source not in sub.back_constraints:
                raise ConfigError(f"part {part!r} has no back constraint {source!r} to start from")
            if reset or role not in sub.back_constraints:
                sub.add_back_constraint(role, source)
                # the copy recomputes its cached buffers (|c|^2); take the source's bit for bit so an
                # unadapted patient constraint gives exactly the therapist's latent points
                with torch.no_grad():
                    src_buffers = dict(sub.back_constraints[source].named_buffers())
                    for name, buf in sub.back_constraints[role].named_buffers():
                        buf.copy_(src_buffers[name])
            constraint = sub.back_constraints[role]
            reference = constraint.copy()
            for p in reference.parameters():
                p.requires_grad_(False)
            data_view = sub.back_data_view(role)
            inputs = [sub._standardise(data_view, torch.as_tensor(f[:, spec["human"]])) for f in feats]
            tgt = [torch.as_tensor(t[part], dtype=torch.float64) for t in targets]
            problems[part] = PartProblem(part, sub, constraint, reference, inputs, tgt)
        chosen = self.select_parts(problems)
        report: dict[str, Any] = {"strategy": self.name, "role": role, "sequences": len(feats),
                                  "frames": int(sum(f.shape[0] for f in feats)), "parts": {}}
        for part, problem in problems.items():
            entry: dict[str, Any] = {"adapted": part in chosen, "discrepancy_before": problem.discrepancy()}
            if part in chosen:
                t0 = time.perf_counter()
                entry.update(self.adapt_part(problem))
                entry["seconds"] = time.perf_counter() - t0
                c = problem.constraint
                entry["discrepancy_after"] = problem.discrepancy(c.weights.detach(), c.bias.detach())
            else:
                entry["discrepancy_after"] = entry["discrepancy_before"]
            report["parts"][part] = entry
        for sub in out.parts.values():
            for p in sub.back_constraints[role].parameters():
                p.requires_grad_(True)
        report["seconds"] = time.perf_counter() - start
        after = therapist_state(out, role)
        changed = [k for k in before if not torch.equal(before[k], after[k])]
        if changed:  # a strategy bug: only the patient's constraint may change
            raise RuntimeError(f"adaptation strategy {self.name!r} changed therapist/robot tensors: {changed[:5]}")
        self.report = report
        return out

    @staticmethod
    def _check(model: Any, patient_features: Sequence[np.ndarray],
               ideal_latents: Sequence[Mapping[str, np.ndarray]]) -> tuple[list[np.ndarray], list[dict]]:
        if isinstance(patient_features, np.ndarray):
            patient_features = [patient_features] if patient_features.ndim == 2 else list(patient_features)
        if isinstance(ideal_latents, Mapping):
            ideal_latents = [ideal_latents]
        feats = [np.asarray(f, dtype=np.float64) for f in patient_features]
        targets = [dict(t) for t in ideal_latents]
        if not feats:
            raise DataError("adaptation needs at least one patient sequence")
        if len(feats) != len(targets):
            raise DataError(f"{len(feats)} patient sequences but {len(targets)} ideal latent targets")
        for k, (f, t) in enumerate(zip(feats, targets)):
            if f.ndim != 2 or f.shape[1] != model.human_dim:
                raise DataError(f"patient sequence {k}: expected (T, {model.human_dim}) features, got {f.shape}")
            if not np.all(np.isfinite(f)):
                raise DataError(f"patient sequence {k}: holds NaN or inf values")
            for part in model.part_names:
                if part not in t:
                    raise DataError(f"ideal latent target {k} lacks part {part!r}")
                q = model.parts[part].latent_dim
                arr = np.asarray(t[part], dtype=np.float64)
                if arr.shape != (f.shape[0], q):
                    raise DataError(f"ideal latent target {k}, part {part!r}: expected ({f.shape[0]}, {q}) "
                                    f"(one latent point per patient frame), got {arr.shape}")
                t[part] = arr
        return feats, targets


# ---------------------------------------------------------------------- construction
def build_strategy(node: Any = None) -> AdaptationStrategy:
    """A strategy from an ``adaptation`` config node (``_target_`` + arguments), a strategy, or ``None``.

    ``None`` gives the paper's strategy with its default settings.
    """
    if isinstance(node, AdaptationStrategy):
        return node
    if node is None:
        from rehabgp.adaptation.paper import PaperAdaptation

        return PaperAdaptation()
    from hydra.utils import instantiate
    from omegaconf import OmegaConf

    data = OmegaConf.to_container(node, resolve=True) if OmegaConf.is_config(node) else dict(node)
    if not isinstance(data, dict) or "_target_" not in data:
        raise ConfigError(f"adaptation config needs a _target_ naming a strategy class, got {data!r}")
    try:
        strategy = instantiate(data)
    except Exception as exc:
        raise ConfigError(f"cannot build the adaptation strategy {data.get('_target_')!r}: {exc}") from exc
    if not isinstance(strategy, AdaptationStrategy):
        raise ConfigError(f"adaptation config built {type(strategy).__name__}, not an AdaptationStrategy")
    return strategy
