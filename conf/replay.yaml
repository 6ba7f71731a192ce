# rehabgp-replay: play a robot trajectory in PyBullet (DIRECT mode) and write an animated GIF,
# an MP4 where an encoder (imageio-ffmpeg) is installed, and a JSON report.
#   rehabgp-replay input=PATH [output_dir=DIR] [robot=poppy_humanoid robot.urdf=OFFICIAL.URDF]
defaults:
  - _self_
  - robot: poppy_humanoid
  - paths: default
  - tracking: sqlite

# a pypot Move JSON, a KERAAL Poppy mov/exo, a predicted trajectory (.npz: angles + motor_names
# [+ fps]; .csv: header of motor names, optional first 'time' column) or a skeleton recording
# (Kinect .txt, ...), which is retargeted to the robot and shown beside it
input: ???
output_dir: ${paths.output_dir}
name: null              # output file stem (default: the input's)
motors: null            # replay only these motors (the others stay at 0 degrees)
exo_fps: 30             # sampling rate of an exo program's trajectory
fps: 20                 # rendered frames per second (the report checks every trajectory frame)
width: 320
height: 240
camera:                 # front, slightly from above; yaw > 0 moves towards the robot's left
  distance: null        # null: framed to the robot's size (Poppy: 1.55 m)
  yaw: 12.0
  pitch: -12.0
  target: null          # [x, y, z] metres; null: framed to the robot (Poppy: [0, 0, 0.06])
  fov: 45.0
skeleton: null          # a skeleton recording shown with the robot (a mapped sequence)
skeleton_mode: side     # side: second panel, same camera; overlay: drawn over the robot
renderer: auto          # auto (TinyRenderer on CPU, EGL with a GPU) | tiny | egl
gui: false              # open the PyBullet GUI (needs a display) and play in real time
gif: true
mp4: true
frames: false           # also write every rendered frame as PNG
collisions: true        # check self-collisions at every trajectory frame
progress: null          # tqdm bar: null = for long replays, on a terminal
overwrite: false
