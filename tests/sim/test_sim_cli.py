"""``rehabgp-replay``: the Hydra command on Poppy programs, predicted trajectories and skeletons."""
from __future__ import annotations

import json
import shutil
import subprocess

import numpy as np
import pytest

from rehabgp.errors import ConfigError, DataError


def _cfg(tmp_path, *overrides):
    from hydra import compose, initialize_config_module

    with initialize_config_module(config_module="rehabgp_conf", version_base="1.3"):
        return compose("replay", overrides=[f"paths.output_dir={tmp_path / 'out'}", f"paths.launch_dir={tmp_path}",
                                            "tracking.enabled=false", "progress=false", *overrides])


def test_config_defaults(tmp_path):
    cfg = _cfg(tmp_path, "input=x.json")
    assert cfg.robot.name == "poppy_humanoid" and cfg.robot.urdf is None and cfg.robot.head is False
    assert cfg.width == 320 and cfg.height == 240 and cfg.gui is False
    assert cfg.tracking.experiment == "rehabgp" and str(cfg.output_dir) == str(tmp_path / "out")


def test_replay_a_mov_program(keraal, tmp_path):
    from rehabgp.cli.replay import run

    cfg = _cfg(tmp_path, f"input={keraal / 'poppyMovements' / 'mov' / 'ecarteBras.json'}", "fps=10")
    metrics = run(cfg)
    out = tmp_path / "out"
    report = json.loads((out / "ecarteBras_report.json").read_text())
    assert (out / "ecarteBras.gif").is_file()
    assert report["frames"] == 15 and metrics["replay.frames"] == 15
    # the KERAAL program itself pushes r_elbow_y a little past its +1 degree limit
    assert report["motors_out_of_limits"] == ["r_elbow_y"]
    assert all(v["motor"] == "r_elbow_y" and v["limit"] == 1.0 for v in report["limit_violations"])
    with pytest.raises(Exception, match="exists"):
        run(cfg)
    run(_cfg(tmp_path, f"input={keraal / 'poppyMovements' / 'mov' / 'ecarteBras.json'}", "fps=10",
             "overwrite=true"))


def test_replay_a_predicted_trajectory_npz_and_csv(tmp_path):
    from rehabgp.cli.replay import run

    motors = ["l_shoulder_y", "l_elbow_y"]
    angles = np.stack([np.linspace(0, -90, 12), np.linspace(0, -60, 12)], axis=1)
    np.savez(tmp_path / "pred.npz", angles=angles, motor_names=np.array(motors), fps=12.0)
    run(_cfg(tmp_path, "input=pred.npz", "fps=5", "mp4=false"))
    rep = json.loads((tmp_path / "out" / "pred_report.json").read_text())
    assert rep["frames"] == 12 and rep["fps"] == 12.0 and rep["motor_names"] == motors
    rows = "\n".join(f"{i / 10:.1f},{a:.3f},{b:.3f}" for i, (a, b) in enumerate(angles))
    (tmp_path / "pred.csv").write_text("time," + ",".join(motors) + "\n" + rows + "\n")
    run(_cfg(tmp_path, "input=pred.csv", "fps=5", "name=pred_csv"))
    rep = json.loads((tmp_path / "out" / "pred_csv_report.json").read_text())
    assert rep["frames"] == 12 and rep["fps"] == pytest.approx(10.0)


def test_replay_a_skeleton_retargets_it_and_shows_it_beside(keraal, tmp_path):
    from PIL import Image

    from rehabgp.cli.replay import run

    src = keraal / "group3" / "kinect" / "G3-Kinect-CTK-P1T1-Unknown-C-0.txt"
    run(_cfg(tmp_path, f"input={src}", "fps=4", "frames=true"))
    out = tmp_path / "out"
    with Image.open(out / f"{src.stem}.gif") as gif:
        assert gif.size == (640, 240)
    assert sorted((out / f"{src.stem}_frames").glob("frame_*.png"))
    rep = json.loads((out / f"{src.stem}_report.json").read_text())
    assert rep["render"]["skeleton"] == "side" and rep["limit_violation_count"] == 0


def test_errors(tmp_path):
    from rehabgp.cli.replay import run

    with pytest.raises(ConfigError, match="input"):
        run(_cfg(tmp_path))
    with pytest.raises(DataError, match="no such file"):
        run(_cfg(tmp_path, "input=missing.json"))
    from rehabgp.errors import PluginError

    (tmp_path / "x.json").write_text("{}")  # an input that exists: the robot is the error
    with pytest.raises(PluginError, match="not a file"):
        run(_cfg(tmp_path, "input=x.json", "robot.urdf=nowhere.urdf"))
    with pytest.raises(ConfigError, match="skeleton_mode=top: expected one of side, overlay"):
        run(_cfg(tmp_path, "input=x.json", "skeleton_mode=top"))
    assert not (tmp_path / "out").exists()  # refused before the output folder is made


def test_a_failed_replay_leaves_no_empty_output_folder(tmp_path):
    from rehabgp.cli.replay import run

    np.savez(tmp_path / "angles.npz", angles=np.zeros((5, 1)), motors=np.array(["no_such_motor"]))
    with pytest.raises(DataError):
        run(_cfg(tmp_path, "input=angles.npz"))
    assert not (tmp_path / "out").exists()


@pytest.mark.skipif(shutil.which("rehabgp-replay") is None, reason="console script not installed")
def test_console_script(keraal, tmp_path):
    src = keraal / "poppyMovements" / "mov" / "cacheTeteOuvreB.json"
    ok = subprocess.run(["rehabgp-replay", f"input={src}", f"output_dir={tmp_path / 'o'}", "tracking.enabled=false",
                         "fps=5", "collisions=false"], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert ok.returncode == 0, ok.stderr
    assert (tmp_path / "o" / "cacheTeteOuvreB.gif").is_file()
    assert "joint limits: " in ok.stderr and "rated" in ok.stderr  # the one-line summary


@pytest.mark.parametrize("sample", ["group3/blazepose/G3-BP-CTK-P1T1-Unknown-C-0.json",
                                    "group3/vicon/G3-Vicon-CTK-P1T1-Unknown-C-0.txt"])
def test_a_skeleton_of_any_registered_sensor_is_retargeted_for_replay(keraal, sample):
    """The retargeting reads the joints through the space of the sensor whose format read the file (it was
    handed the file without its space, so only Kinect skeletons replayed)."""
    from rehabgp.data.loaders import load_recording
    from rehabgp.robots import load_robot
    from rehabgp.sim.inputs import to_robot_recording
    from rehabgp.spaces.registry import space_of_recording

    rec = load_recording(keraal / sample)
    assert space_of_recording(rec) is not None
    robot, skeleton = to_robot_recording(rec, load_robot("poppy_humanoid"))
    assert robot.kind == "robot" and robot.n_frames == rec.n_frames and skeleton is rec
    assert np.isfinite(robot.frames).all()
