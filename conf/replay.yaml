# rehabgp-replay: play a robot trajectory in PyBullet (DIRECT mode) and write an animated GIF,
# an MP4 where an encoder (imageio-ffmpeg) is installed, and a JSON report.
#   rehabgp-replay input=PATH [output_dir=DIR] [robot=poppy_humanoid robot.urdf=OFFICIAL.URDF]
# The input: a pypot Move JSON, a KERAAL Poppy mov/exo, a predicted trajectory (.npz: angles + motor_names
# [+ fps]; .csv: header of motor names, optional first 'time' column) or a skeleton recording (Kinect .txt,
# ...), which is retargeted to the robot and shown beside it.
# Top-level settings and their defaults: rehabgp.schema.Replay (camera, fps, width, height, skeleton, gif, mp4, ...).
defaults:
  - replay_schema
  - _self_
  - robot: poppy_humanoid
  - base/run@_here_
  - /tracking: sqlite
