# The blazepose skeleton space (mirrors rehabgp_plugins.sensors.blazepose.BlazePoseSpace)
_target_: rehabgp_plugins.sensors.blazepose.BlazePoseSpace
