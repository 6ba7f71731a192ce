"""The contract every registered sensor honours, as a base test class a sensor plugin subclasses::

    from rehabgp.testing import SensorPluginContract

    class TestMySensor(SensorPluginContract):
        sensor_name = "my_sensor"
        sample = Path("tests/data/my_sensor_sample.json")   # optional: a real file of the sensor

Without a sample, a smooth synthetic skeleton in the sensor's joint table stands in. The class
itself is not collected (its name does not start with ``Test``).
"""
from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from rehabgp.data.recording import Recording
from rehabgp.spaces.registry import check_sensor, load_sensor, registered_sensors
from rehabgp.spaces.sensor import SensorSpace, SensorSpec
from rehabgp.testing.space_contract import ObservationSpaceContract

__all__ = ["SensorPluginContract", "REQUIRED_ROLES"]

#: the joint roles a robot's retargeting needs of every sensor
REQUIRED_ROLES = frozenset({"root", "spine_top", "shoulder_left", "elbow_left", "wrist_left", "shoulder_right",
                            "elbow_right", "wrist_right"})


def _rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k


class SensorPluginContract(ObservationSpaceContract):
    """Tests shared by every :class:`~rehabgp.spaces.sensor.SensorSpec` (and its space)."""

    #: the registered sensor's name
    sensor_name: str = ""
    #: a recording file of the sensor (``None`` or absent: a synthetic skeleton)
    sample: Path | None = None

    def spec(self) -> SensorSpec:
        return load_sensor(self.sensor_name)

    def make_space(self) -> SensorSpace:
        return SensorSpace(self.sensor_name)

    def have_sample(self) -> bool:
        return self.sample is not None and Path(self.sample).is_file()

    def make_recording(self) -> Recording:
        if self.have_sample():
            from rehabgp.data.loaders import load_recording

            return load_recording(self.sample)
        joints = list(self.spec().joints)
        rng = np.random.default_rng(1)
        base = rng.uniform(-0.5, 0.5, size=(1, len(joints), 3))
        t = np.arange(60)[:, None, None] / 30.0
        frames = base + 0.05 * np.sin(2 * np.pi * t + rng.uniform(0, 6, size=(1, len(joints), 3)))
        return Recording(frames, 30.0, joints)

    # ------------------------------------------------------------------ the spec
    def test_registered_and_checked(self):
        assert self.sensor_name in registered_sensors()
        spec = self.spec()
        check_sensor(spec)
        assert spec.name == self.sensor_name
        # the same sensor under its versioned name (a factory may build a new, equal-in-content spec each call)
        again = load_sensor(f"{spec.name}-v{spec.version}")
        assert (again.name, again.version, again.joints, again.joint_roles) == \
            (spec.name, spec.version, spec.joints, spec.joint_roles)

    def test_roles_and_parts(self):
        spec, space = self.spec(), self.make_space()
        assert REQUIRED_ROLES <= set(spec.joint_roles), sorted(REQUIRED_ROLES - set(spec.joint_roles))
        assert {"left_arm", "right_arm", "spine"} <= set(space.joint_parts)
        assert space.root not in space.feature_joints and np.isclose(np.linalg.norm(space.up), 1.0)

    def test_decode_gives_a_recording_that_encodes_back(self):
        if tuple(self.make_space().up) != (0.0, 1.0, 0.0):
            pytest.skip("decode writes the body frame's axes as the sensor's: a round trip only for a y-up sensor")
        super().test_decode_gives_a_recording_that_encodes_back()

    # ------------------------------------------------------------------ the body frame
    @pytest.mark.parametrize("angle, scale", [(0.7, 1.0), (-2.3, 1.8)])
    def test_invariant_to_rotation_about_the_vertical_and_to_scale(self, angle, scale):
        space, rec = self.make_space(), self.make_recording()
        features = space.encode(rec)
        moved = replace(rec, frames=scale * np.einsum("ij,tkj->tki", _rotation(space.up, angle), rec.frames)
                        + np.array([0.3, -0.2, 1.1]), metadata=dict(rec.metadata))
        np.testing.assert_allclose(space.encode(moved), features, atol=1e-9)

    def test_a_tilt_is_not_an_invariance(self):
        space, rec = self.make_space(), self.make_recording()
        horizontal = np.cross(space.up, [1.0, 0.0, 0.0] if abs(space.up[0]) < 0.9 else [0.0, 1.0, 0.0])
        tilted = replace(rec, frames=np.einsum("ij,tkj->tki", _rotation(horizontal, 0.5), rec.frames),
                         metadata=dict(rec.metadata))
        assert not np.allclose(space.encode(tilted), space.encode(rec), atol=1e-3)

    def test_derived_joints_are_midpoints(self):
        space, rec = self.make_space(), self.make_recording()
        derived = space.with_derived(rec)
        for name, (a, b) in space.midpoints.items():
            np.testing.assert_allclose(derived.frames[:, derived.index(name)],
                                       (rec.frames[:, rec.index(a)] + rec.frames[:, rec.index(b)]) / 2)
        np.testing.assert_array_equal(space.encode(derived), space.encode(rec))

    # ------------------------------------------------------------------ files and streaming
    def test_sample_is_detected_loaded_and_upright(self):
        if not self.have_sample():
            pytest.skip(f"no sample file of {self.sensor_name!r} ({self.sample})")
        from rehabgp.data.loaders import detect_modality

        spec, space = self.spec(), self.make_space()
        assert detect_modality(self.sample) in {f.name for f in spec.formats}
        rec = self.make_recording()
        assert set(spec.joints) <= set(rec.names)
        roles = space.role_positions(rec, {"root": spec.joint_roles["root"], "left": spec.joint_roles["shoulder_left"],
                                           "top": spec.joint_roles["spine_top"]})
        assert np.median(roles["top"][:, 1]) > 0.5        # the trunk points up
        assert np.median(roles["left"][:, 0]) > 0.05      # the subject's left is +lateral

    def test_arm_roles_are_on_their_own_side(self):
        """On a real recording each arm's roles name that arm: the elbows lie on their own side of the body, and
        an arm's elbow is nearer its own shoulder, its wrist nearer its own elbow, than the other arm's."""
        if not self.have_sample():
            pytest.skip(f"no sample file of {self.sensor_name!r} ({self.sample}): roles need a real pose")
        space, roles = self.make_space(), self.spec().joint_roles
        rec = self.make_recording()
        pos = space.role_positions(rec, {r: roles[r] for r in REQUIRED_ROLES})
        for joint in ("shoulder", "elbow"):
            assert np.median(pos[f"{joint}_left"][:, 0] - pos[f"{joint}_right"][:, 0]) > 0, joint
        for side, other in (("left", "right"), ("right", "left")):
            for parent, child in (("shoulder", "elbow"), ("elbow", "wrist")):
                own = np.linalg.norm(pos[f"{child}_{side}"] - pos[f"{parent}_{side}"], axis=1)
                cross = np.linalg.norm(pos[f"{child}_{other}"] - pos[f"{parent}_{side}"], axis=1)
                assert np.mean(own < cross) > 0.5, (parent, child, side)

    def test_parse_line_reads_a_line_as_the_loader_reads_it(self):
        """The one-frame-a-line parser (what ``rehabgp-predict`` streams) gives the loader's positions."""
        fmt = next((f for f in self.spec().formats if f.parse_line is not None), None)
        if fmt is None or not self.have_sample() or not fmt.text_widths:
            pytest.skip(f"{self.sensor_name!r}: no text sample of a format of one frame a line")
        rec = self.make_recording().select(list(self.spec().joints))
        lines = [line for line in Path(self.sample).read_text(encoding="utf-8").splitlines() if line.strip()]
        compared = 0
        for row, source in enumerate(rec.source_frames()[:50]):
            parsed = np.asarray(fmt.parse_line(lines[source], str(self.sample), source + 1), dtype=np.float64)
            assert parsed.shape == (len(self.spec().joints), 3)
            if np.isfinite(parsed).all() and not (parsed == 0.0).all(axis=1).any():  # the loader repairs the rest
                np.testing.assert_allclose(parsed, rec.frames[row], rtol=0, atol=1e-9, err_msg=f"line {source + 1}")
                compared += 1
        assert compared > 0

    def test_streaming_encodes_as_the_batch_path(self):
        """Frame by frame at a fixed scale, the streaming encoder gives the batch encoding."""
        from rehabgp.models.fastpredict import FrameEncoder

        space = self.make_space()
        rec = self.make_recording().select(list(self.spec().joints))
        tracked = np.isfinite(rec.frames).all(axis=(1, 2)) & ~(rec.frames == 0.0).all(axis=2).any(axis=1)
        rec = replace(rec, frames=rec.frames[tracked], orientations=None, metadata=dict(rec.metadata))
        encoder = FrameEncoder(space)
        assert encoder.joints == list(self.spec().joints)
        streamed = np.stack([encoder.encode(encoder.with_derived(P), 0.3) for P in rec.frames])
        np.testing.assert_allclose(streamed, space.encode(rec, scale=0.3), rtol=0, atol=1e-12)
