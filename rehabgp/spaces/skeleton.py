"""Skeleton observation spaces: joint positions in a view-invariant body frame.

The body frame is built per frame from the pelvis and the sensor's vertical:
the lateral axis runs from the right hip to the left hip (projected on the
horizontal plane), the vertical is the sensor's up axis, and the third axis is
their cross product (forward for a right-handed sensor frame). Joints are
expressed relative to the root joint (SpineBase on a Kinect) and divided by the
subject's trunk length (the median over the recording of the root-to-neck-base
chain). A subject turned to the camera or of another height gets the same
features; trunk flexion, lateral tilt and rotation relative to the pelvis
remain in the spine and shoulder joints' coordinates.

Limb joints can instead be expressed in a chest frame (``limb_frame``): origin at their
limb's root joint (the shoulder), axes from the shoulders (lateral) and the upper
spine (up), scaled the same way. An arm pose then reads the same whatever the trunk
does, as a robot's arm motors are relative to its bust.
"""
from __future__ import annotations

import math
import numbers
from dataclasses import replace
from typing import Any, Mapping, Sequence

import numpy as np

from rehabgp.data.recording import Recording
from rehabgp.data.repair import missing_mask, repair_gaps
from rehabgp.errors import DataError
from rehabgp.spaces.base import ObservationSpace

__all__ = ["SkeletonSpace", "body_frame", "to_body_frame", "trunk_length", "with_midpoints"]

_AXES = ("x", "y", "z")


