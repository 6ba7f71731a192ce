"""Sensor observation-space plugins: Vicon, BlazePose and OpenPose skeletons.

Registered under the entry-point group ``rehabgp.spaces``::

    vicon = "rehabgp_plugins.sensors.vicon:ViconSpace"
    blazepose = "rehabgp_plugins.sensors.blazepose:BlazePoseSpace"
    openpose = "rehabgp_plugins.sensors.openpose:OpenPoseSpace"

Each is a :class:`rehabgp.spaces.skeleton.SkeletonSpace` with its own joint map and the
same body-part names as the Kinect space (``left_arm``, ``right_arm``, ``spine``), and
a ``load(path)`` classmethod pointing at its file loader.
"""
from rehabgp_plugins.sensors.blazepose import BlazePoseSpace
from rehabgp_plugins.sensors.openpose import OpenPoseSpace
from rehabgp_plugins.sensors.vicon import ViconSpace

__all__ = ["ViconSpace", "BlazePoseSpace", "OpenPoseSpace"]
