# The openpose skeleton space: rehabgp.spaces.SensorSpace of the registered sensor openpose
_target_: rehabgp.spaces.sensor.SensorSpace
sensor: openpose
smoothing: null   # temporal Gaussian smoothing of the joints, its standard deviation in seconds (e.g. 0.07)
