# rehabgp-predict model_path=... input=... output=...: a human recording -> pypot Move JSON.
# Streaming: rehabgp-predict model_path=... input=-            (Kinect lines on stdin -> JSON lines on stdout)
#            rehabgp-predict model_path=... input=live.txt follow=true output=angles.jsonl
defaults:
  - paths: default
  - tracking: sqlite
  - _self_

model_path: ???
input: ???
output: null          # batch: the Move JSON to write (required); stream: JSON lines file (default stdout)
role: null            # back constraint to read the human with (therapist by default; patient after rehabgp-adapt)
fps: null             # output frame rate; default the input's (stream: Kinect's 30 Hz)
safety: limit         # limit: clip to the joint limits and slow what is above max_speed; strict: refuse
max_speed: null       # deg/s: null (the robot's rated speeds), a number for every motor, or {motor: deg/s}
overwrite: false
threads: null
# streaming (one Kinect frame per line; on when stream or follow is true, or input is -)
stream: false
follow: false         # tail a growing file until it has not grown for idle_timeout seconds
idle_timeout: 2.0
scale: null           # fixed body scale (trunk length, metres); null: calibrate on the first frames
calibration_frames: 30

hydra:
  job:
    chdir: false
