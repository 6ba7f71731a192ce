"""Frame scores: how far each frame of a repetition is from what the demonstrations taught, per body part.

A strategy (Hydra group ``assessment``, ``conf/assessment/<name>.yaml``) learns a *reference*
from demonstrations of one movement (:meth:`ScoreStrategy.fit`) and gives, for a repetition,
one non-negative score per body part and frame (:meth:`ScoreStrategy.frame_scores`; larger is
further away). Two read the model's own probabilistic structure:

* ``latent`` (:class:`LatentGMRScore`): the repetition's latent trajectory (through the back
  constraint of its role) against the exercise's ideal, the GMM/GMR of the demonstrations'
  latent trajectories: the squared Mahalanobis distance of each latent point from the GMR mean
  at the matched time, under the GMR covariance;
* ``ideal_pose`` (:class:`~rehabgp.assessment.ideal_pose.IdealPoseScore`, its own module): the observed
  pose against the human GP's prediction at the ideal latent point of the matched time, on each
  part's own joints, each feature's residual divided by the GP's predictive variance (noise included).

Two baselines work in the data space, on each part's own joints
(:mod:`rehabgp.assessment.baselines`): ``data_gmm`` (KERAAL's GMM over time and pose features) and
``dtw_mean`` (the distance of each frame to the mean demonstration after DTW).

Time alignment (``alignment``): ``dtw`` matches every frame of the repetition with the
reference's timeline by DTW within a Sakoe-Chiba band of ``window`` (a fraction of the length),
so that a slower or faster repetition is not an error; ``resample`` is time normalisation.
"""
from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any, Sequence

import numpy as np

from rehabgp.errors import ConfigError, DataError

__all__ = ["ScoreStrategy", "LatentGMRScore", "align_index"]


def align_index(reference: np.ndarray, sequence: np.ndarray, alignment: str = "dtw", window: float | None = 0.15
                ) -> np.ndarray:
    """``(T,)`` fractional index into ``reference`` ``(n, D)`` of each frame of ``sequence`` ``(T, D)``.

    :param alignment: ``"dtw"`` (each frame gets the mean index of the reference frames DTW matches it
        with) or ``"resample"`` (time normalisation).
    :param window: DTW band half-width as a fraction of the longer length (``None``: no band).
    """
    from rehabgp.motion.alignment import dtw

    n, T = reference.shape[0], sequence.shape[0]
    if T < 2:
        raise DataError(f"a repetition needs at least 2 frames, got {T}")
    if alignment == "resample":
        return np.linspace(0.0, n - 1.0, T)
    if alignment != "dtw":
        raise ConfigError(f"alignment must be 'dtw' or 'resample', got {alignment!r}")
    band = None if window is None else max(1, int(round(float(window) * max(n, T))))
    # the repetition is resampled to the reference's length first so that the band follows the diagonal
    grid = np.linspace(0.0, T - 1.0, n)
    lo = np.floor(grid).astype(int)
    hi = np.minimum(lo + 1, T - 1)
    resampled = sequence[lo] * (1 - (grid - lo))[:, None] + sequence[hi] * (grid - lo)[:, None]
    _, path = dtw(resampled, reference, window=band)
    index = np.bincount(path[:, 0], weights=path[:, 1].astype(float), minlength=n) / np.bincount(path[:, 0],
                                                                                                 minlength=n)
    return np.interp(np.arange(T), grid, index)


def _at(values: np.ndarray, index: np.ndarray) -> np.ndarray:
    """``values`` (n, ...) linearly interpolated at fractional indices."""
    lo = np.clip(np.floor(index).astype(int), 0, values.shape[0] - 1)
    hi = np.minimum(lo + 1, values.shape[0] - 1)
    w = (index - lo).reshape(-1, *([1] * (values.ndim - 1)))
    return values[lo] * (1 - w) + values[hi] * w


