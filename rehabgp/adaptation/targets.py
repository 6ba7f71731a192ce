"""The patient's targets: the therapist's ideal latent trajectory ``X*`` of an exercise, time-aligned to each patient
sequence (what an :class:`~rehabgp.adaptation.base.AdaptationStrategy` maps the patient's frames onto)."""
from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from rehabgp.errors import ConfigError, DataError

__all__ = ["fit_ideal", "align_ideal"]


def fit_ideal(model: Any, demonstrations: Sequence[np.ndarray], exercise: str = "", role: str | None = None,
              n_components: int | str = "bic", candidates: Sequence[int] = range(2, 11), init: str = "time",
              alignment: str = "resample", seed: int = 0) -> Any:
    """The therapist's ideal motion of an exercise (:func:`~rehabgp.motion.ideal.ideal_robot_motion`).

    Its ``motions[part].at(times)`` gives ``X*`` at any normalised times.
    """
    from rehabgp.motion.ideal import ideal_robot_motion

    return ideal_robot_motion(model, list(demonstrations), exercise=exercise, role=role, n_components=n_components,
                              candidates=candidates, init=init, alignment=alignment, seed=seed,
                              variance_samples=0)


def align_ideal(ideal: Any, patient_features: Sequence[np.ndarray], model: Any = None, alignment: str = "resample",
                role: str | None = None, window: int | None = None) -> list[dict[str, np.ndarray]]:
    """``X*`` time-aligned to each patient sequence: ``[{part: (T_i, Q)}]``.

    :param ideal: from :func:`fit_ideal`.
    :param alignment: ``"resample"``: the GMR trajectory evaluated at ``T_i`` evenly spaced
        normalised times (time normalisation: frame ``t`` of the patient gets ``X*(t / (T_i - 1))``);
        ``"dtw"``: that, then warped onto the patient's own latent trajectory (through the ``role``
        back constraint, default the therapist's; all parts together, each part's latent
        coordinates scaled by the spread of its ``X*``) so that each patient frame gets the mean of
        the ``X*`` frames DTW matches it with.
    :param window: Sakoe-Chiba half-width for ``"dtw"``.
    """
    from rehabgp.motion.alignment import dtw_align

    if alignment not in ("resample", "dtw"):
        raise ConfigError(f"alignment must be 'resample' or 'dtw', got {alignment!r}")
    out = []
    parts = list(ideal.motions)
    for f in patient_features:
        T = int(np.asarray(f).shape[0])
        if T < 2:
            raise DataError("a patient sequence needs at least 2 frames")
        targets = {p: ideal.motions[p].at(np.linspace(0.0, 1.0, T))[0] for p in parts}
        if alignment == "dtw":
            if model is None:
                raise ConfigError("DTW alignment needs the model to project the patient sequence")
            own = model.latent(f, role)
            scale = {p: np.maximum(targets[p].std(0), 1e-6) for p in parts}
            ref = np.concatenate([own[p] / scale[p] for p in parts], axis=1)
            traj = np.concatenate([targets[p] / scale[p] for p in parts], axis=1)
            warped = dtw_align(ref, traj, window=window)
            dims = np.cumsum([0] + [targets[p].shape[1] for p in parts])
            targets = {p: warped[:, dims[i]:dims[i + 1]] * scale[p] for i, p in enumerate(parts)}
        out.append(targets)
    return out
