"""Single-frame inference: one human frame to robot angles in well under a millisecond.

:class:`StreamingPredictor` copies out of a trained body-part model everything a frame needs,
as plain numpy arrays: per part, the back constraint's centres, bandwidth, weights and bias,
the human and robot standardisation, the robot view's kernel hyperparameters, its training
latent points (or inducing inputs) and the GP weights ``alpha`` of its predictive mean
``k(x, X) @ alpha``. A frame then costs one encoding of its joints into the body frame and,
per part, two small matrix-vector products: no torch call, no Recording, no allocation
beyond a few short vectors. The frame is encoded by the space's own function (any skeleton sensor).

The body scale is fixed, as the batch encoding fixes it per recording: from ``scale``, or from
the median trunk length of the first ``calibration_frames`` frames (until then, of the frames
seen so far). An untracked joint (all-zero or non-finite position) keeps its last tracked
position.
"""
from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np

from rehabgp.errors import ConfigError, DataError
from rehabgp.models.device import to_numpy
from rehabgp.models.fused import kernel_vector as _kernel_vector
from rehabgp.models.inference import finite

__all__ = ["StreamingPredictor", "PartPredictor", "FrameEncoder"]


def _kernel_numpy(view: Any) -> tuple[str, float, float]:
    from rehabgp.models.fused import fused_kind

    kind = fused_kind(view.kernel)
    if kind is None:
        raise ConfigError(f"view {view.name!r}: the single-frame path supports isotropic rbf/matern32/matern52 "
                          f"kernels, not {type(view.kernel).__name__} (use TrainedModel.map_recording)")
    return kind, float(view.kernel.variance.detach()), float(view.kernel.lengthscale.detach().reshape(-1)[0])


class PartPredictor:
    """The arrays of one body part: human columns in, robot columns out."""

    def __init__(self, part: Any, human_cols: Sequence[int], robot_cols: Sequence[int], role: str,
                 robot_view: str):
        if role not in part.back_constraints:
            raise ConfigError(f"no back constraint {role!r} in the model (it has {sorted(part.back_constraints)})")
        bc = part.back_constraints[role]
        data_view = part.back_data_view(role)
        self.human_cols = np.asarray(human_cols, dtype=np.intp)
        self.robot_cols = np.asarray(robot_cols, dtype=np.intp)
        self.h_mean = to_numpy(part._means[data_view]).copy()
        self.h_inv_std = 1.0 / to_numpy(part._stds[data_view])
        self.centres = to_numpy(bc.centres).copy()
        self.c2 = (self.centres ** 2).sum(1)
        self.gamma = -0.5 / bc.bandwidth ** 2
        self.W = to_numpy(bc.weights).copy()
        self.b = to_numpy(bc.bias).copy()
        view = part.views[robot_view]
        self.kind, self.variance, self.lengthscale = _kernel_numpy(view)
        cache = view._cache
        if cache is None:
            raise ConfigError("the model is not conditioned: fit or load it first")
        if isinstance(cache, dict):  # sparse view: mean(x) = k(x, Z) @ alpha
            self.points = to_numpy(cache["Z"]).copy()
            self.alpha = to_numpy(cache["alpha"]).copy()
        else:
            X, _, alpha = cache
            self.points = to_numpy(X).copy()
            self.alpha = to_numpy(alpha).copy()
        self.p2 = (self.points ** 2).sum(1)
        self.r_mean = to_numpy(part._means[robot_view]).copy()
        self.r_std = to_numpy(part._stds[robot_view]).copy()
        if self.kind == "rbf":  # fold the kernel variance into alpha, the lengthscale into one factor
            self.alpha_v = self.alpha * self.variance
            self.kgamma = -0.5 / self.lengthscale ** 2

    def latent(self, h: np.ndarray) -> np.ndarray:
        """Latent point ``(Q,)`` of one frame's full human feature vector."""
        y = (h[self.human_cols] - self.h_mean) * self.h_inv_std
        r2 = self.c2 - 2.0 * (self.centres @ y) + y @ y
        np.maximum(r2, 0.0, out=r2)
        return np.exp(self.gamma * r2) @ self.W + self.b

    def robot(self, x: np.ndarray) -> np.ndarray:
        """Robot angles of this part's motors at latent point ``x``."""
        r2 = self.p2 - 2.0 * (self.points @ x) + x @ x
        np.maximum(r2, 0.0, out=r2)
        if self.kind == "rbf":
            mean = np.exp(self.kgamma * r2) @ self.alpha_v
        else:
            mean = _kernel_vector(self.kind, r2, self.variance, self.lengthscale) @ self.alpha
        return mean * self.r_std + self.r_mean

    def latent_batch(self, H: np.ndarray) -> np.ndarray:
        Y = (H[:, self.human_cols] - self.h_mean) * self.h_inv_std
        r2 = np.maximum(self.c2[None, :] - 2.0 * Y @ self.centres.T + (Y * Y).sum(1, keepdims=True), 0.0)
        return np.exp(self.gamma * r2) @ self.W + self.b

    def robot_batch(self, X: np.ndarray) -> np.ndarray:
        r2 = np.maximum(self.p2[None, :] - 2.0 * X @ self.points.T + (X * X).sum(1, keepdims=True), 0.0)
        return _kernel_vector(self.kind, r2, self.variance, self.lengthscale) @ self.alpha * self.r_std + self.r_mean


