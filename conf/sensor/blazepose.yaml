# The blazepose skeleton space (mirrors rehabgp_plugins.sensors.blazepose.BlazePoseSpace)
_target_: rehabgp_plugins.sensors.blazepose.BlazePoseSpace
smoothing: null   # temporal Gaussian smoothing of the joints, its standard deviation in seconds (e.g. 0.07)
