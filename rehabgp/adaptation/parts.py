"""Re-fit only the affected body parts (the paper's objective, per part).

A patient's limitation usually concerns one limb: in RTK "arms not raised" the trunk
rotation is right and only the arms fall short. This strategy runs the paper's update
(:class:`~rehabgp.adaptation.paper.PaperAdaptation`, same objective and regularisers) only
in the body parts where the patient's sequence is far from the ideal trajectory, and keeps
the reference constraint (the therapist's, bit for bit) in the others, so that nothing the
patient did right is remapped.

A part is *affected* when its discrepancy (:meth:`~rehabgp.adaptation.base.PartProblem.discrepancy`:
the mean squared difference, per human feature and in units of the human GP's noise
variance, between the GP reconstructions of the patient's latent points and of ``X*``)
is at least ``threshold``; or name the parts explicitly.
"""
from __future__ import annotations

from typing import Any, Mapping, Sequence

from rehabgp.adaptation.base import PartProblem
from rehabgp.adaptation.paper import PaperAdaptation
from rehabgp.errors import ConfigError

__all__ = ["AffectedPartsAdaptation"]


class AffectedPartsAdaptation(PaperAdaptation):
    """Optimise the paper's objective over ``W_P`` of the affected parts only; others keep ``W_ref``.

    :param parts: ``"auto"`` (by ``threshold``) or a list of part names.
    :param threshold: discrepancy (in noise-variance units) from which a part is affected.
    :param kwargs: :class:`~rehabgp.adaptation.paper.PaperAdaptation` arguments.
    """

    name = "parts"

    def __init__(self, parts: str | Sequence[str] = "auto", threshold: float = 5.0, **kwargs: Any):
        super().__init__(**kwargs)
        if isinstance(parts, str) and parts != "auto":
            parts = [parts]
        self.parts = parts if isinstance(parts, str) else [str(p) for p in parts]
        self.threshold = float(threshold)

    def config(self) -> dict[str, Any]:
        return {**super().config(), "name": self.name, "parts": self.parts, "threshold": self.threshold}

    def select_parts(self, problems: Mapping[str, PartProblem]) -> list[str]:
        if self.parts != "auto":
            unknown = [p for p in self.parts if p not in problems]
            if unknown:
                raise ConfigError(f"adaptation.parts names unknown body parts {unknown}; "
                                  f"the model has {list(problems)}")
            return list(self.parts)
        return [name for name, problem in problems.items() if problem.discrepancy() >= self.threshold]