class FrameEncoder:
    """One frame of a sensor's joints to features, by the space's own encoding.

    The batch path and this one are the same function, :meth:`SkeletonSpace.encode_positions`
    (here on ``T = 1``), so every sensor streams: the derived joints (midpoints) are appended
    to the frame as :meth:`SkeletonSpace.with_derived` appends them to a recording.

    :param space: a :class:`~rehabgp.spaces.skeleton.SkeletonSpace`.
    """

    def __init__(self, space: Any):
        self.space = space
        derived = dict(space.midpoints)
        #: the joints a frame holds, in order: the sensor's own (its file's), without the derived ones
        self.joints = [j for j in space.joints if j not in derived]
        self.n_joints = len(self.joints)
        idx = {j: k for k, j in enumerate(self.joints)}
        self.pairs = np.asarray([[idx[a], idx[b]] for a, b in derived.values()], dtype=np.intp).reshape(-1, 2)
        for k, name in enumerate(derived):
            idx[name] = self.n_joints + k
        self.idx = idx
        self.chain = np.asarray([idx[j] for j in space.trunk_chain], dtype=np.intp)

    def with_derived(self, P: np.ndarray) -> np.ndarray:
        """``(J + derived, 3)``: the frame with its derived joints appended."""
        if not len(self.pairs):
            return P
        return np.concatenate([P, 0.5 * (P[self.pairs[:, 0]] + P[self.pairs[:, 1]])], axis=0)

    def trunk(self, P: np.ndarray) -> float:
        """The trunk length of one frame (derived joints included)."""
        return float(np.linalg.norm(np.diff(P[self.chain], axis=0), axis=1).sum())

    def encode(self, P: np.ndarray, scale: float) -> np.ndarray:
        """``(D,)`` features of one frame with its derived joints (see :meth:`with_derived`)."""
        return self.space.encode_positions(P[None], self.idx, scale)[0]


