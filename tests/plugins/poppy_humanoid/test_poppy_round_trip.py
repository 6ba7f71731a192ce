"""The retargeting round trip (rehabgp.testing's contract) on Poppy: its own motions and every KERAAL program."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from rehabgp.testing import RetargetingRoundTripContract
from rehabgp_plugins.poppy_humanoid.kinematics import pose_skeleton

#: the read-only reference data (``<project>/../shared/data/keraal``), never copied into the project
KERAAL = Path(__file__).resolve().parents[3] / ".." / "shared" / "data" / "keraal"

#: arms held sideways while the motion turns shoulder_y and arm_z together: about the same axis there,
#: so only their difference shows in any skeleton (the pose is checked, and the other motors)
SIDEWAYS_TWIST = ("ecarteBras", "ecarteBrasRev", "synthetic RTK")


def _programs(kind: str) -> dict[str, np.ndarray]:
    if not KERAAL.is_dir():
        pytest.skip(f"KERAAL samples not found at {KERAAL.resolve()} (shared, read-only data)")
    import logging

    from rehabgp_plugins.poppy_humanoid.program import load_exo, load_mov
    from rehabgp_plugins.poppy_humanoid import UPPER_BODY_MOTORS

    logging.getLogger("rehabgp_plugins.poppy_humanoid.program").setLevel(logging.ERROR)
    out = {}
    for path in sorted((KERAAL / "poppyMovements" / kind).glob("*.json")):
        rec = load_mov(path, motors=UPPER_BODY_MOTORS) if kind == "mov" else load_exo(path, motors=UPPER_BODY_MOTORS)
        out[path.stem] = rec.frames
    return out


def _synthetic() -> dict[str, np.ndarray]:
    from rehabgp.data.synthetic import exercise_angles, robot_angles

    return {f"synthetic {ex}": robot_angles(exercise_angles(ex, np.linspace(0, 1, 90))) for ex in ("CTK", "ELK", "RTK")}


class _Poppy(RetargetingRoundTripContract):
    robot_name = "poppy_humanoid"

    def pose_skeleton(self, spec, angles):
        return pose_skeleton(angles, spec.motor_names)


class TestPoppyOwnMotions(_Poppy):
    """The contract's smooth motions and the synthetic dataset's robot demonstrations."""

    def motions(self, spec):
        out = super().motions(spec)
        out.update({k: v for k, v in _synthetic().items() if k not in SIDEWAYS_TWIST})
        return out


class TestPoppyKeraalExoPrograms(_Poppy):
    def motions(self, spec):
        return _programs("exo")


class TestPoppyKeraalMovPrograms(_Poppy):
    def motions(self, spec):
        return {k: v for k, v in _programs("mov").items() if k not in SIDEWAYS_TWIST}


class _SidewaysTwist(_Poppy):
    undetermined_motors = ("l_shoulder_y", "l_arm_z", "r_shoulder_y", "r_arm_z")

    def test_only_the_undetermined_sum_differs(self, spec, trips):
        """shoulder_y - arm_z (left) and shoulder_y + arm_z (right) come back; their split is the motion's."""
        M = list(spec.motor_names)
        for truth, back in trips.values():
            for s, sign in (("l", -1.0), ("r", 1.0)):
                diff = lambda A: A[:, M.index(f"{s}_shoulder_y")] + sign * A[:, M.index(f"{s}_arm_z")]  # noqa: E731
                assert np.sqrt(np.mean((diff(back) - diff(truth)) ** 2)) < 3.0


class TestPoppySyntheticSidewaysTwist(_SidewaysTwist):
    def motions(self, spec):
        return {k: v for k, v in _synthetic().items() if k in SIDEWAYS_TWIST}


class TestPoppyKeraalSidewaysTwist(_SidewaysTwist):
    def motions(self, spec):
        return {k: v for k, v in _programs("mov").items() if k in SIDEWAYS_TWIST}
