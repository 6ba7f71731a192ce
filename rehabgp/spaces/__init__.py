"""Observation spaces: skeleton sensors (specs in a registry) and robot joint angles."""
from rehabgp.spaces.base import ObservationSpace
from rehabgp.spaces.kinect import KINECT_V2_JOINTS, KinectV2Space
from rehabgp.spaces.registry import (SENSORS, check_sensor, load_sensor, load_space, register_sensor,
                                     registered_sensors, registered_spaces)
from rehabgp.spaces.robot import RobotJointSpace
from rehabgp.spaces.sensor import SensorSpace, SensorSpec
from rehabgp.spaces.skeleton import SkeletonSpace, body_frame, to_body_frame

__all__ = ["ObservationSpace", "SkeletonSpace", "SensorSpec", "SensorSpace", "KinectV2Space", "RobotJointSpace",
           "KINECT_V2_JOINTS", "body_frame", "to_body_frame", "SENSORS", "register_sensor", "load_sensor",
           "registered_sensors", "check_sensor", "load_space", "registered_spaces"]
