"""The human skeleton beside (or over) the replayed robot, drawn with the replay camera."""
from __future__ import annotations

from typing import Sequence

import numpy as np

from rehabgp.data.recording import Recording
from rehabgp.errors import DataError
from rehabgp.sim.camera import Camera

__all__ = ["SkeletonTrack", "draw_skeleton", "blank_panel", "role_bones"]

#: world = WORLD_FROM_BODY @ body: body (lateral, up, forward) -> robot world (x left, y back, z up)
WORLD_FROM_BODY = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])

_COLORS = {"left": (40, 110, 230), "right": (240, 130, 40), "mid": (90, 90, 100)}


def _side(name: str) -> str:
    low = name.lower()
    if low.endswith("left") or low.startswith(("left", "l_")):
        return "left"
    if low.endswith("right") or low.startswith(("right", "r_")):
        return "right"
    return "mid"


def role_bones(space) -> list[tuple[str, str]]:
    """Bones to draw from a space's joint roles, for a sensor that declares none: the trunk (``root`` to
    ``spine_top`` to ``head``), the hips and each arm's chain (shoulder, elbow, wrist, hand)."""
    roles = dict(getattr(space, "joint_roles", None) or {})
    root = roles.get("root")
    pairs = [(root, roles.get("spine_top")), (roles.get("spine_top"), roles.get("head")),
             (root, getattr(space, "left_hip", None)), (root, getattr(space, "right_hip", None))]
    for side in ("left", "right"):
        chain = [roles.get(f"{joint}_{side}") for joint in ("shoulder", "elbow", "wrist", "hand")]
        pairs += [(roles.get("spine_top"), chain[0])] + list(zip(chain, chain[1:]))
    return [(a, b) for a, b in pairs if a and b and a != b]


class SkeletonTrack:
    """A skeleton recording placed in the robot's world, sampled by time.

    Joint positions go to the skeleton space's body frame (root at the origin, divided by
    the trunk length), are scaled to the robot's trunk length and put at ``origin``.

    :param recording: a skeleton recording (Kinect v2 joint names unless ``space`` is given).
    :param trunk_length: metres of robot trunk one body-frame unit becomes (Poppy: 0.24).
    :param origin: where the skeleton's root goes (world, metres).
    :param space: a :class:`~rehabgp.spaces.skeleton.SkeletonSpace` (default: Kinect v2).
    :param bones: ``(parent, child)`` joint pairs to draw (default: the space's sensor's bones, else the chains
        of its joint roles: :func:`role_bones`).
    """

    def __init__(self, recording: Recording, trunk_length: float = 0.24, origin: Sequence[float] = (0.0, 0.0, 0.0),
                 space=None, bones: Sequence[tuple[str, str]] | None = None):
        if recording.kind != "skeleton":
            raise DataError("the skeleton shown beside the robot must be a skeleton recording",
                            recording.metadata.get("source"))
        from rehabgp.spaces.kinect import KinectV2Space

        space = space or KinectV2Space()
        body = space.body_positions(recording)
        # the joints a space derives (midpoints) come after the recording's own
        self.names = list(space.with_derived(recording).names) if hasattr(space, "with_derived") else \
            list(recording.names)
        self.points = np.einsum("ij,tkj->tki", WORLD_FROM_BODY, body) * float(trunk_length) + np.asarray(origin)
        self.fps = float(recording.fps)
        self.duration = recording.duration
        if bones is None:
            bones = tuple(getattr(getattr(space, "spec", None), "bones", ())) or role_bones(space)
        self.bones = [(self.names.index(a), self.names.index(b)) for a, b in bones
                      if a in self.names and b in self.names]
        self.colors = [_COLORS[_side(self.names[b])] for _, b in self.bones]

    def at(self, u: float) -> np.ndarray:
        """Joint positions ``(J, 3)`` at normalised time ``u`` in [0, 1] (linear interpolation)."""
        T = len(self.points)
        x = float(np.clip(u, 0.0, 1.0)) * (T - 1)
        i = int(np.floor(x))
        j = min(i + 1, T - 1)
        w = x - i
        return (1 - w) * self.points[i] + w * self.points[j]


def blank_panel(camera: Camera, floor_height: float | None = None, color=(255, 255, 255)) -> np.ndarray:
    """A background panel the size of the camera image, with the floor's horizon line."""
    from PIL import Image, ImageDraw

    img = Image.new("RGB", (camera.width, camera.height), color)
    if floor_height is not None:
        draw = ImageDraw.Draw(img)
        from rehabgp.sim.world import SimWorld

        hx, hy = SimWorld.FLOOR_HALF_EXTENTS
        pts = np.array([[-hx, -hy, floor_height], [hx, -hy, floor_height], [hx, hy, floor_height],
                        [-hx, hy, floor_height]])
        px, depth = camera.project(pts)
        if np.all(depth > 0):
            draw.polygon([tuple(p) for p in px], fill=(190, 195, 195))
    return np.asarray(img)


def draw_skeleton(image: np.ndarray, points: np.ndarray, track: SkeletonTrack, camera: Camera,
                  alpha: float = 1.0, width: int = 3) -> np.ndarray:
    """``image`` with the skeleton ``points`` (``(J, 3)`` world) drawn through ``camera``."""
    from PIL import Image, ImageDraw

    base = Image.fromarray(np.asarray(image, dtype=np.uint8)).convert("RGBA")
    layer = Image.new("RGBA", base.size, (0, 0, 0, 0))
    draw = ImageDraw.Draw(layer)
    px, depth = camera.project(points)
    a = int(round(255 * float(np.clip(alpha, 0, 1))))
    for (i, j), color in zip(track.bones, track.colors):
        if depth[i] > 0 and depth[j] > 0:
            draw.line([tuple(px[i]), tuple(px[j])], fill=color + (a,), width=width)
    r = max(1, width - 1)
    for k in range(len(px)):
        if depth[k] > 0:
            x, y = px[k]
            draw.ellipse([x - r, y - r, x + r, y + r], fill=(60, 60, 60, a))
    return np.asarray(Image.alpha_composite(base, layer).convert("RGB"))
