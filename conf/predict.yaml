# rehabgp-predict model_path=... input=... output=...: a human recording -> pypot Move JSON.
# Streaming: rehabgp-predict model_path=... input=-            (Kinect lines on stdin -> JSON lines on stdout)
#            rehabgp-predict model_path=... input=live.txt follow=true output=angles.jsonl
# Top-level settings and their defaults: rehabgp.schema.Predict (role, fps, safety, max_speed, stream, follow,
# idle_timeout, scale, calibration_frames, ...).
defaults:
  - predict_schema
  - base/tracked@_here_
  - _self_
