"""A PyBullet world holding one robot: joint positions in, link poses, self-collisions and images out."""
from __future__ import annotations

import contextlib
import os
import pkgutil
from pathlib import Path
from typing import Iterator, Mapping

import numpy as np

from rehabgp.errors import DataError, PluginError
from rehabgp.sim.camera import Camera

__all__ = ["SimWorld", "choose_renderer", "gui_available"]


def gui_available() -> bool:
    """Whether a display exists for PyBullet's GUI."""
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def choose_renderer(renderer: str = "auto") -> str:
    """``"tiny"`` or ``"egl"``: ``auto`` takes EGL only where a GPU device and the EGL plugin exist.

    On a CPU-only machine the EGL plugin falls back to a software rasteriser that is
    slower than PyBullet's TinyRenderer, so ``auto`` keeps TinyRenderer there.
    """
    renderer = (renderer or "auto").lower()
    if renderer not in ("auto", "tiny", "egl"):
        raise DataError(f"renderer must be auto, tiny or egl, got {renderer!r}")
    if renderer != "auto":
        return renderer
    has_gpu = os.path.exists("/dev/nvidia0") or os.environ.get("REHABGP_EGL") == "1"
    return "egl" if has_gpu and pkgutil.get_loader("eglRenderer") is not None else "tiny"


@contextlib.contextmanager
def _quiet_fd(enabled: bool = True) -> Iterator[None]:
    """Silence C-level stdout (PyBullet's EGL plugin prints to it)."""
    if not enabled:
        yield
        return
    try:
        fd = os.dup(1)
    except OSError:  # pragma: no cover
        yield
        return
    try:
        with open(os.devnull, "wb") as null:
            os.dup2(null.fileno(), 1)
        yield
    finally:
        os.dup2(fd, 1)
        os.close(fd)


