"""The ideal robot motion of an exercise (paper, section 3.2).

The therapist's demonstrations are projected into each body part's latent space
through the back constraint; a GMM over (normalised time, latent point) and GMR
conditioned on time give the ideal latent trajectory with its covariance; the
latent-to-robot GP projects it into the robot space: by default as the expected GP mean
with the ideal latent point as uncertain as the mean of the demonstrations (see
``latent_uncertainty``), or, as in the paper, the GP mean at the GMR mean. The robot
variance carries the latent uncertainty through: it is the law-of-total-variance
combination of the GP's predictive variance and the spread of the GP mean over latent
samples from the GMR covariance.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from rehabgp.concurrency import fork_map, part_workers
from rehabgp.errors import ConfigError, DataError
from rehabgp.motion.gmr import IdealMotion, fit_ideal_motion

__all__ = ["IdealRobotMotion", "ideal_robot_motion", "LATENT_UNCERTAINTY"]

#: the ``latent_uncertainty`` choices of :func:`ideal_robot_motion`
LATENT_UNCERTAINTY = ("none", "standard_error", "spread")


@dataclass
class IdealRobotMotion:
    """An exercise's ideal motion in the latent spaces and in the robot space.

    :param times: ``(T,)`` normalised times in ``[0, 1]``.
    :param latents: ``{part: (T, Q)}`` GMR mean latent trajectory.
    :param latent_covs: ``{part: (T, Q, Q)}`` GMR covariance.
    :param robot_mean: ``(T, M)`` robot angles in degrees.
    :param robot_var: ``(T, M)`` their variance (GP variance plus the latent uncertainty carried through).
    :param motions: ``{part: IdealMotion}`` (the fitted mixtures).
    :param demonstrations: ``{part: [(T_i, Q)]}`` the projected demonstrations.
    """

    exercise: str
    times: np.ndarray
    latents: dict[str, np.ndarray]
    latent_covs: dict[str, np.ndarray]
    robot_mean: np.ndarray
    robot_var: np.ndarray
    motions: dict[str, IdealMotion] = field(repr=False)
    demonstrations: dict[str, list[np.ndarray]] = field(repr=False)


def ideal_robot_motion(model: Any, demonstrations: Sequence[np.ndarray], n_out: int | None = None,
                       exercise: str = "", n_components: int | str = "cv", init: str = "time",
                       alignment: str = "resample", candidates: Sequence[int] = range(2, 21), role: str | None = None,
                       variance_samples: int = 32, seed: int = 0, reg_covar: float = 1e-4,
                       latent_uncertainty: str = "standard_error", space: Any = None,
                       workers: int | None = None) -> IdealRobotMotion:
    """GMM/GMR over the latent projections of ``demonstrations`` and its projection to the robot.

    :param model: a fitted :class:`~rehabgp.models.body_parts.BodyPartModel`.
    :param demonstrations: human feature sequences ``(T_i, D_h)`` of one exercise, or human
        :class:`~rehabgp.data.recording.Recording` s (new demonstrations, no robot side needed),
        encoded by ``space``.
    :param n_out: frames of the output (default: the median demonstration length).
    :param n_components: GMM components, ``"cv"`` (cross-validated over the demonstrations) or ``"bic"``
        (see :func:`~rehabgp.motion.gmr.fit_ideal_motion`).
    :param init: ``"time"`` or ``"kmeans"`` EM initialisation.
    :param alignment: ``"resample"`` (time normalisation), ``"dtw"`` or ``"dtw_mean"`` (see
        :func:`~rehabgp.motion.alignment.align_demonstrations`).
    :param role: back constraint that reads the demonstrations (default: the model's human view).
    :param variance_samples: latent samples used to carry the GMR covariance into the robot variance.
    :param latent_uncertainty: what the robot mean is taken over: ``"none"``, the GP mean at the GMR
        mean (the paper's projection); ``"standard_error"`` (default), the expected GP mean with the
        ideal latent point uncertain by the GMR covariance over the number of demonstrations (the
        standard error of their mean: in the fast stages, where demonstrations spread, this averages
        the robot GP over the spread instead of reading it at one point between the demonstrations;
        from a single demonstration, as ``"none"``); ``"spread"``, the same with the full GMR covariance.
    :param space: the model's human space (``TrainedModel.human_space``), for recordings.
    :param workers: body parts' mixtures fitted at once in forked processes (default:
        :func:`~rehabgp.concurrency.part_workers` of torch's thread count, the run's ``threads``); each part's
        mixture is the same whatever the number.
    """
    if not demonstrations:
        raise DataError(f"exercise {exercise!r}: no demonstrations to learn an ideal motion from")
    demonstrations = [_features(d, space) for d in demonstrations]
    if latent_uncertainty not in LATENT_UNCERTAINTY:
        raise ConfigError(f"latent_uncertainty must be one of {list(LATENT_UNCERTAINTY)}, got {latent_uncertainty!r}")
    projected: dict[str, list[np.ndarray]] = {p: [] for p in model.part_names}
    for demo in demonstrations:
        for part, X in model.latent(demo, role).items():
            projected[part].append(X)
    if n_out is None:
        n_out = int(np.median([d.shape[0] for d in demonstrations]))
    # a standard error needs two demonstrations at least: from one, the GMR covariance is the
    # mixture's own residual, not an uncertainty about the ideal
    expected = latent_uncertainty == "spread" or (latent_uncertainty == "standard_error" and len(demonstrations) > 1)
    factor = 1.0 / len(demonstrations) if latent_uncertainty == "standard_error" else 1.0
    # the latent draws of the variance, drawn here in the order of a loop over draws then parts (one stream)
    rng = np.random.default_rng(seed)
    noise = [[rng.standard_normal((n_out, model.parts[p].latent_dim)) for p in projected]
             for _ in range(max(0, int(variance_samples)))]
    robot_view = model.robot_view

    def one_part(job: tuple[int, str]) -> tuple[IdealMotion, np.ndarray, np.ndarray]:
        """The part's mixture, and its robot columns' mean and variance."""
        k, part = job
        motion = fit_ideal_motion(projected[part], n_components=n_components, init=init, alignment=alignment,
                                  n_out=n_out, seed=seed, candidates=candidates, reg_covar=reg_covar)
        gp = model.parts[part]
        mean, var = gp.predict(robot_view, motion.mean)
        if expected:
            mean = gp.predict_expected(robot_view, motion.mean, factor * motion.cov)
        if noise:  # law of total variance over latent draws: E[var] + Var[mean]
            chol = np.linalg.cholesky(motion.cov + 1e-10 * np.eye(motion.cov.shape[-1]))
            draws = [gp.predict(robot_view, motion.mean + np.einsum("tij,tj->ti", chol, z[k])) for z in noise]
            var = np.mean([v for _, v in draws], axis=0) + np.var([m for m, _ in draws], axis=0)
        return motion, mean, var

    if workers is None:
        import torch

        workers = part_workers(len(projected), torch.get_num_threads())
    fitted = dict(zip(projected, fork_map(one_part, list(enumerate(projected)), workers)))
    motions = {p: f[0] for p, f in fitted.items()}
    latents = {p: m.mean for p, m in motions.items()}
    covs = {p: m.cov for p, m in motions.items()}
    times = np.linspace(0.0, 1.0, n_out)
    mean = model.robot_columns({p: f[1] for p, f in fitted.items()})
    var = model.robot_columns({p: f[2] for p, f in fitted.items()})
    return IdealRobotMotion(exercise, times, latents, covs, mean, var, motions, projected)


def _features(demo: Any, space: Any) -> np.ndarray:
    from rehabgp.data.recording import Recording

    if not isinstance(demo, Recording):
        return np.asarray(demo, dtype=np.float64)
    if space is None:
        raise ConfigError("demonstrations given as recordings need the model's human space (space=...)")
    return space.encode(demo)
