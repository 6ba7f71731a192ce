# The openpose skeleton space (mirrors rehabgp_plugins.sensors.openpose.OpenPoseSpace)
_target_: rehabgp_plugins.sensors.openpose.OpenPoseSpace
smoothing: null   # temporal Gaussian smoothing of the joints, its standard deviation in seconds (e.g. 0.07)
