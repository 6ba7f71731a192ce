"""The replay camera: where it looks from, and the projection of 3-D points to pixels."""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

__all__ = ["Camera"]


@dataclass
class Camera:
    """A pinhole camera orbiting ``target``.

    The robot models face ``-y`` with ``z`` up, so ``yaw = 0`` looks at the robot's front;
    a positive ``yaw`` moves the camera towards the robot's left, a negative ``pitch``
    raises it (looking down).

    :param width: image width in pixels.
    :param height: image height in pixels.
    :param distance: metres from the target (``None``: :meth:`framed` chooses, else 1.55, Poppy's).
    :param yaw: degrees about the vertical.
    :param pitch: degrees of elevation (negative: from above).
    :param target: the point looked at (world coordinates, metres; ``None`` as for ``distance``).
    :param fov: vertical field of view in degrees.
    """

    #: the framing of a Poppy Humanoid (0.83 m tall, feet at z = -0.42)
    DEFAULT_DISTANCE = 1.55
    DEFAULT_TARGET = (0.0, 0.0, 0.06)

    def framed(self, bottom: float, top: float) -> "Camera":
        """This camera with ``distance``/``target`` (those left ``None``) framing a robot from ``bottom`` to
        ``top`` (z, metres, arms down) with room for raised arms."""
        height = max(top - bottom, 0.1)
        extent = 1.5 * height
        distance = self.distance if self.distance is not None else \
            (extent / 2) / math.tan(math.radians(self.fov) / 2)
        target = self.target if self.target is not None else (0.0, 0.0, bottom + 0.58 * height)
        return replace(self, distance=float(distance), target=tuple(float(v) for v in target))

    @property
    def _distance(self) -> float:
        return self.DEFAULT_DISTANCE if self.distance is None else float(self.distance)

    @property
    def _target(self) -> np.ndarray:
        return np.asarray(self.DEFAULT_TARGET if self.target is None else self.target, dtype=np.float64)

    width: int = 320
    height: int = 240
    distance: float | None = None
    yaw: float = 12.0
    pitch: float = -12.0
    target: tuple[float, float, float] | None = None
    fov: float = 45.0
    near: float = 0.02
    far: float = 10.0
    up: tuple[float, float, float] = field(default=(0.0, 0.0, 1.0))

    @property
    def eye(self) -> np.ndarray:
        yaw, pitch = math.radians(self.yaw), math.radians(self.pitch)
        direction = np.array([math.sin(yaw) * math.cos(pitch), -math.cos(yaw) * math.cos(pitch), -math.sin(pitch)])
        return self._target + self._distance * direction

    def view_matrix(self) -> list[float]:
        """The OpenGL view matrix (column-major, 16 floats) PyBullet's ``getCameraImage`` takes."""
        eye = self.eye
        target = self._target
        f = target - eye
        f /= np.linalg.norm(f)
        s = np.cross(f, np.asarray(self.up, dtype=np.float64))
        s /= np.linalg.norm(s)
        u = np.cross(s, f)
        M = np.eye(4)
        M[0, :3], M[1, :3], M[2, :3] = s, u, -f
        M[:3, 3] = -M[:3, :3] @ eye
        return [float(v) for v in M.T.reshape(-1)]

    def projection_matrix(self) -> list[float]:
        aspect = self.width / self.height
        f = 1.0 / math.tan(math.radians(self.fov) / 2)
        n, fa = self.near, self.far
        P = np.array([
            [f / aspect, 0, 0, 0],
            [0, f, 0, 0],
            [0, 0, (fa + n) / (n - fa), 2 * fa * n / (n - fa)],
            [0, 0, -1, 0],
        ])
        return [float(v) for v in P.T.reshape(-1)]

    def project(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Pixel coordinates ``(N, 2)`` (x right, y down) and camera depths ``(N,)`` of world points ``(N, 3)``."""
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        V = np.asarray(self.view_matrix()).reshape(4, 4).T
        P = np.asarray(self.projection_matrix()).reshape(4, 4).T
        hom = np.concatenate([pts, np.ones((len(pts), 1))], axis=1)
        cam = hom @ V.T
        clip = cam @ P.T
        w = np.where(np.abs(clip[:, 3]) < 1e-12, 1e-12, clip[:, 3])
        ndc = clip[:, :3] / w[:, None]
        px = (ndc[:, 0] + 1) * 0.5 * self.width
        py = (1 - ndc[:, 1]) * 0.5 * self.height
        return np.stack([px, py], axis=1), -cam[:, 2]

    @classmethod
    def from_config(cls, cfg) -> "Camera":
        """A camera from a mapping (``width``, ``height``, ``distance``, ``yaw``, ``pitch``, ``target``, ``fov``)."""
        if cfg is None:
            return cls()
        if isinstance(cfg, Camera):
            return cfg
        kwargs = {k: cfg[k] for k in ("width", "height", "distance", "yaw", "pitch", "fov", "near", "far")
                  if k in cfg and cfg[k] is not None}
        if "target" in cfg and cfg["target"] is not None:
            kwargs["target"] = tuple(float(v) for v in cfg["target"])
        for k in ("width", "height"):
            if k in kwargs:
                kwargs[k] = int(kwargs[k])
        return cls(**kwargs)
