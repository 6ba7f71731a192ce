"""The synthetic subjects' kinematics (``rehabgp.data.synthetic_body``): bones keep their lengths in any pose."""
import numpy as np

from rehabgp.data.synthetic_body import PATIENT, THERAPIST, human_skeleton
from rehabgp.data.synthetic_exercises import exercise_angles
from rehabgp.spaces.kinect import KINECT_V2_JOINTS


def _length(frames: np.ndarray, a: str, b: str) -> np.ndarray:
    return np.linalg.norm(frames[:, KINECT_V2_JOINTS.index(a)] - frames[:, KINECT_V2_JOINTS.index(b)], axis=1)


def test_arm_bones_are_the_subjects_in_every_frame():
    for subject in (THERAPIST, PATIENT):
        bones = subject.bones()
        frames = human_skeleton(exercise_angles("RTK", np.linspace(0, 1, 60)), subject)
        assert frames.shape == (60, 25, 3)
        for side in ("Left", "Right"):
            np.testing.assert_allclose(_length(frames, f"Shoulder{side}", f"Elbow{side}"), bones["upper_arm"])
            np.testing.assert_allclose(_length(frames, f"Elbow{side}", f"Wrist{side}"), bones["forearm"])


def test_the_patient_is_larger_and_elsewhere():
    assert PATIENT.bones()["upper_arm"] > THERAPIST.bones()["upper_arm"]
    rest = exercise_angles("CTK", np.zeros(1))
    base = KINECT_V2_JOINTS.index("SpineBase")
    np.testing.assert_allclose(human_skeleton(rest, PATIENT)[0, base], PATIENT.position)
