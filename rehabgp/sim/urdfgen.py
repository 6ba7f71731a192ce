"""A small URDF writer for robots made of simple shapes (boxes, cylinders, capsules, spheres).

Robot plugins describe their kinematic tree as a table of revolute joints and each link
as a few primitive shapes; :func:`urdf_text` turns that into URDF XML that PyBullet
loads (capsules are a PyBullet extension of URDF). Masses and inertias are estimated
from the shapes (uniform density): replay only sets joint positions, so they merely
have to be physically valid.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Iterable, Mapping, Sequence
from xml.sax.saxutils import quoteattr

__all__ = ["Shape", "box", "sphere", "capsule_y", "cylinder_y", "capsule_z", "cylinder_z", "capsule_x", "RevoluteJoint",
           "urdf_text", "MATERIALS"]

#: named RGBA colours every generated URDF defines
MATERIALS = {
    "white": (0.92, 0.92, 0.90, 1.0),
    "light": (0.80, 0.82, 0.84, 1.0),
    "dark": (0.22, 0.22, 0.25, 1.0),
    "left": (0.25, 0.50, 0.90, 1.0),
    "right": (0.95, 0.55, 0.20, 1.0),
    "screen": (0.08, 0.10, 0.14, 1.0),
}


@dataclass(frozen=True)
class Shape:
    """One primitive of a link, in the link frame.

    :param kind: ``box`` (size = x, y, z), ``sphere`` (radius), ``cylinder`` / ``capsule``
        (radius, length of the straight part; along the shape frame's z axis).
    :param xyz: the shape's centre.
    :param rpy: the shape frame's orientation.
    :param material: a :data:`MATERIALS` name.
    :param collision: also a collision shape (used by self-collision checks).
    """

    kind: str
    dims: tuple[float, ...]
    xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)
    material: str = "white"
    collision: bool = True

    def volume(self) -> float:
        if self.kind == "box":
            x, y, z = self.dims
            return x * y * z
        if self.kind == "sphere":
            return 4.0 / 3.0 * math.pi * self.dims[0] ** 3
        r, length = self.dims
        vol = math.pi * r * r * length
        if self.kind == "capsule":
            vol += 4.0 / 3.0 * math.pi * r ** 3
        return vol

    def geometry_xml(self) -> str:
        if self.kind == "box":
            return '<box size="%s"/>' % _fmt(self.dims)
        if self.kind == "sphere":
            return '<sphere radius="%s"/>' % _num(self.dims[0])
        if self.kind in ("cylinder", "capsule"):
            return '<%s radius="%s" length="%s"/>' % (self.kind, _num(self.dims[0]), _num(self.dims[1]))
        raise ValueError(f"unknown shape kind {self.kind!r}")

    def inertia(self, mass: float) -> tuple[float, float, float]:
        """Principal moments about the shape's centre, in the shape frame."""
        if self.kind == "box":
            x, y, z = self.dims
            return (mass * (y * y + z * z) / 12, mass * (x * x + z * z) / 12, mass * (x * x + y * y) / 12)
        if self.kind == "sphere":
            i = 0.4 * mass * self.dims[0] ** 2
            return (i, i, i)
        r, length = self.dims
        h = length + (2 * r if self.kind == "capsule" else 0.0)
        ixx = mass * (3 * r * r + h * h) / 12
        return (ixx, ixx, 0.5 * mass * r * r)


_Y = (math.pi / 2, 0.0, 0.0)
_X = (0.0, math.pi / 2, 0.0)


def box(center, size, material="white", collision=True) -> Shape:
    return Shape("box", tuple(size), tuple(center), (0.0, 0.0, 0.0), material, collision)


def sphere(center, radius, material="white", collision=True) -> Shape:
    return Shape("sphere", (radius,), tuple(center), (0.0, 0.0, 0.0), material, collision)


def capsule_y(center, radius, length, material="white", collision=True) -> Shape:
    """A capsule along the link's y axis (``length`` of its straight part)."""
    return Shape("capsule", (radius, length), tuple(center), _Y, material, collision)


def capsule_x(center, radius, length, material="white", collision=True) -> Shape:
    return Shape("capsule", (radius, length), tuple(center), _X, material, collision)


def capsule_z(center, radius, length, material="white", collision=True) -> Shape:
    return Shape("capsule", (radius, length), tuple(center), (0.0, 0.0, 0.0), material, collision)


def cylinder_y(center, radius, length, material="dark", collision=False) -> Shape:
    return Shape("cylinder", (radius, length), tuple(center), _Y, material, collision)


def cylinder_z(center, radius, length, material="dark", collision=False) -> Shape:
    return Shape("cylinder", (radius, length), tuple(center), (0.0, 0.0, 0.0), material, collision)


@dataclass(frozen=True)
class RevoluteJoint:
    """A revolute joint of the tree (same fields as a URDF ``<joint type="revolute">``)."""

    name: str
    parent: str
    child: str
    xyz: tuple[float, float, float]
    rpy: tuple[float, float, float]
    axis: tuple[float, float, float]
    lower: float
    upper: float
    effort: float = 3.0
    velocity: float = 7.0


def _num(x: float) -> str:
    text = repr(float(x))
    return "0" if text in ("0.0", "-0.0") else text


def _fmt(values: Iterable[float]) -> str:
    return " ".join(_num(v) for v in values)


def _link_xml(name: str, shapes: Sequence[Shape], density: float) -> list[str]:
    out = [f"  <link name={quoteattr(name)}>"]
    main = max(shapes, key=lambda s: s.volume()) if shapes else None
    if main is not None:
        mass = max(0.005, round(density * sum(s.volume() for s in shapes), 4))
        ixx, iyy, izz = (max(v, 1e-7) for v in main.inertia(mass))
        out += [
            "    <inertial>",
            f'      <origin xyz="{_fmt(main.xyz)}" rpy="{_fmt(main.rpy)}"/>',
            f'      <mass value="{_num(mass)}"/>',
            f'      <inertia ixx="{ixx:.3e}" ixy="0" ixz="0" iyy="{iyy:.3e}" iyz="0" izz="{izz:.3e}"/>',
            "    </inertial>",
        ]
    else:
        out += ["    <inertial>", '      <mass value="0.005"/>',
                '      <inertia ixx="1e-7" ixy="0" ixz="0" iyy="1e-7" iyz="0" izz="1e-7"/>', "    </inertial>"]
    for s in shapes:
        out += [
            "    <visual>",
            f'      <origin xyz="{_fmt(s.xyz)}" rpy="{_fmt(s.rpy)}"/>',
            f"      <geometry>{s.geometry_xml()}</geometry>",
            f'      <material name="{s.material}"/>',
            "    </visual>",
        ]
    for s in shapes:
        if s.collision:
            out += [
                "    <collision>",
                f'      <origin xyz="{_fmt(s.xyz)}" rpy="{_fmt(s.rpy)}"/>',
                f"      <geometry>{s.geometry_xml()}</geometry>",
                "    </collision>",
            ]
    out.append("  </link>")
    return out


def urdf_text(robot_name: str, root: str, joints: Sequence[RevoluteJoint], geometry: Mapping[str, Sequence[Shape]],
              comment: str = "", density: float = 400.0) -> str:
    """URDF XML for the tree ``joints`` (rooted at ``root``) with the shapes ``geometry[link]``.

    :param comment: text put in an XML comment at the top (provenance, licence).
    :param density: kg/m^3 used to estimate masses from the shapes.
    """
    links = [root] + [j.child for j in joints]
    known = set(links)
    for j in joints:
        if j.parent not in known:
            raise ValueError(f"joint {j.name!r}: unknown parent link {j.parent!r}")
    lines = ['<?xml version="1.0" encoding="utf-8"?>']
    if comment:
        lines.append("<!--\n" + comment.replace("--", "- -").rstrip() + "\n-->")
    lines.append(f"<robot name={quoteattr(robot_name)}>")
    for mat, rgba in MATERIALS.items():
        lines.append(f'  <material name="{mat}"><color rgba="{_fmt(rgba)}"/></material>')
    for link in links:
        lines += _link_xml(link, list(geometry.get(link, ())), density)
    for j in joints:
        lines += [
            f'  <joint name={quoteattr(j.name)} type="revolute">',
            f'    <origin xyz="{_fmt(j.xyz)}" rpy="{_fmt(j.rpy)}"/>',
            f"    <parent link={quoteattr(j.parent)}/>",
            f"    <child link={quoteattr(j.child)}/>",
            f'    <axis xyz="{_fmt(j.axis)}"/>',
            f'    <limit lower="{_num(j.lower)}" upper="{_num(j.upper)}" effort="{_num(j.effort)}" '
            f'velocity="{_num(j.velocity)}"/>',
            "  </joint>",
        ]
    lines.append("</robot>")
    return "\n".join(lines) + "\n"