# The helpers below write out what np.cross, np.linalg.norm and np.stack compute, with the same
# arithmetic (so every result is bit-identical), without their overhead on the one-frame arrays of
# streaming.
def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``np.cross`` of ``(T, 3)`` rows with ``(T, 3)`` rows or one 3-vector."""
    a0, a1, a2 = a[:, 0], a[:, 1], a[:, 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    out = np.empty(a.shape)
    out[:, 0] = a1 * b2 - a2 * b1
    out[:, 1] = a2 * b0 - a0 * b2
    out[:, 2] = a0 * b1 - a1 * b0
    return out


def _row_norms(x: np.ndarray) -> np.ndarray:
    """``np.linalg.norm(x, axis=1, keepdims=True)`` of real ``(T, 3)`` rows."""
    return np.sqrt(np.add.reduce(x * x, axis=1, keepdims=True))


def _frames(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """``np.stack([a, b, c], axis=1)``: ``(T, 3, 3)`` whose rows are ``a``, ``b``, ``c``."""
    out = np.empty((a.shape[0], 3, 3))
    out[:, 0], out[:, 1], out[:, 2] = a, b, c
    return out


def body_frame(positions: np.ndarray, root: int, left_hip: int, right_hip: int,
               up: np.ndarray) -> np.ndarray:
    """Per-frame rotation matrices ``(T, 3, 3)`` whose rows are (lateral, up, forward).

    :param positions: ``(T, J, 3)`` joint positions in the sensor frame.
    :param up: the sensor's vertical, a 3-vector.
    """
    up = np.asarray(up, dtype=np.float64)
    up = up / np.linalg.norm(up)
    lateral = positions[:, left_hip] - positions[:, right_hip]
    lateral = lateral - (lateral @ up)[:, None] * up[None, :]
    norm = _row_norms(lateral)
    if (norm < 1e-9).any():
        raise DataError("the hips coincide in some frames: no body frame can be built")
    lateral = lateral / norm
    return _frames(lateral, up, _cross(lateral, up))


def trunk_length(positions: np.ndarray, chain: Sequence[int], source: object | None = None) -> float:
    """Median over frames of the summed bone lengths along ``chain`` (``source``: the file, for the error)."""
    segs = np.diff(positions[:, list(chain)], axis=1)
    with np.errstate(over="ignore", invalid="ignore"):
        lengths = np.linalg.norm(segs, axis=-1).sum(axis=1)
    value = float(np.median(lengths))
    if not np.isfinite(value):
        raise DataError("the trunk's joints are too far apart to measure (expected joint positions in the "
                        "sensor's units, e.g. metres)", source)
    if value <= 1e-6:
        raise DataError("trunk length is zero: the spine joints are not tracked", source)
    return value


def to_body_frame(positions: np.ndarray, root: int, left_hip: int, right_hip: int, up: np.ndarray,
                  scale: float) -> np.ndarray:
    """``(T, J, 3)`` positions relative to the root, in the body frame, divided by ``scale``."""
    R = body_frame(positions, root, left_hip, right_hip, up)
    centred = positions - positions[:, root:root + 1]
    return np.einsum("tij,tkj->tki", R, centred) / scale


def with_midpoints(recording: Recording, midpoints: Mapping[str, Sequence[str]]) -> Recording:
    """The recording with each ``name: (a, b)`` midpoint appended as a joint (if absent and computable)."""
    add = {name: pair for name, pair in midpoints.items()
           if name not in recording.names and all(j in recording.names for j in pair)}
    if not add or recording.kind != "skeleton":
        return recording
    cols = [0.5 * (recording.frames[:, recording.names.index(a)] + recording.frames[:, recording.names.index(b)])
            for a, b in add.values()]
    frames = np.concatenate([recording.frames, np.stack(cols, axis=1)], axis=1)
    ori = recording.orientations
    if ori is not None:
        ori = np.concatenate([ori, np.full((ori.shape[0], len(add), 4), np.nan)], axis=1)
    return replace(recording, frames=frames, names=recording.names + list(add), orientations=ori,
                   metadata=dict(recording.metadata))


class SkeletonSpace(ObservationSpace):
    """Joint positions of a skeleton sensor in the view-invariant body frame.

    Sensors differ only by their joint map: :class:`rehabgp.spaces.SensorSpace` builds one from a
    registered :class:`rehabgp.spaces.SensorSpec`.

    :param name: space name.
    :param joints: the sensor's joints, in file order.
    :param root: joint at the origin of the body frame.
    :param left_hip: joint giving the pelvis' left side.
    :param right_hip: joint giving the pelvis' right side.
    :param trunk_chain: joints whose bone lengths sum to the body scale.
    :param up: the sensor's vertical in its own coordinates.
    :param feature_joints: joints that become features (default: all but the root).
    :param nominal_scale: trunk length (sensor units) used by :meth:`decode`.
    :param joint_parts: a default ``{part: [joints]}`` map for body-part configs.
    :param max_gap: longest run of untracked frames interpolated per joint.
    :param limb_frame: ``{"left": str, "right": str, "bottom": str, "top": str, "roots": {joint: root joint}}``:
        joints listed in ``roots`` are encoded relative to their root in the chest frame whose lateral
        axis runs from ``right`` to ``left`` and whose up axis from ``bottom`` to ``top``.
    :param smoothing: temporal Gaussian smoothing of the joint positions, its standard deviation in
        seconds (converted to frames at each recording's rate), applied after untracked gaps are
        filled; ``None`` or ``0``: none. Against sensor noise (Kinect: about 1 cm per joint).
    :param midpoints: ``{derived joint: (joint a, joint b)}``: joints the sensor lacks (a pelvis, a neck
        base), computed on the fly as the midpoint of two it has.
    """

    def __init__(self, name: str, joints: Sequence[str], root: str, left_hip: str, right_hip: str,
                 trunk_chain: Sequence[str], up: Sequence[float] = (0.0, 1.0, 0.0),
                 feature_joints: Sequence[str] | None = None, nominal_scale: float = 0.5,
                 joint_parts: dict[str, list[str]] | None = None, max_gap: int = 15,
                 limb_frame: dict[str, Any] | None = None, smoothing: float | None = None,
                 midpoints: Mapping[str, Sequence[str]] | None = None):
        self.name = name
        self.midpoints = {k: tuple(v) for k, v in (midpoints or {}).items()}
        bad = isinstance(smoothing, bool) or (smoothing is not None and not isinstance(smoothing, numbers.Real))
        if bad or (smoothing is not None and not 0.0 <= float(smoothing) < math.inf):
            from rehabgp.errors import ConfigError

            raise ConfigError(f"space {name!r}: smoothing must be null or a finite standard deviation in "
                              f"seconds >= 0, got {smoothing!r}")
        self.smoothing = None if not smoothing else float(smoothing)
        self.joints = list(joints)
        for j in [root, left_hip, right_hip, *trunk_chain]:
            if j not in self.joints:
                raise DataError(f"space {name!r}: joint {j!r} is not one of its joints")
        self.root, self.left_hip, self.right_hip = root, left_hip, right_hip
        self.trunk_chain = list(trunk_chain)
        self.up = np.asarray(up, dtype=np.float64)
        self.feature_joints = [j for j in self.joints if j != root] if feature_joints is None else list(feature_joints)
        self.nominal_scale = float(nominal_scale)
        self.joint_parts = {p: [j for j in js if j in self.feature_joints] for p, js in (joint_parts or {}).items()}
        self.joint_parts = {p: js for p, js in self.joint_parts.items() if js}
        self.max_gap = int(max_gap)
        self.limb_frame = dict(limb_frame) if limb_frame else None
        if self.limb_frame:
            needed = [self.limb_frame[k] for k in ("left", "right", "bottom", "top")]
            needed += list(self.limb_frame["roots"]) + list(self.limb_frame["roots"].values())
            unknown = [j for j in needed if j not in self.joints]
            if unknown:
                raise DataError(f"space {name!r}: limb frame names unknown joints {unknown}")
            # only the limb joints that are features are re-expressed in the chest frame
            roots = {j: r for j, r in self.limb_frame["roots"].items() if j in self.feature_joints}
            self.limb_frame = dict(self.limb_frame, roots=roots) if roots else None

    #: the sensor's joint for each anatomical role a robot plugin's retargeting reads: ``root``,
    #: ``spine_mid``, ``spine_top``, ``neck``, ``head`` and ``shoulder_``/``elbow_``/``wrist_``/``hand_``/
    #: ``thumb_`` + ``left``/``right``; a sensor lists those it has (see ``docs/robot_plugins.md``)
    joint_roles: dict[str, str] = {}

    def with_derived(self, recording: Recording) -> Recording:
        """The recording with the joints this space derives from others (:attr:`midpoints`) appended."""
        return with_midpoints(recording, self.midpoints) if self.midpoints else recording

    def role_positions(self, recording: Recording, roles: Mapping[str, str] | None = None,
                       optional: Sequence[str] = ()) -> dict[str, np.ndarray]:
        """Body-frame positions ``{role: (T, 3)}`` of the joints ``roles`` names (default: :attr:`joint_roles`).

        :param optional: roles left out, rather than refused, where the recording lacks their joint.
        :raises DataError: a required role's joint is missing (the joints named).
        """
        roles = dict(self.joint_roles if roles is None else roles)
        recording = self.with_derived(recording)
        roles = {r: j for r, j in roles.items() if r not in optional or j in recording.names}
        missing = sorted({j for j in roles.values() if j not in recording.names})
        if missing:
            raise DataError(f"space {self.name!r}: the recording lacks the joints {missing}",
                            recording.metadata.get("source"))
        pos = self.body_positions(recording)
        return {r: pos[:, recording.names.index(j)] for r, j in roles.items()}

    @property
    def items(self) -> list[str]:
        return list(self.feature_joints)

    @property
    def feature_names(self) -> list[str]:
        return [f"{j}.{a}" for j in self.feature_joints for a in _AXES]

    def item_columns(self, item: str) -> list[int]:
        k = self.feature_joints.index(item)
        return [3 * k, 3 * k + 1, 3 * k + 2]

    def _idx(self, recording: Recording) -> dict[str, int]:
        if recording.kind != "skeleton":
            raise DataError(f"space {self.name!r} needs a skeleton recording, got a {recording.kind} one",
                            recording.metadata.get("source"))
        needed = {self.root, self.left_hip, self.right_hip, *self.trunk_chain, *self.feature_joints}
        if self.limb_frame:
            lf = self.limb_frame
            needed |= {lf["left"], lf["right"], lf["bottom"], lf["top"], *lf["roots"].values()}
        missing = [j for j in needed if j not in recording.names]
        if missing:
            raise DataError(f"recording lacks joints {sorted(missing)} needed by space {self.name!r}",
                            recording.metadata.get("source"))
        return {j: recording.names.index(j) for j in recording.names}

    def _prepared(self, recording: Recording, idx: dict[str, int], scale: float | None) -> tuple[np.ndarray, float]:
        """The frames with untracked joints interpolated (and smoothed), and the body scale."""
        frames = recording.frames
        # a decoded recording holds its root at the origin on purpose: nothing is untracked
        if not recording.metadata.get("decoded") and missing_mask(frames).any():
            frames, _, _ = repair_gaps(frames, max_gap=self.max_gap, min_frames=1,
                                       source=recording.metadata.get("source"))
        if self.smoothing and not recording.metadata.get("decoded") and frames.shape[0] > 1:
            from scipy.ndimage import gaussian_filter1d

            frames = gaussian_filter1d(frames, self.smoothing * float(recording.fps), axis=0, mode="nearest")
        if scale is None:
            scale = recording.metadata.get("body_scale")
        if scale is None and frames.shape[0] == 0:
            raise DataError("the recording has no frames (nothing to measure the body scale on)",
                            recording.metadata.get("source"))
        if scale is None:
            scale = trunk_length(frames, [idx[j] for j in self.trunk_chain], recording.metadata.get("source"))
        return frames, float(scale)

    def body_positions(self, recording: Recording, scale: float | None = None) -> np.ndarray:
        """``(T, J, 3)`` positions in the body frame, scaled; untracked joints interpolated first."""
        recording = self.with_derived(recording)
        idx = self._idx(recording)
        frames, scale = self._prepared(recording, idx, scale)
        return to_body_frame(frames, idx[self.root], idx[self.left_hip], idx[self.right_hip], self.up, scale)

    def _chest_frame(self, local: np.ndarray, idx: dict[str, int]) -> np.ndarray:
        """``(T, 3, 3)`` rows (lateral, up, forward) of the chest frame from body-frame positions."""
        lf = self.limb_frame
        lateral = local[:, idx[lf["left"]]] - local[:, idx[lf["right"]]]
        up = local[:, idx[lf["top"]]] - local[:, idx[lf["bottom"]]]
        lateral = lateral / np.maximum(_row_norms(lateral), 1e-9)
        up = up - (up * lateral).sum(1, keepdims=True) * lateral
        up = up / np.maximum(_row_norms(up), 1e-9)
        return _frames(lateral, up, _cross(lateral, up))

    def encode_positions(self, frames: np.ndarray, idx: Mapping[str, int], scale: float) -> np.ndarray:
        """``(T, D)`` features of tracked ``(T, J, 3)`` positions at a given body scale.

        The one encoding: :meth:`encode` calls it on a whole recording (after repairing it), the
        streaming predictor on one frame at a time (``T = 1``).

        :param frames: positions in the sensor frame, every joint the space needs tracked.
        :param idx: ``{joint: column of frames}`` (derived joints included).
        :param scale: the body scale (trunk length, sensor units).
        """
        local = to_body_frame(frames, idx[self.root], idx[self.left_hip], idx[self.right_hip], self.up, scale)
        if self.limb_frame:
            R = self._chest_frame(local, idx)
            limbs = [idx[j] for j in self.limb_frame["roots"]]
            roots = [idx[r] for r in self.limb_frame["roots"].values()]
            local[:, limbs] = np.einsum("tij,tkj->tki", R, local[:, limbs] - local[:, roots])
        cols = [idx[j] for j in self.feature_joints]
        return local[:, cols].reshape(local.shape[0], 3 * len(cols))

    def encode(self, recording: Recording, scale: float | None = None) -> np.ndarray:
        recording = self.with_derived(recording)
        idx = self._idx(recording)
        frames, scale = self._prepared(recording, idx, scale)
        return self.encode_positions(frames, idx, scale)

    def decode(self, features: np.ndarray, fps: float = 30.0, metadata: dict | None = None) -> Recording:
        features = np.asarray(features, dtype=np.float64)
        if features.ndim != 2 or features.shape[1] != self.dim:
            raise DataError(f"space {self.name!r} decodes (T, {self.dim}) features, got {features.shape}")
        T = features.shape[0]
        joints = [self.root] + self.feature_joints
        frames = np.concatenate([np.zeros((T, 1, 3)), features.reshape(T, -1, 3)], axis=1)
        if self.limb_frame:
            idx = {j: k for k, j in enumerate(joints)}
            R = self._chest_frame(frames, idx)
            for joint, root in self.limb_frame["roots"].items():
                if joint in idx:
                    frames[:, idx[joint]] = frames[:, idx[root]] + np.einsum("tji,tj->ti", R, frames[:, idx[joint]])
        frames = frames * self.nominal_scale
        metadata = dict(metadata or {}, decoded=True)
        return Recording(frames, fps, joints, kind="skeleton", metadata=metadata)