class ScoreStrategy(ABC):
    """Learns a reference from demonstrations; scores each frame of a repetition per body part.

    :param alignment: ``"dtw"`` or ``"resample"`` (see :func:`align_index`).
    :param window: DTW band half-width, a fraction of the length.
    """

    name = "base"
    #: whether the reference lives in the model's latent space (a patient role changes the reading)
    latent = False

    def __init__(self, alignment: str = "dtw", window: float | None = 0.15):
        if alignment not in ("dtw", "resample"):
            raise ConfigError(f"assessment.alignment must be 'dtw' or 'resample', got {alignment!r}")
        self.alignment = alignment
        self.window = window

    def _mixture(self, n_components: int | str, candidates: Sequence[int], seed: int) -> None:
        self.n_components = n_components
        self.candidates = [int(c) for c in candidates]
        self.seed = int(seed)

    def parts(self, trained: Any) -> list[str]:
        """The body parts scored: the model's."""
        return list(trained.model.part_names)

    def own_columns(self, trained: Any) -> dict[str, list[int]]:
        """Each part's own human feature columns (the sensor's part map; all columns where it has none)."""
        space = trained.human_space
        joint_parts = getattr(space, "joint_parts", {}) or {}
        return {p: space.columns(joint_parts[p]) if p in joint_parts else list(range(space.dim))
                for p in self.parts(trained)}

    @abstractmethod
    def fit(self, trained: Any, demonstrations: Sequence[np.ndarray], role: str | None = None) -> Any:
        """The reference learned from demonstrations (human features, each ``(T_i, D)``)."""

    @abstractmethod
    def frame_scores(self, reference: Any, trained: Any, features: np.ndarray, role: str | None = None
                     ) -> dict[str, np.ndarray]:
        """``{part: (T,)}`` non-negative scores of a repetition's frames."""

    def ideal_features(self, reference: Any, trained: Any, features: np.ndarray, frame: int,
                       role: str | None = None) -> np.ndarray | None:
        """The ideal pose (human features ``(D,)``) matched with a frame, where the reference has one."""
        return None

    def variants(self) -> tuple[str | None, ...]:
        """The reference's variants the assessor chooses between by training's labelled errors (here: one)."""
        return (None,)

    def share_held_out(self, trained: Any, reference: Any, held_out: Sequence[tuple[Any, np.ndarray]]) -> None:
        """Use what the left-out demonstrations show in the references (``held_out``: ``[(fold reference,
        left-out demonstration)]``), in place; here nothing."""

    @staticmethod
    def with_variant(reference: Any, variant: str | None) -> Any:
        """The reference with ``variant`` in use."""
        return reference


class LatentGMRScore(ScoreStrategy):
    """Mahalanobis distance of the latent trajectory from the exercise's GMR ideal, per part.

    :param n_components: GMR components (an int, ``"cv"`` or ``"bic"``; see
        :func:`~rehabgp.motion.gmr.fit_ideal_motion`).
    :param candidates: component counts tried.
    :param floor: added to the GMR covariance, as a fraction of each latent dimension's spread over
        the demonstrations (squared): the GMR covariance of a few demonstrations is nearly singular.
    """

    name = "latent"
    latent = True

    def __init__(self, alignment: str = "dtw", window: float | None = 0.15, n_components: int | str = "cv",
                 candidates: Sequence[int] = tuple(range(2, 11)), floor: float = 0.1, seed: int = 0):
        super().__init__(alignment, window)
        self._mixture(n_components, candidates, seed)
        self.floor = float(floor)

    def fit(self, trained: Any, demonstrations: Sequence[np.ndarray], role: str | None = None) -> dict[str, Any]:
        from rehabgp.motion.gmr import fit_ideal_motion

        model = trained.model
        latents = [model.latent(d, role) for d in demonstrations]
        ref: dict[str, Any] = {}
        for part in self.parts(trained):
            trajs = [lat[part] for lat in latents]
            motion = fit_ideal_motion(trajs, n_components=self.n_components, candidates=self.candidates,
                                      seed=self.seed)
            spread = np.vstack(trajs).std(axis=0) + 1e-9
            cov = motion.cov + np.diag((self.floor * spread) ** 2)[None]
            ref[part] = {"mean": motion.mean, "precision": np.linalg.inv(cov), "spread": spread}
        return ref

    def aligned(self, reference: dict[str, Any], latents: dict[str, np.ndarray]) -> np.ndarray:
        """Fractional ideal index of each frame (all parts aligned together, each scaled by its spread)."""
        parts = list(reference)
        ideal = np.concatenate([reference[p]["mean"] / reference[p]["spread"] for p in parts], axis=1)
        own = np.concatenate([latents[p] / reference[p]["spread"] for p in parts], axis=1)
        return align_index(ideal, own, self.alignment, self.window)

    def frame_scores(self, reference: dict[str, Any], trained: Any, features: np.ndarray, role: str | None = None
                     ) -> dict[str, np.ndarray]:
        latents = trained.model.latent(features, role)
        index = self.aligned(reference, latents)
        return {part: self.part_scores(ref, latents[part], features, index) for part, ref in reference.items()}

    def part_scores(self, ref: dict[str, Any], latent: np.ndarray, features: np.ndarray, index: np.ndarray
                    ) -> np.ndarray:
        """``(T,)`` scores of one part from its latent points and the matched ideal indices."""
        r = latent - _at(ref["mean"], index)
        return np.einsum("ti,tij,tj->t", r, _at(ref["precision"], index), r)


    def ideal_features(self, reference: dict[str, Any], trained: Any, features: np.ndarray, frame: int,
                       role: str | None = None) -> np.ndarray | None:
        latents = trained.model.latent(features, role)
        index = self.aligned(reference, latents)[int(frame)]
        ideal = {p: _at(ref["mean"], np.array([index])) for p, ref in reference.items()}
        return trained.model.predict_human(ideal)[0]


def __getattr__(name: str) -> Any:
    # IdealPoseScore lives in its own module (which imports this one); still importable from here
    if name == "IdealPoseScore":
        from rehabgp.assessment.ideal_pose import IdealPoseScore

        return IdealPoseScore
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
