"""Every registered sensor honours the sensor contract (rehabgp.testing.SensorPluginContract), on its
KERAAL sample where the shared data has one, and on a synthetic skeleton."""
from __future__ import annotations

from pathlib import Path

import pytest

from rehabgp.errors import PluginError
from rehabgp.spaces import SensorSpace, check_sensor, load_sensor, registered_sensors
from rehabgp.testing import SensorPluginContract

KERAAL = Path(__file__).resolve().parents[3] / ".." / "shared" / "data" / "keraal" / "group3"
SAMPLES = {"kinect_v2": KERAAL / "kinect" / "G3-Kinect-CTK-P1T1-Unknown-C-0.txt",
           "vicon": KERAAL / "vicon" / "G3-Vicon-CTK-P1T1-Unknown-E1B1-0.txt",
           "blazepose": KERAAL / "blazepose" / "G3-BP-RTK-P1T1-Unknown-C-0.json",
           "openpose": KERAAL / "openpose" / "G3-OP-RTK-P1T1-Unknown-C-0.json"}


def test_the_project_sensors_are_registered():
    assert {"kinect_v2", "vicon", "blazepose", "openpose"} <= set(registered_sensors())


@pytest.mark.parametrize("name", registered_sensors())
def test_every_registered_sensor_passes_the_checker(name):
    spec = load_sensor(name)
    check_sensor(spec)
    assert SensorSpace(name).dim == 3 * len(spec.feature_joints)


def test_the_checker_says_what_is_wrong():
    from dataclasses import replace

    spec = load_sensor("vicon")
    with pytest.raises(PluginError, match="'vicon'.*does not have: \\['Pelvis'\\].*no file format"):
        check_sensor(replace(spec, root="Pelvis", formats=()))
    with pytest.raises(PluginError, match="body parts \\['spine'\\] are missing"):
        check_sensor(replace(spec, body_parts={k: v for k, v in spec.body_parts.items() if k != "spine"}))


def _contract(name: str, sample: Path | None) -> type:
    return type(f"TestSensor_{name}{'_synthetic' if sample is None else ''}", (SensorPluginContract,),
                {"sensor_name": name, "sample": sample})


for _name in registered_sensors():
    for _sample in (SAMPLES.get(_name), None):
        if _sample is not None or _name in SAMPLES:
            globals()[_contract(_name, _sample).__name__] = _contract(_name, _sample)


@pytest.mark.parametrize("name", ["kinect_v2", "vicon"])
def test_a_line_format_parses_each_line_as_the_loader_reads_it(name):
    import numpy as np

    from rehabgp.data.loaders import line_format

    if not SAMPLES[name].is_file():
        pytest.skip(f"KERAAL sample {SAMPLES[name]} absent (shared, read-only data)")
    fmt = line_format(SensorSpace(name))
    assert fmt.fps and fmt.name == {"kinect_v2": "kinect", "vicon": "vicon"}[name]
    rec = fmt.load(SAMPLES[name], repair=False)
    lines = [line for line in SAMPLES[name].read_text().splitlines() if line.strip()]
    parsed = np.stack([fmt.parse_line(line, SAMPLES[name], k + 1) for k, line in enumerate(lines)])
    tracked = ~(parsed == 0.0).all(axis=2).any(axis=1)
    np.testing.assert_array_equal(parsed[tracked], rec.frames[tracked])


def test_a_sensor_without_a_line_format_is_refused_for_streaming():
    from rehabgp.data.loaders import line_format
    from rehabgp.errors import DataError

    with pytest.raises(DataError, match="'blazepose' writes no format of one frame a line.*BlazePose JSON"):
        line_format(SensorSpace("blazepose"))


def _broken_contract(spec) -> SensorPluginContract:
    """The contract over ``spec`` (a registered sensor's, altered) with the Kinect sample."""
    contract = SensorPluginContract()
    contract.sensor_name, contract.sample = spec.name, SAMPLES["kinect_v2"]
    contract.spec = lambda: spec
    contract.make_space = lambda: SensorSpace(spec)
    return contract


def test_the_contract_fails_swapped_arm_roles_and_a_parse_line_that_disagrees_with_the_loader():
    from dataclasses import replace

    import numpy as np

    if not SAMPLES["kinect_v2"].is_file():
        pytest.skip(f"KERAAL sample {SAMPLES['kinect_v2']} absent (shared, read-only data)")
    spec = load_sensor("kinect_v2")
    good = _broken_contract(spec)
    good.test_arm_roles_are_on_their_own_side()
    good.test_parse_line_reads_a_line_as_the_loader_reads_it()
    roles = dict(spec.joint_roles)
    roles["elbow_left"], roles["elbow_right"] = roles["elbow_right"], roles["elbow_left"]
    with pytest.raises(AssertionError):
        _broken_contract(replace(spec, joint_roles=roles)).test_arm_roles_are_on_their_own_side()
    fmt = next(f for f in spec.formats if f.parse_line is not None)
    left, right = spec.joints.index("ElbowLeft"), spec.joints.index("ElbowRight")

    def swapped(line, source, lineno):
        P = np.array(fmt.parse_line(line, source, lineno))
        P[[left, right]] = P[[right, left]]
        return P

    wrong = replace(spec, formats=tuple(replace(f, parse_line=swapped) if f is fmt else f for f in spec.formats))
    with pytest.raises(AssertionError):
        _broken_contract(wrong).test_parse_line_reads_a_line_as_the_loader_reads_it()
