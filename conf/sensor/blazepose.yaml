# The blazepose skeleton space: rehabgp.spaces.SensorSpace of the registered sensor blazepose
_target_: rehabgp.spaces.sensor.SensorSpace
sensor: blazepose
smoothing: null   # temporal Gaussian smoothing of the joints, its standard deviation in seconds (e.g. 0.07)
