# The vicon skeleton space (mirrors rehabgp_plugins.sensors.vicon.ViconSpace)
_target_: rehabgp_plugins.sensors.vicon.ViconSpace
smoothing: null   # temporal Gaussian smoothing of the joints, its standard deviation in seconds (e.g. 0.07)
