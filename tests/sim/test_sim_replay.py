"""Replaying trajectories in PyBullet: speed on a real program, frames that show the robot, limits, skeletons."""
from __future__ import annotations

import json
import time

import numpy as np
import pytest

from rehabgp.data.recording import Recording
from rehabgp.errors import ConfigError, DataError
from rehabgp.robots import load_robot
from rehabgp.sim.camera import Camera
from rehabgp.sim.replay import replay, replay_to_gif
from rehabgp.sim.world import SimWorld, choose_renderer


@pytest.fixture(scope="module")
def poppy():
    return load_robot("poppy_humanoid", head=True)


@pytest.fixture(scope="module")
def cache_tete(keraal, poppy, tmp_path_factory):
    """The 143-keyframe KERAAL cacheTeteKine exo, replayed as rehabgp-replay does (20 fps, GIF + report)."""
    from rehabgp_plugins.poppy_humanoid.program import load_exo

    out = tmp_path_factory.mktemp("ctk")
    rec = load_exo(keraal / "poppyMovements" / "exo" / "cacheTeteKine.json", fps=30, motors=poppy.motor_names)
    t0 = time.perf_counter()
    result = replay(rec, None, poppy, render_fps=20.0, gif_path=out / "ctk.gif", report_path=out / "ctk.json",
                    progress=False, keep_frames=True)
    return rec, result, time.perf_counter() - t0, out


def test_cache_tete_replays_in_under_a_minute(cache_tete):
    rec, result, seconds, out = cache_tete
    assert seconds < 60.0, f"replay took {seconds:.1f} s"
    rep = json.loads((out / "ctk.json").read_text())
    assert rep["frames"] == rec.n_frames and rep["duration_s"] == pytest.approx(rec.duration)
    assert rep["render"]["frames"] == len(result.frames) == int(rec.duration * 20) + 1
    assert rep["limit_violation_count"] == 0
    assert set(rep["motors"]) == set(rec.names)
    assert rep["max_speed"]["ratio"] < 1.0
    assert rep["self_collisions_checked"] and all(len(c["links"]) == 2 for c in rep["self_collisions"])
    assert (out / "ctk.gif").stat().st_size > 10_000
    print(f"cacheTeteKine: {rec.n_frames} frames, {len(result.frames)} rendered in {seconds:.1f} s")


