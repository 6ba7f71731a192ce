"""The synthetic subjects of the embedded default: morphology and placement (:class:`Subject`), the kinematic model
that turns anatomical angles into Kinect v2 joint positions (:func:`human_skeleton`) and the sensor's noise."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rehabgp.data.synthetic_exercises import _I
from rehabgp.spaces.kinect import KINECT_V2_JOINTS

__all__ = ["Subject", "THERAPIST", "PATIENT", "human_skeleton"]


@dataclass(frozen=True)
class Subject:
    """Morphology and placement of a synthetic subject.

    :param scale: overall size (1.0: trunk of about 0.44 m).
    :param bone_factors: per-bone multiplicative factors (seeded per subject).
    :param yaw: rotation about the vertical relative to facing the camera, degrees.
    :param position: SpineBase position in the camera frame, metres.
    """

    name: str
    scale: float = 1.0
    seed: int = 0
    yaw: float = 0.0
    position: tuple[float, float, float] = (0.0, -0.25, 2.4)
    amplitude: float = 1.0

    def bones(self) -> dict[str, float]:
        # the Kinect v2's joint centres (measured on the KERAAL sample's recordings: its bones, median over
        # frames, are shorter than anatomical segments: upper arm 0.25-0.28 m, shoulder to spine 0.16-0.17 m)
        base = dict(hip=0.075, hip_drop=0.045, spine_low=0.25, spine_up=0.19, neck=0.06, head=0.14, shoulder=0.165,
                    upper_arm=0.265, forearm=0.245, hand=0.07, tip=0.06, thigh=0.42, shin=0.42, foot=0.15)
        rng = np.random.default_rng(10_007 + self.seed)
        return {k: v * self.scale * float(rng.uniform(0.95, 1.05)) for k, v in base.items()}


THERAPIST = Subject("therapist", scale=1.0, seed=1, yaw=10.0, position=(0.05, -0.25, 2.4))
PATIENT = Subject("patient", scale=1.12, seed=2, yaw=-25.0, position=(-0.2, -0.3, 2.8), amplitude=0.95)


def _rx(a: np.ndarray) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    return np.stack([np.stack([o, z, z], -1), np.stack([z, c, -s], -1), np.stack([z, s, c], -1)], -2)


def _ry(a: np.ndarray) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    return np.stack([np.stack([c, z, s], -1), np.stack([z, o, z], -1), np.stack([-s, z, c], -1)], -2)


def _rz(a: np.ndarray) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    return np.stack([np.stack([c, -s, z], -1), np.stack([s, c, z], -1), np.stack([z, z, o], -1)], -2)


def _apply(R: np.ndarray, v: np.ndarray) -> np.ndarray:
    return np.einsum("tij,tj->ti", R, v)


def _rodrigues(v: np.ndarray, axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    axis = axis / np.linalg.norm(axis, axis=1, keepdims=True)
    c, s = np.cos(angle)[:, None], np.sin(angle)[:, None]
    return v * c + np.cross(axis, v) * s + axis * (axis * v).sum(1, keepdims=True) * (1 - c)


def human_skeleton(angles: np.ndarray, subject: Subject) -> np.ndarray:
    """``(T, 25, 3)`` Kinect v2 joint positions (camera frame, metres) of a seated subject.

    The body frame has x to the subject's left, y up and z forward; the subject faces the
    camera, turned by ``subject.yaw`` about the vertical.
    """
    a = np.deg2rad(np.asarray(angles, dtype=np.float64))
    T = a.shape[0]
    b = subject.bones()
    g = lambda name: a[:, _I[name]]  # noqa: E731
    vec = lambda x, y, z: np.tile(np.array([x, y, z], dtype=np.float64), (T, 1))  # noqa: E731

    def trunk(f: float) -> np.ndarray:
        return _ry(f * g("trunk_rot")) @ _rz(f * g("trunk_tilt")) @ _rx(f * g("trunk_flex"))

    R_low, R_up = trunk(0.4), trunk(1.0)
    J: dict[str, np.ndarray] = {}
    J["SpineBase"] = np.zeros((T, 3))
    J["SpineMid"] = _apply(R_low, vec(0, b["spine_low"], 0))
    J["SpineShoulder"] = J["SpineMid"] + _apply(R_up, vec(0, b["spine_up"], 0))
    J["Neck"] = J["SpineShoulder"] + _apply(R_up, vec(0, b["neck"], 0.01))
    J["Head"] = J["Neck"] + _apply(R_up, vec(0, b["head"], 0.02))
    for side, sign in (("Left", 1.0), ("Right", -1.0)):
        s = side[0].lower()
        J[f"Hip{side}"] = vec(sign * b["hip"], -b["hip_drop"], 0.0)
        J[f"Knee{side}"] = J[f"Hip{side}"] + vec(sign * 0.03, -0.03, b["thigh"])
        J[f"Ankle{side}"] = J[f"Knee{side}"] + vec(0.0, -b["shin"], -0.03)
        J[f"Foot{side}"] = J[f"Ankle{side}"] + vec(0.0, -0.04, b["foot"])
        shoulder = J["SpineShoulder"] + _apply(R_up, vec(sign * b["shoulder"], -0.03, 0.0))
        R_arm = _rx(-g(f"{s}_flex")) @ _rz(sign * g(f"{s}_abd"))
        d = _apply(R_arm, vec(0, -1, 0))
        bend = _apply(R_arm, vec(0, 0, 1))
        bend = _rodrigues(bend, d, sign * g(f"{s}_rot"))
        elbow_angle = g(f"{s}_elbow")[:, None]
        fore = np.cos(elbow_angle) * d + np.sin(elbow_angle) * bend
        d_w, fore_w = _apply(R_up, d), _apply(R_up, fore)
        thumb_dir = _apply(R_up, np.cross(d, bend)) * sign
        J[f"Shoulder{side}"] = shoulder
        J[f"Elbow{side}"] = shoulder + b["upper_arm"] * d_w
        J[f"Wrist{side}"] = J[f"Elbow{side}"] + b["forearm"] * fore_w
        J[f"Hand{side}"] = J[f"Wrist{side}"] + b["hand"] * fore_w
        J[f"HandTip{side}"] = J[f"Hand{side}"] + b["tip"] * fore_w
        J[f"Thumb{side}"] = J[f"Wrist{side}"] + 0.05 * fore_w + 0.04 * thumb_dir
    body = np.stack([J[name] for name in KINECT_V2_JOINTS], axis=1)
    # body frame (x left, y up, z forward) -> camera frame: the subject faces the camera (-z)
    yaw = np.deg2rad(subject.yaw)
    R_cam = np.array([[-1.0, 0, 0], [0, 1.0, 0], [0, 0, -1.0]]) @ _ry(np.array([yaw]))[0]
    return body @ R_cam.T + np.asarray(subject.position)


def _kinect_noise(frames: np.ndarray, rng: np.random.Generator, sigma: float = 0.008, white: float = 0.0015,
                  smoothing: float = 4.0, jitter_rate: float = 0.003, dropout_rate: float = 0.002) -> np.ndarray:
    """Add Kinect-like noise: ~1.4 cm per joint that drifts smoothly, little frame-to-frame jitter, rare 5 cm
    glitches and rare untracked (zero) joints.

    The sensor's error is mostly slow (its skeleton is filtered over frames): a Gaussian-smoothed
    process of ``sigma`` metres per coordinate, correlated over ``smoothing`` frames (standard deviation
    of the smoothing window), plus ``white`` metres of independent noise per frame. Measured on the
    KERAAL sample's Kinect recordings, the frame-to-frame noise (second differences of the arm joints,
    robust) is 1-2.5 mm; an independent 9 mm per frame (this generator before) gave 9.
    """
    from scipy.ndimage import gaussian_filter1d

    T, J, _ = frames.shape
    drift = rng.normal(0.0, 1.0, size=frames.shape)
    if T > 1 and smoothing > 0:
        # unit variance again after the smoothing: a Gaussian window of std s keeps 1 / (2 s sqrt(pi)) of it
        drift = gaussian_filter1d(drift, smoothing, axis=0, mode="reflect") * np.sqrt(2.0 * smoothing * np.sqrt(np.pi))
    out = frames + sigma * drift + rng.normal(0.0, white, size=frames.shape)
    distal = [KINECT_V2_JOINTS.index(n) for n in ("HandLeft", "HandRight", "WristLeft", "WristRight", "HandTipLeft",
                                                    "HandTipRight", "ThumbLeft", "ThumbRight", "FootLeft",
                                                    "FootRight", "AnkleLeft", "AnkleRight")]
    for t in np.flatnonzero(rng.random(T) < jitter_rate):
        j = int(rng.integers(J))
        n = int(rng.integers(1, 4))
        out[t:t + n, j] += rng.normal(0.0, 0.05, size=3)
    for t in np.flatnonzero(rng.random(T) < dropout_rate):
        j = distal[int(rng.integers(len(distal)))]
        n = int(rng.integers(1, 5))
        out[t:t + n, j] = 0.0
    return out