class SimWorld:
    """One robot in its own PyBullet client, base fixed at the origin.

    :param urdf_path: the robot's URDF.
    :param gui: open the PyBullet GUI (needs a display) instead of DIRECT mode.
    :param floor_height: z of a grey floor drawn under the robot, or ``None`` for none
        (visual only; not part of collision checks).
    :param renderer: ``auto``, ``tiny`` (TinyRenderer, CPU) or ``egl``.
    :param collision_min_tree_distance: link pairs this close in the kinematic tree
        (joints between them) are never reported as self-colliding (they touch by design).
    :param allowed_pairs: further link-name pairs never reported.
    """

    def __init__(self, urdf_path: str | os.PathLike, gui: bool = False, floor_height: float | None = None,
                 renderer: str = "auto", collision_min_tree_distance: int = 2,
                 allowed_pairs: list[tuple[str, str]] | None = None):
        import pybullet as pb

        self.pb = pb
        self.urdf_path = Path(urdf_path)
        if not self.urdf_path.exists():
            raise PluginError(f"URDF {self.urdf_path} does not exist")
        if gui and not gui_available():
            raise DataError("gui=true needs a display (DISPLAY is not set); replay runs headless without it")
        self.gui = gui
        self.client = pb.connect(pb.GUI if gui else pb.DIRECT)
        if self.client < 0:  # pragma: no cover
            raise DataError("PyBullet could not connect")
        self.renderer = "gui" if gui else choose_renderer(renderer)
        self._egl_plugin = None
        if self.renderer == "egl":
            loader = pkgutil.get_loader("eglRenderer")
            with _quiet_fd():
                plugin = pb.loadPlugin(loader.get_filename(), "_eglRendererPlugin", physicsClientId=self.client)
            if plugin < 0:
                self.renderer = "tiny"
            else:
                self._egl_plugin = plugin
        flags = pb.URDF_USE_SELF_COLLISION | pb.URDF_USE_SELF_COLLISION_EXCLUDE_PARENT
        try:
            self.body = pb.loadURDF(str(self.urdf_path), basePosition=(0, 0, 0), useFixedBase=True, flags=flags,
                                    physicsClientId=self.client)
        except pb.error as exc:
            pb.disconnect(self.client)
            raise PluginError(f"PyBullet cannot load URDF {self.urdf_path}: {exc}") from exc
        self.joint_index: dict[str, int] = {}
        self.link_index: dict[str, int] = {pb.getBodyInfo(self.body, physicsClientId=self.client)[0].decode(): -1}
        self.joint_limits: dict[str, tuple[float, float]] = {}
        self._parent: dict[int, int] = {}
        for i in range(pb.getNumJoints(self.body, physicsClientId=self.client)):
            info = pb.getJointInfo(self.body, i, physicsClientId=self.client)
            if info[2] != pb.JOINT_FIXED:
                self.joint_index[info[1].decode()] = i
                self.joint_limits[info[1].decode()] = (float(info[8]), float(info[9]))
            self.link_index[info[12].decode()] = i
            self._parent[i] = int(info[16])
        self.link_name = {i: n for n, i in self.link_index.items()}
        self.floor = None
        if floor_height is not None:
            self._add_floor(float(floor_height))
        self._configure_collisions(collision_min_tree_distance, allowed_pairs or [])

    # -- set-up -------------------------------------------------------------------------------------------------
    #: half extents (x, y) of the floor drawn under the robot, metres
    FLOOR_HALF_EXTENTS = (0.6, 0.5)

    def _add_floor(self, z: float) -> None:
        pb = self.pb
        hx, hy = self.FLOOR_HALF_EXTENTS
        vis = pb.createVisualShape(pb.GEOM_BOX, halfExtents=[hx, hy, 0.005], rgbaColor=[0.78, 0.80, 0.80, 1],
                                   physicsClientId=self.client)
        self.floor = pb.createMultiBody(baseMass=0, baseVisualShapeIndex=vis, basePosition=[0, 0, z - 0.005],
                                        physicsClientId=self.client)

    def add_floor(self, z: float | None = None) -> float:
        """Draw a floor (visual only) at ``z``, default: under the robot's lowest point now; returns its height."""
        if z is None:
            z = min(self.pb.getAABB(self.body, i, physicsClientId=self.client)[0][2] for i in self.link_index.values())
        self._add_floor(float(z))
        return float(z)

    def _tree_distance(self, a: int, b: int) -> int:
        def chain(i: int) -> list[int]:
            out = [i]
            while i != -1:
                i = self._parent.get(i, -1)
                out.append(i)
            return out

        ca, cb = chain(a), chain(b)
        common = next(x for x in ca if x in cb)
        return ca.index(common) + cb.index(common)

    def _configure_collisions(self, min_tree_distance: int, allowed: list[tuple[str, str]]) -> None:
        pb = self.pb
        links = sorted(self.link_index.values())
        has_shape = {i: bool(pb.getCollisionShapeData(self.body, i, physicsClientId=self.client)) for i in links}
        allowed_set = {frozenset(p) for p in allowed}
        self.collision_pairs: list[tuple[int, int]] = []
        for x in range(len(links)):
            for y in range(x + 1, len(links)):
                a, b = links[x], links[y]
                skip = (not has_shape[a] or not has_shape[b] or self._tree_distance(a, b) <= min_tree_distance
                        or frozenset((self.link_name[a], self.link_name[b])) in allowed_set)
                if skip:
                    pb.setCollisionFilterPair(self.body, self.body, a, b, 0, physicsClientId=self.client)
                else:
                    self.collision_pairs.append((a, b))

    # -- state ------------------------------------------------------------------------------------------------------
    def set_joints(self, positions: Mapping[str, float]) -> None:
        """Put joints at ``positions`` (radians); unknown names raise :class:`DataError`."""
        pb = self.pb
        for name, value in positions.items():
            idx = self.joint_index.get(name)
            if idx is None:
                raise DataError(f"the robot model {self.urdf_path.name} has no joint {name!r}")
            pb.resetJointState(self.body, idx, float(value), physicsClientId=self.client)

    def link_frames(self) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """``{link: (position (3,), quaternion xyzw (4,))}`` of the URDF link frames (base included)."""
        pb = self.pb
        out = {}
        for name, idx in self.link_index.items():
            if idx == -1:
                # the base's reported pose is its inertial frame; its link frame is fixed at the origin
                out[name] = (np.zeros(3), np.array([0.0, 0.0, 0.0, 1.0]))
                continue
            state = pb.getLinkState(self.body, idx, computeForwardKinematics=True, physicsClientId=self.client)
            out[name] = (np.array(state[4]), np.array(state[5]))
        return out

    def link_positions(self) -> dict[str, np.ndarray]:
        return {k: v[0] for k, v in self.link_frames().items()}

    def self_collisions(self, tolerance: float = 0.001) -> list[tuple[str, str]]:
        """Link pairs (sorted names) that interpenetrate by more than ``tolerance`` metres now."""
        pb = self.pb
        pb.performCollisionDetection(physicsClientId=self.client)
        found = set()
        for c in pb.getContactPoints(bodyA=self.body, bodyB=self.body, physicsClientId=self.client):
            if c[8] < -tolerance:
                a, b = self.link_name.get(c[3]), self.link_name.get(c[4])
                if a is not None and b is not None and a != b:
                    found.add(tuple(sorted((a, b))))
        return sorted(found)

    # -- images -----------------------------------------------------------------------------------------------------
    def render(self, camera: Camera | None = None) -> np.ndarray:
        """An RGB image ``(H, W, 3)`` uint8 of the scene."""
        pb = self.pb
        camera = camera or Camera()
        renderer = pb.ER_BULLET_HARDWARE_OPENGL if self.renderer in ("egl", "gui") else pb.ER_TINY_RENDERER
        _, _, rgba, _, _ = pb.getCameraImage(
            camera.width, camera.height, viewMatrix=camera.view_matrix(), projectionMatrix=camera.projection_matrix(),
            renderer=renderer, flags=pb.ER_NO_SEGMENTATION_MASK, lightDirection=[0.4, -1.0, 1.2],
            shadow=0, physicsClientId=self.client)
        img = np.asarray(rgba, dtype=np.uint8).reshape(camera.height, camera.width, 4)
        return np.ascontiguousarray(img[:, :, :3])

    # -- life cycle -------------------------------------------------------------------------------------------------
    def close(self) -> None:
        if self.client is not None and self.client >= 0:
            try:
                if self._egl_plugin is not None:
                    with _quiet_fd():
                        self.pb.unloadPlugin(self._egl_plugin, physicsClientId=self.client)
                self.pb.disconnect(self.client)
            except self.pb.error:  # pragma: no cover
                pass
            self.client = None

    def __enter__(self) -> "SimWorld":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __del__(self) -> None:  # pragma: no cover
        try:
            self.close()
        except Exception:
            pass