def test_rendered_frames_show_the_robot(cache_tete, share):
    from PIL import Image

    _, result, _, out = cache_tete
    first = result.frames[0]
    assert first.shape == (240, 320, 3) and first.dtype == np.uint8
    assert 0.04 < share(first) < 0.9
    Image.fromarray(first).save(out / "frame0.png")
    # the robot moves: frames differ
    assert np.abs(result.frames[0].astype(int) - result.frames[len(result.frames) // 3].astype(int)).sum() > 0
    with Image.open(out / "ctk.gif") as gif:
        assert gif.info.get("loop") == 0
        total = 0
        for k in range(gif.n_frames):      # identical consecutive frames (pauses) are merged, durations summed
            gif.seek(k)
            total += gif.info["duration"]
    assert total == 50 * len(result.frames)


def test_camera_projects_where_the_robot_is_drawn(poppy):
    cam = Camera()
    with SimWorld(poppy.urdf_path) as world:
        world.set_joints({k: float(v[0]) for k, v in poppy.to_sim(np.zeros((1, 15)), poppy.motor_names).items()})
        img = world.render(cam)
        frames = world.link_frames()
    for link in ("chest", "head", "pelvis"):
        px, depth = cam.project(frames[link][0][None])
        x, y = int(round(px[0, 0])), int(round(px[0, 1]))
        assert depth[0] > 0 and 0 <= x < 320 and 0 <= y < 240
        patch = img[max(y - 3, 0):y + 4, max(x - 3, 0):x + 4].astype(float)
        assert np.abs(patch - img[0, 0]).sum(axis=2).max() > 60, link   # not background


def test_camera_framing():
    cam = Camera().framed(-0.42, 0.41)
    assert cam.distance == pytest.approx(1.5, abs=0.1) and cam.target[2] == pytest.approx(0.06, abs=0.02)
    fixed = Camera(distance=3.0, target=(0, 0, 1)).framed(0, 2)
    assert fixed.distance == 3.0 and fixed.target == (0, 0, 1)


def test_every_violation_of_an_out_of_range_move_is_reported(poppy, tmp_path):
    """A Move JSON with deliberately out-of-range angles: the report lists exactly those (frame, motor) pairs."""
    from rehabgp.data.move import load_move, save_move

    rng = np.random.default_rng(11)
    motors = poppy.motor_names
    low, high = poppy.limit_arrays()
    T = 40
    A = np.clip(rng.normal(0, 10, (T, len(motors))), low + 1, high - 1)
    expected = set()
    for _ in range(25):
        t, j = int(rng.integers(T)), int(rng.integers(len(motors)))
        A[t, j] = high[j] + rng.uniform(1, 60) if rng.random() < 0.5 else low[j] - rng.uniform(1, 60)
        expected.add((t, motors[j]))
    path = tmp_path / "out_of_range.json"
    save_move(A, motors, path, fps=20.0)
    rec = load_move(path)
    report = replay_to_gif(rec, None, poppy, tmp_path / "oor.gif", render_fps=5.0)
    got = {(v["frame"], v["motor"]) for v in report["limit_violations"]}
    assert got == expected
    for v in report["limit_violations"]:
        j = motors.index(v["motor"])
        assert v["value"] == pytest.approx(A[v["frame"], j], abs=1e-6)
        assert v["limit"] == (high[j] if v["side"] == "high" else low[j])
    assert report["limit_violation_count"] == len(expected)


def test_skeleton_beside_or_over_the_robot(poppy, share):
    from rehabgp.testing.robot_contract import synthetic_skeleton

    skel = synthetic_skeleton(20)
    spec = load_robot("poppy_humanoid")
    robot = Recording(spec.retarget(skel), skel.fps, spec.motor_names, kind="robot")
    side = replay(robot, None, spec, skeleton=skel, keep_frames=True, render_fps=10, progress=False,
                  check_collisions=False)
    assert side.frames[0].shape == (240, 640, 3) and side.report["render"]["skeleton"] == "side"
    right = side.frames[5][:, 320:]
    assert share(right) > 0.01                       # the skeleton is drawn in the second panel
    over = replay(robot, None, spec, skeleton=skel, skeleton_mode="overlay", keep_frames=True, render_fps=10,
                  progress=False, check_collisions=False)
    assert over.frames[0].shape == (240, 320, 3)
    plain = replay(robot, None, spec, keep_frames=True, render_fps=10, progress=False, check_collisions=False)
    assert np.abs(over.frames[5].astype(int) - plain.frames[5].astype(int)).sum() > 0
    with pytest.raises(DataError, match="skeleton_mode"):
        replay(robot, None, spec, skeleton=skel, skeleton_mode="beside")


def test_arrays_unknown_motors_and_bad_inputs(poppy, tmp_path):
    rep = replay_to_gif(np.zeros((3, 2)), ["l_elbow_y", "wings"], "poppy_humanoid", tmp_path / "a.gif", fps=10)
    assert rep["ignored_motors"] == ["wings"] and rep["motor_names"] == ["l_elbow_y"]
    with pytest.raises(DataError, match="motor_names"):
        replay(np.zeros((3, 2)), None, poppy)
    with pytest.raises(DataError, match="none of the motors"):
        replay(np.zeros((3, 1)), ["wings"], poppy)
    with pytest.raises(DataError, match="robot recording"):
        replay(Recording(np.zeros((2, 1, 3)), 30, ["j"], kind="skeleton"), None, poppy)
    with pytest.raises(DataError, match="NaN"):
        replay(np.full((2, 1), np.nan), ["abs_y"], poppy)
    with pytest.raises(ConfigError, match="needs a robot"):
        replay(np.zeros((3, 1)), ["abs_y"])
    # outputs are never overwritten unless asked
    from rehabgp.errors import OutputExistsError

    with pytest.raises(OutputExistsError):
        replay(np.zeros((3, 1)), ["abs_y"], poppy, gif_path=tmp_path / "a.gif")


def test_gui_needs_a_display(poppy, monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    with pytest.raises(DataError, match="display"):
        replay(np.zeros((2, 1)), ["abs_y"], poppy, gui=True)


def test_renderer_choice(monkeypatch):
    assert choose_renderer("tiny") == "tiny"
    with pytest.raises(DataError):
        choose_renderer("vulkan")
    monkeypatch.delenv("REHABGP_EGL", raising=False)
    import os

    if not os.path.exists("/dev/nvidia0"):
        assert choose_renderer("auto") == "tiny"


def test_mp4_where_an_encoder_exists(poppy, tmp_path):
    from rehabgp.sim.video import mp4_available

    res = replay(np.zeros((4, 1)), ["abs_y"], poppy, fps=10, render_fps=10, mp4_path=tmp_path / "a.mp4",
                 check_collisions=False)
    if mp4_available():
        import imageio.v2 as imageio

        assert res.mp4 is not None and (tmp_path / "a.mp4").stat().st_size > 0
        with imageio.get_reader(str(tmp_path / "a.mp4")) as reader:  # it decodes back to RGB frames
            frames = [frame for frame in reader]
        assert len(frames) >= 4 and frames[0].ndim == 3 and frames[0].shape[2] == 3
    else:
        assert res.mp4 is None and "imageio-ffmpeg" in res.report["mp4_skipped"]


def test_self_collision_is_reported(poppy):
    # upper arms pressed into the chest (shoulders adducted to their limit)
    motors = ["l_shoulder_x", "r_shoulder_x"]
    A = np.array([[0, 0], [-20, 20], [0, 0]], dtype=float)
    rep = replay(A, motors, poppy, fps=1.0, progress=False).report
    assert {c["frame"] for c in rep["self_collisions"]} == {1}
    assert {"chest|l_upper_arm", "chest|r_upper_arm", "abdomen|l_forearm"} <= set(rep["self_collision_pairs"])


def _as_blazepose(kinect: Recording) -> Recording:
    """The synthetic Kinect skeleton under BlazePose's joint names (each BlazePose joint at the nearest Kinect one;
    y flipped, as BlazePose's world landmarks point y down), read as a BlazePose file would be."""
    from rehabgp.spaces.registry import load_sensor

    spec = load_sensor("blazepose")
    near = {"Nose": "Head", "eye": "Head", "ear": "Head", "Mouth": "Head", "shoulder": "Shoulder", "elbow": "Elbow",
            "wrist": "Wrist", "pinky": "HandTip", "index": "HandTip", "thumb": "Thumb", "hip": "Hip", "knee": "Knee",
            "ankle": "Ankle", "heel": "Ankle", "foot_index": "Foot"}
    columns = []
    for name in spec.joints:
        side = "Left" if name.startswith("Left") else "Right" if name.startswith("Right") else ""
        key = next(k for k in sorted(near, key=len, reverse=True) if k in name)
        columns.append(kinect.names.index(near[key] + side if near[key] != "Head" else "Head"))
    frames = kinect.frames[:, columns] * np.array([1.0, -1.0, 1.0])
    return Recording(frames, kinect.fps, list(spec.joints), kind="skeleton",
                     metadata={"modality": spec.formats[0].name, "source": "synthetic-blazepose"})


def test_a_skeleton_of_another_sensor_is_drawn_through_its_own_space(poppy, share):
    from rehabgp.sim.overlay import SkeletonTrack
    from rehabgp.spaces.registry import space_of_recording
    from rehabgp.testing.robot_contract import synthetic_skeleton

    skel = _as_blazepose(synthetic_skeleton(20))
    spec = load_robot("poppy_humanoid")
    robot = Recording(np.zeros((20, len(spec.motor_names))), skel.fps, spec.motor_names, kind="robot")
    side = replay(robot, None, spec, skeleton=skel, keep_frames=True, render_fps=10, progress=False,
                  check_collisions=False)
    assert share(side.frames[5][:, 320:]) > 0.01
    track = SkeletonTrack(skel, space=space_of_recording(skel))
    drawn = {frozenset((track.names[a], track.names[b])) for a, b in track.bones}
    assert frozenset(("Left_shoulder", "Left_elbow")) in drawn and frozenset(("Mid_hip", "Mid_shoulder")) in drawn
