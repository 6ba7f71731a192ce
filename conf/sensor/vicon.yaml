# The vicon skeleton space: rehabgp.spaces.SensorSpace of the registered sensor vicon
_target_: rehabgp.spaces.sensor.SensorSpace
sensor: vicon
smoothing: null   # temporal Gaussian smoothing of the joints, its standard deviation in seconds (e.g. 0.07)
