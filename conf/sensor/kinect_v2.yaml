# The Kinect v2 skeleton space (mirrors rehabgp.spaces.kinect.KinectV2Space)
_target_: rehabgp.spaces.kinect.KinectV2Space
feature_joints: null
max_gap: 15
arm_frame: chest
smoothing: null   # temporal Gaussian smoothing of the joints, its standard deviation in seconds (e.g. 0.07)
