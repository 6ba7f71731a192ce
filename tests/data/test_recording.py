"""A recording keeps each frame's place in its file: where the loader drops an untracked gap, times stay on the
file's clock through cuts, and a resampled recording has a clock of its own."""
from __future__ import annotations

import numpy as np

from rehabgp.data.kinect import KINECT_V2_JOINTS, load_kinect, save_kinect
from rehabgp.data.recording import Recording


def _walking_skeleton(n_frames: int) -> Recording:
    rng = np.random.default_rng(0)
    base = rng.normal(scale=0.3, size=(len(KINECT_V2_JOINTS), 3)) + np.array([0.0, 1.0, 2.5])
    sway = 0.05 * np.sin(np.linspace(0, 6, n_frames))[:, None, None]
    return Recording(base[None] + sway, 30.0, list(KINECT_V2_JOINTS))


def test_dropped_frames_keep_the_files_clock(tmp_path):
    rec = _walking_skeleton(120)
    frames = rec.frames.copy()
    frames[40:70] = 0.0  # 30 untracked frames: longer than the loader fills, so dropped
    path = tmp_path / "gap.txt"
    save_kinect(Recording(frames, 30.0, rec.names), path)
    loaded = load_kinect(path)
    assert loaded.n_frames == 90 and loaded.source_n_frames == 120
    index = loaded.source_frames()
    np.testing.assert_array_equal(index, np.r_[0:40, 70:120])
    assert loaded.metadata["repair"]["dropped_frames"] == list(range(40, 70))
    cut = loaded.slice(30, 50)  # a cut keeps the file's frame numbers
    np.testing.assert_array_equal(cut.source_frames(), np.r_[30:40, 70:80])
    assert cut.source_n_frames == 120
    again = loaded.resample(fps=15.0)  # a new clock: its frames are no file's
    np.testing.assert_array_equal(again.source_frames(), np.arange(again.n_frames))
    assert again.source_n_frames == again.n_frames


def test_a_recording_without_dropped_frames_is_its_own_clock(tmp_path):
    rec = _walking_skeleton(50)
    path = tmp_path / "whole.txt"
    save_kinect(rec, path)
    loaded = load_kinect(path)
    np.testing.assert_array_equal(loaded.source_frames(), np.arange(50))
    assert loaded.source_n_frames == 50 and "source_frames" not in loaded.metadata
    cut = loaded.slice(5, 10)  # a cut of any recording keeps the file's frame numbers
    np.testing.assert_array_equal(cut.source_frames(), np.arange(5, 10))
    assert cut.source_n_frames == 50
