"""Observation spaces: skeleton sensors and robot joint angles."""
from rehabgp.spaces.base import ObservationSpace
from rehabgp.spaces.kinect import KINECT_V2_JOINTS, KinectV2Space
from rehabgp.spaces.registry import load_space, registered_spaces
from rehabgp.spaces.robot import RobotJointSpace
from rehabgp.spaces.skeleton import SkeletonSpace, body_frame, to_body_frame

__all__ = ["ObservationSpace", "SkeletonSpace", "KinectV2Space", "RobotJointSpace", "KINECT_V2_JOINTS",
           "body_frame", "to_body_frame", "load_space", "registered_spaces"]
