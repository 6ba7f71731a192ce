# The vicon skeleton space (mirrors rehabgp_plugins.sensors.vicon.ViconSpace)
_target_: rehabgp_plugins.sensors.vicon.ViconSpace
