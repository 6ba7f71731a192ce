# The Kinect v2 skeleton space: rehabgp.spaces.SensorSpace of the registered sensor kinect_v2
_target_: rehabgp.spaces.sensor.SensorSpace
sensor: kinect_v2
feature_joints: null
max_gap: 15
arm_frame: chest
smoothing: null   # temporal Gaussian smoothing of the joints, its standard deviation in seconds (e.g. 0.07)
