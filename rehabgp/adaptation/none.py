"""No adaptation: the patient reads the therapist's back constraint as it is.

The baseline of the paper's Table 2 ("incorrect before update"): the role gets a copy of
the therapist's constraint (``W_P = W_T``, ``b_P = b_T``) and nothing is optimised, so the
patient's predictions equal the therapist mapping's bit for bit.
"""
from __future__ import annotations

from typing import Any

from rehabgp.adaptation.base import AdaptationStrategy, PartProblem

__all__ = ["NoAdaptation"]


class NoAdaptation(AdaptationStrategy):
    """Optimises nothing: ``W_P`` stays the reference's (the therapist's for a new role)."""

    name = "none"

    def select_parts(self, problems: Any) -> list[str]:
        return []

    def adapt_part(self, problem: PartProblem) -> dict[str, Any]:  # pragma: no cover - never selected
        return {}