class StreamingPredictor:
    """Robot angles frame by frame from a trained body-part model.

    >>> sp = StreamingPredictor(load_trained("model.pt"))          # doctest: +SKIP
    >>> sp.predict_frame(positions)  # (J, 3) the sensor's joints -> (13,) degrees   # doctest: +SKIP

    :param trained: a :class:`~rehabgp.workflow.TrainedModel` (or anything with ``model``,
        ``human_space`` and ``robot_space``).
    :param role: the back constraint to read the human with (the model's human view by default).
    :param scale: a fixed body scale (trunk length in sensor units); ``None``: calibrate.
    :param calibration_frames: frames whose median trunk length fixes the scale.
    :param clip_to_limits: clip angles to the robot's joint limits.
    """

    def __init__(self, trained: Any, role: str | None = None, scale: float | None = None,
                 calibration_frames: int = 30, clip_to_limits: bool = True):
        model = trained.model
        self.model = model
        self.human_space = trained.human_space
        if getattr(self.human_space, "smoothing", None):
            raise ConfigError(f"the model's sensor space smooths the joints in time (smoothing="
                              f"{self.human_space.smoothing} s), which a frame-by-frame stream cannot reproduce "
                              "(the filter reads future frames); train with sensor.smoothing=null to stream")
        self.robot_space = trained.robot_space
        self.role = role or model.human_view
        if self.role not in model.roles:
            raise ConfigError(f"role {self.role!r} is not in the model (it has {model.roles})")
        self.parts = [PartPredictor(model.parts[name], spec["human"], spec["robot"], self.role, model.robot_view)
                      for name, spec in model.part_specs.items()]
        self.robot_dim = model.robot_dim
        self.human_dim = int(model.human_dim)
        self.motors = list(self.robot_space.motors)
        self.clip = bool(clip_to_limits)
        if self.clip:
            low, high = self.robot_space.spec.limit_arrays(self.motors)
            self.low, self.high = np.asarray(low, dtype=np.float64), np.asarray(high, dtype=np.float64)
        from rehabgp.spaces.skeleton import SkeletonSpace

        self.encoder = FrameEncoder(self.human_space) if isinstance(self.human_space, SkeletonSpace) else None
        self.scale = None if scale is None else float(scale)
        self.calibration_frames = max(1, int(calibration_frames))
        self._trunks: list[float] = []
        self._last: np.ndarray | None = None
        self._out = np.empty(self.robot_dim)

    # ------------------------------------------------------------------ encoding
    def _repair(self, P: np.ndarray) -> np.ndarray:
        bad = ~np.isfinite(P).all(1) | (P == 0.0).all(1)
        if bad.any():
            if self._last is not None:
                P = P.copy()
                P[bad] = self._last[bad]
            elif bad.all():
                raise DataError("the first frame has no tracked joint")
        if self._last is None:
            self._last = P.copy()
        else:
            self._last[~bad] = P[~bad]
        return P

    def current_scale(self, P: np.ndarray) -> float:
        """The body scale for this frame (and the calibration step it takes)."""
        if self.scale is not None:
            return self.scale
        self._trunks.append(self.encoder.trunk(P))
        value = float(np.median(self._trunks))
        if len(self._trunks) >= self.calibration_frames:
            self.scale = value
        if not math.isfinite(value) or value <= 1e-6:
            raise DataError("trunk length is zero: the spine joints are not tracked")
        return value

    def features(self, positions: Any) -> np.ndarray:
        """The human feature vector of one frame of joint positions ``(J, 3)``."""
        P = np.asarray(positions, dtype=np.float64)
        if self.encoder is None:
            return self._generic_features(P)
        if P.shape != (self.encoder.n_joints, 3):
            raise DataError(f"a frame must hold ({self.encoder.n_joints}, 3) joint positions, got shape {P.shape}")
        P = self.encoder.with_derived(self._repair(P))
        return self.encoder.encode(P, self.current_scale(P))

    def _generic_features(self, P: np.ndarray) -> np.ndarray:
        from rehabgp.data.recording import Recording

        space = self.human_space
        rec = Recording(P[None], 30.0, list(getattr(space, "joints", [])), kind="skeleton")
        return space.encode(rec, scale=self.scale)[0] if self.scale else space.encode(rec)[0]

    # ------------------------------------------------------------------ prediction
    def predict_features(self, h: np.ndarray) -> np.ndarray:
        """Robot angles ``(D_r,)`` of one human feature vector ``(D_h,)`` (refused, as :meth:`predict_batch`
        refuses rows, where its length is not the model's or it holds NaN or infinite values)."""
        h = np.asarray(h, dtype=np.float64)
        if h.shape != (self.human_dim,):
            raise DataError(f"human features: expected ({self.human_dim},) values, got shape {h.shape}")
        if not np.isfinite(h).all():
            finite(h[None], "human features")
        out = np.empty(self.robot_dim)
        for part in self.parts:
            out[part.robot_cols] = part.robot(part.latent(h))
        if self.clip:
            np.clip(out, self.low, self.high, out=out)
        return out

    def predict_frame(self, positions: Any) -> np.ndarray:
        """Robot angles ``(D_r,)`` (degrees, the robot space's motor order) of one frame ``(J, 3)``."""
        return self.predict_features(self.features(positions))

    def predict_batch(self, H: Any) -> np.ndarray:
        """Robot angles ``(T, D_r)`` of human feature rows ``(T, D_h)`` (vectorised; checked as
        :meth:`BodyPartModel.map_to_robot <rehabgp.models.body_parts.BodyPartModel.map_to_robot>` checks them)."""
        H = self.model._check(H, self.human_dim, "human features")
        out = np.empty((H.shape[0], self.robot_dim))
        for part in self.parts:
            out[:, part.robot_cols] = part.robot_batch(part.latent_batch(H))
        if self.clip:
            np.clip(out, self.low, self.high, out=out)
        return out

    def angles_dict(self, angles: np.ndarray) -> dict[str, float]:
        return {m: float(a) for m, a in zip(self.motors, angles)}
