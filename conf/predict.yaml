# rehabgp-predict model_path=... input=... output=...: a human recording -> pypot Move JSON.
defaults:
  - paths: default
  - tracking: sqlite
  - _self_

model_path: ???
input: ???
output: ???
role: null            # back constraint to read the human with (therapist by default; patient after rehabgp-adapt)
fps: null             # output frame rate; default the input's
clip_to_limits: true  # clip predicted angles to the robot's joint limits
overwrite: false
threads: null

hydra:
  job:
    chdir: false
