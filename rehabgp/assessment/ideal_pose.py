"""``ideal_pose``: the observed pose against the human GP's prediction at the exercise's ideal latent point.

The default assessment strategy (``conf/assessment/ideal_pose.yaml``); see
:mod:`rehabgp.assessment.strategies` for the family and :class:`IdealPoseScore` for the score.
"""
from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from rehabgp.assessment.strategies import LatentGMRScore, _at, align_index
from rehabgp.assessment.variation import principal_variation, tolerant_distance
from rehabgp.errors import ConfigError

__all__ = ["IdealPoseScore"]


class IdealPoseScore(LatentGMRScore):
    """The observed pose against the human GP's prediction at the ideal latent point, on each part's joints.

    Aligned as :class:`LatentGMRScore`; each of the part's own features contributes its squared
    residual over the GP's predictive variance (noise included) at the matched ideal point plus
    ``spread`` times the demonstrations' variance about the ideal pose; the frame's score is their mean.

    :param tolerance: with a positive value, the residual's component along the direction the
        demonstrations vary along at that moment (:mod:`rehabgp.assessment.variation`) is scored under
        ``1 + tolerance`` times their variance along it (0: every direction alike).
    :param align_parts: align each part's pose with its own ideal pose (an error of one part cannot
        shift another's timing) instead of all latent trajectories together.
    :param spread_window: the demonstrations' spread about the ideal pose pooled over the whole movement
        (``None``), or per moment: a Gaussian window of this fraction of the movement about each ideal frame
        (correct repetitions differ most where the movement is largest); ``"auto"``: both, and the assessor
        keeps the one under which training's labelled incorrect examples stand out most (pooled where
        training holds none).
    :param spread_estimate: ``"held_out"`` (the default): the spread is that of each demonstration about the
        ideal fitted *without* it (the assessor's leave-one-out folds, :meth:`share_held_out`), each fold's
        reference taking the other demonstrations' held-out residuals, so that a repetition the ideal has never
        seen is judged under the spread such repetitions show; ``"in_sample"``: about the ideal fitted with it,
        which shrinks with few demonstrations (two nearly alike, in a fold of three, put a third one's
        natural difference at tens of times the spread).
    :param fold_spread: with ``spread_estimate="held_out"``, the spread each leave-one-out fold's reference is
        scored under: ``"others"`` (the default), that of the other demonstrations' held-out residuals only, so
        that the threshold rests on a repetition the reference has not seen in any way (with three, the
        variance of two residuals: an unusual demonstration scores several times the others and sets the
        part's threshold alone); ``"shared"``, that of every held-out residual, the full reference's (the folds
        then differ in their ideal only; measured in ``docs/assessment.md``: a better ranking, but the
        left-out scores come out below those of new correct repetitions and the false alarms above the rate).

    Read through another back constraint than the therapist's (a patient's, after adaptation),
    the pose judged is the model's reading of the observed one through that constraint, the human
    GP's mean ``mu_Y(h_P(y))``: a limitation the adaptation maps onto the ideal is judged as the
    ideal, an error it leaves where the therapist's constraint put it is judged as that error.
    (Moving the observed pose by ``mu_Y(h_P(y)) - mu_Y(h_T(y))`` instead kept the patient's
    reconstruction residual: 30% of the adapted error's repetitions were still flagged.)
    """

    name = "ideal_pose"
    #: the demonstrations' spread pooled over the movement, or per moment (``spread_window``)
    SPREADS = ("pooled", "moment")
    #: the per-moment window ``spread_window="auto"`` tries, a fraction of the movement
    AUTO_WINDOW = 0.05

    def __init__(self, alignment: str = "dtw", window: float | None = 0.15, n_components: int | str = "cv",
                 candidates: Sequence[int] = tuple(range(2, 11)), floor: float = 0.1, spread: float = 1.0,
                 tolerance: float = 0.0, align_parts: bool = False, spread_window: float | str | None = "auto",
                 spread_estimate: str = "held_out", fold_spread: str = "others", seed: int = 0):
        super().__init__(alignment, window, n_components, candidates, floor, seed)
        if fold_spread not in ("shared", "others"):
            raise ConfigError(f"fold_spread must be 'shared' or 'others', got {fold_spread!r}")
        self.fold_spread = fold_spread
        if spread_estimate not in ("held_out", "in_sample"):
            raise ConfigError(f"spread_estimate must be 'held_out' or 'in_sample', got {spread_estimate!r}")
        self.spread_estimate = spread_estimate
        self.spread = float(spread)
        self.tolerance = float(tolerance)
        self.align_parts = bool(align_parts)
        if not (spread_window is None or spread_window == "auto"
                or (isinstance(spread_window, (int, float)) and 0 < float(spread_window) <= 1)):
            raise ConfigError(f"spread_window must be null, 'auto' or a fraction in (0, 1], got {spread_window!r}")
        self.spread_window = spread_window

    def variants(self) -> tuple[str, ...]:
        """The spreads the assessor chooses between (``spread_window="auto"``), else the one in use."""
        if self.spread_window == "auto":
            return self.SPREADS
        return ("pooled",) if self.spread_window is None else ("moment",)

    @staticmethod
    def with_variant(reference: dict[str, Any], variant: str) -> dict[str, Any]:
        """The reference with the variance of spread ``variant`` in use (a shallow copy; the fitted one unchanged)."""
        return {p: {**e, "var": e.get(f"var_{variant}", e["var"])} for p, e in reference.items()}

    def _poses(self, reference: dict[str, Any], trained: Any, features: np.ndarray, role: str | None
               ) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
        """``({part: (T, d) pose as read}, {part: (T,) matched ideal index})``.

        The index is one for all parts (the latent trajectories aligned together) or, with
        ``align_parts``, each part's own (its pose aligned with its ideal pose): an error of one
        part then cannot shift the others' timing.
        """
        model = trained.model
        latents = model.latent(features, role)
        other = role not in (None, model.human_view)
        poses = {}
        for part, ref in reference.items():
            y = features[:, ref["columns"]]
            if other:  # the pose as the model reads it through the role's own back constraint
                y = model.parts[part].predict(model.human_view, latents[part])[0][:, ref["keep"]]
            poses[part] = y
        if not self.align_parts:
            index = self.aligned(reference, latents)
            return poses, {p: index for p in reference}
        return poses, {p: align_index(ref["pose"] / ref["scale"], poses[p] / ref["scale"], self.alignment,
                                      self.window) for p, ref in reference.items()}

    def fit(self, trained: Any, demonstrations: Sequence[np.ndarray], role: str | None = None) -> dict[str, Any]:
        ref = super().fit(trained, demonstrations, role)
        model = trained.model
        columns = self.own_columns(trained)
        for part, entry in ref.items():
            sub = model.parts[part]
            mu, var = sub.predict(model.human_view, entry["mean"], include_noise=True)
            cols = model.part_specs[part]["human"]
            keep = [cols.index(c) for c in columns[part] if c in cols]
            entry["pose"], entry["var"] = mu[:, keep], var[:, keep]
            entry["columns"], entry["keep"] = [cols[k] for k in keep], keep
            entry["scale"] = np.sqrt(entry["pose"].var(axis=0).mean() + entry["var"].mean())
        if not (self.spread or self.tolerance):
            return ref
        residuals: dict[str, list[np.ndarray]] = {p: [] for p in ref}
        matched: dict[str, list[np.ndarray]] = {p: [] for p in ref}
        for d in demonstrations:
            poses, index = self._poses(ref, trained, d, role)
            for part, entry in ref.items():
                residuals[part].append(poses[part] - _at(entry["pose"], index[part]))
                matched[part].append(index[part])
        for part, entry in ref.items():
            entry["var_gp"] = entry["var"]
            self._set_spread(entry, residuals[part], matched[part])
        return ref

    def _set_spread(self, entry: dict[str, Any], residuals: Sequence[np.ndarray], positions: Sequence[np.ndarray]
                    ) -> None:
        """A part's variance: the GP's plus ``spread`` times the demonstrations' about the ideal pose.

        :param residuals: per demonstration, ``(T_i, d)`` its pose minus the matched ideal pose.
        :param positions: per demonstration, ``(T_i,)`` the matched ideal index, on this entry's timeline.
        """
        gp_var = entry["var_gp"]
        if self.spread:
            # the demonstrations' own spread about the ideal pose, pooled over time: the GP's variance
            # is the sensor noise at a point, not how much correct repetitions differ from each other
            entry["var_pooled"] = gp_var + self.spread * np.vstack(residuals).var(axis=0)[None]
            if self.spread_window is not None:
                width = self.AUTO_WINDOW if self.spread_window == "auto" else float(self.spread_window)
                entry["var_moment"] = gp_var + self.spread * _spread_per_moment(
                    residuals, positions, entry["pose"].shape[0], width)
            entry["var"] = entry["var_pooled"] if self.spread_window in (None, "auto") else entry["var_moment"]
        if self.tolerance:  # the direction correct repetitions vary along, at each ideal frame
            whitened = [r / np.sqrt(_at(entry["var"], i)) for r, i in zip(residuals, positions)]
            entry["u"], entry["lam"] = principal_variation(whitened, positions, entry["pose"].shape[0])

    def share_held_out(self, trained: Any, reference: dict[str, Any],
                       held_out: Sequence[tuple[dict[str, Any], np.ndarray]]) -> None:
        """With ``spread_estimate="held_out"``: every reference's spread from the held-out residuals.

        Each left-out demonstration's residual about its fold's ideal; the full reference takes them all, fold
        ``k``'s reference all but its own left-out demonstration's (``fold_spread="others"``, which it is
        calibrated on) or all of them too (``"shared"``).
        """
        if self.spread_estimate != "held_out" or len(held_out) < 2 or not (self.spread or self.tolerance):
            return
        found = [self.residuals(ref, trained, demo) for ref, demo in held_out]
        for part in reference:
            # positions as fractions of each fold's ideal, mapped onto each reference's own timeline
            rs = [f[part][0] for f in found]
            fractions = [f[part][2] / max(ref[part]["pose"].shape[0] - 1, 1) for f, (ref, _) in zip(found, held_out)]
            for k, ref in enumerate([reference] + [r for r, _ in held_out]):
                use = [i for i in range(len(rs)) if i != k - 1 or self.fold_spread == "shared"]
                last = ref[part]["pose"].shape[0] - 1
                self._set_spread(ref[part], [rs[i] for i in use], [fractions[i] * last for i in use])

    def residuals(self, reference: dict[str, Any], trained: Any, features: np.ndarray, role: str | None = None
                  ) -> dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]]:
        """``{part: (r, var, index)}``: the pose's residual from the matched ideal pose ``(T, d)``, its
        variance there ``(T, d)`` and the matched ideal index ``(T,)``."""
        poses, index = self._poses(reference, trained, features, role)
        return {part: (poses[part] - _at(ref["pose"], index[part]), _at(ref["var"], index[part]), index[part])
                for part, ref in reference.items()}

    def frame_scores(self, reference: dict[str, Any], trained: Any, features: np.ndarray, role: str | None = None
                     ) -> dict[str, np.ndarray]:
        out = {}
        for part, (r, var, index) in self.residuals(reference, trained, features, role).items():
            ref, z = reference[part], r / np.sqrt(var)
            if self.tolerance and "u" in ref:
                near = np.clip(np.rint(index).astype(int), 0, ref["u"].shape[0] - 1)
                out[part] = tolerant_distance(z, ref["u"][near], ref["lam"][near], self.tolerance)
            else:
                out[part] = (z ** 2).mean(axis=1)
        return out


def _spread_per_moment(residuals: Sequence[np.ndarray], indices: Sequence[np.ndarray], n: int, width: float
                       ) -> np.ndarray:
    """``(n, d)`` mean squared residual about the ideal pose at each ideal frame, the demonstrations' frames
    weighted by a Gaussian of ``width`` times ``n`` frames about their matched ideal frame."""
    r2 = np.vstack(residuals) ** 2
    index = np.concatenate(indices)
    sigma = max(float(width) * n, 1.0)
    weights = np.exp(-0.5 * ((np.arange(n)[:, None] - index[None, :]) / sigma) ** 2)
    return (weights @ r2) / np.maximum(weights.sum(axis=1, keepdims=True), 1e-12)
