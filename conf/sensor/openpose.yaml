# The openpose skeleton space (mirrors rehabgp_plugins.sensors.openpose.OpenPoseSpace)
_target_: rehabgp_plugins.sensors.openpose.OpenPoseSpace
