"""The project's Poppy URDF: the official kinematics (FK within 2 mm), simple shapes, shipped up to date."""
from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pytest

from rehabgp.errors import PluginError
from rehabgp_plugins.poppy_humanoid.kinematics import JOINTS, ROOT_LINK, forward_kinematics
from rehabgp_plugins.poppy_humanoid.urdf import generate_urdf, shipped_urdf_path

N_CONFIGS = 300


def _joints_xml(path):
    root = ET.parse(path).getroot()
    out = {}
    for j in root.findall("joint"):
        o = j.find("origin")
        lim = j.find("limit")
        out[j.get("name")] = {
            "type": j.get("type"), "parent": j.find("parent").get("link"), "child": j.find("child").get("link"),
            "xyz": [float(v) for v in (o.get("xyz") if o is not None else "0 0 0").split()],
            "rpy": [float(v) for v in (o.get("rpy") if o is not None else "0 0 0").split()],
            "axis": [float(v) for v in j.find("axis").get("xyz").split()],
            "limit": (float(lim.get("lower")), float(lim.get("upper"))),
        }
    return root, out


def test_shipped_urdf_is_the_generated_one():
    assert shipped_urdf_path().read_text(encoding="utf-8") == generate_urdf()


def test_geometry_is_simple_shapes_only():
    root = ET.fromstring(generate_urdf())
    kinds = {g[0].tag for g in root.iter("geometry")}
    assert kinds <= {"box", "cylinder", "capsule", "sphere"}
    assert not list(root.iter("mesh"))


def test_same_tree_axes_origins_and_limits_as_the_official(official_urdf):
    _, ours = _joints_xml(shipped_urdf_path())
    official_root, theirs = _joints_xml(official_urdf)
    assert set(ours) == set(theirs)
    assert official_root.find("link").get("name") == ROOT_LINK == ET.parse(shipped_urdf_path()).getroot().find(
        "link").get("name")
    for name, o in theirs.items():
        m = ours[name]
        assert (m["type"], m["parent"], m["child"]) == (o["type"], o["parent"], o["child"]), name
        np.testing.assert_allclose(m["xyz"], o["xyz"], atol=1e-12, err_msg=name)
        np.testing.assert_allclose(m["rpy"], o["rpy"], atol=1e-12, err_msg=name)
        np.testing.assert_allclose(m["axis"], o["axis"], atol=0, err_msg=name)
        np.testing.assert_allclose(m["limit"], o["limit"], atol=1e-12, err_msg=name)


def _link_frames(pb, cid, body):
    out = {}
    for i in range(pb.getNumJoints(body, physicsClientId=cid)):
        link = pb.getJointInfo(body, i, physicsClientId=cid)[12].decode()
        out[link] = np.array(pb.getLinkState(body, i, computeForwardKinematics=True, physicsClientId=cid)[4])
    return out


def test_forward_kinematics_matches_the_official_within_2mm(official_urdf):
    """A few hundred random configurations within limits: every link frame within 2 mm (PyBullet, fixed base)."""
    import pybullet as pb

    cid = pb.connect(pb.DIRECT)
    try:
        ours = pb.loadURDF(str(shipped_urdf_path()), basePosition=(0, 0, 0), useFixedBase=True, physicsClientId=cid)
        theirs = pb.loadURDF(str(official_urdf), basePosition=(0, 0, 0), useFixedBase=True, physicsClientId=cid)
        idx = [{pb.getJointInfo(b, i, physicsClientId=cid)[1].decode(): i
                for i in range(pb.getNumJoints(b, physicsClientId=cid))} for b in (ours, theirs)]
        assert set(idx[0]) == set(idx[1]) == {j.name for j in JOINTS}
        rng = np.random.default_rng(2024)
        worst, worst_numpy = 0.0, 0.0
        for _ in range(N_CONFIGS):
            q = {j.name: rng.uniform(j.lower, j.upper) for j in JOINTS}
            for body, index in zip((ours, theirs), idx):
                for name, value in q.items():
                    pb.resetJointState(body, index[name], value, physicsClientId=cid)
            a, b = _link_frames(pb, cid, ours), _link_frames(pb, cid, theirs)
            assert set(a) == set(b)
            worst = max(worst, max(np.linalg.norm(a[k] - b[k]) for k in a))
            mine = forward_kinematics(q)
            worst_numpy = max(worst_numpy, max(np.linalg.norm(mine[k][1][0] - b[k]) for k in b))
    finally:
        pb.disconnect(cid)
    assert worst < 0.002, f"link frames differ by {worst * 1000:.3f} mm"
    assert worst_numpy < 0.002, f"numpy FK differs by {worst_numpy * 1000:.3f} mm"
    print(f"max link-frame error over {N_CONFIGS} configurations: {worst * 1000:.6f} mm "
          f"(numpy FK: {worst_numpy * 1000:.6f} mm)")


def test_official_urdf_can_be_chosen(official_urdf, tmp_path):
    from rehabgp.robots import load_robot
    from rehabgp.sim.replay import replay_to_gif

    spec = load_robot("poppy_humanoid", urdf=str(official_urdf))
    assert spec.urdf_path == official_urdf
    angles = np.zeros((3, 13))
    angles[:, spec.motor_names.index("l_shoulder_x")] = [0, 45, 90]
    report = replay_to_gif(angles, spec.motor_names, spec, tmp_path / "official.gif", render_fps=10, fps=10,
                           check_collisions=False)
    assert report["urdf"] == str(official_urdf) and (tmp_path / "official.gif").is_file()


def test_missing_urdf_is_a_plugin_error(tmp_path):
    from rehabgp.robots import load_robot

    with pytest.raises(PluginError, match="not a file"):
        load_robot("poppy_humanoid", urdf=str(tmp_path / "nope.urdf"))
