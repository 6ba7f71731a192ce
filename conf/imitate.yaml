# rehabgp-imitate exercise=... output=...: the ideal robot motion of an exercise (trains unless model_path=...).
defaults:
  - paths: default
  - tracking: sqlite
  - data: synthetic
  - sensor: kinect_v2
  - robot: poppy_humanoid
  - body_parts: full_skeleton
  - kernel: rbf
  - model: shared_gplvm
  - imitation: gmr
  - _self_

seed: 0
human_role: therapist
overwrite: false
progress: true
threads: null
experiments: [imitation]
exercise: null
model_path: null
demos: null          # new demonstrations: a recording, a folder of recordings or a glob (human only)
rate: 30.0
output: null
safety: limit         # limit: clip to the joint limits and slow what is above max_speed; strict: refuse
max_speed: null       # deg/s: null (the robot's rated speeds), a number for every motor, or {motor: deg/s}

hydra:
  job:
    chdir: false
  callbacks:
    prepare_tracking:
      _target_: rehabgp.tracking.callbacks.PrepareTracking
