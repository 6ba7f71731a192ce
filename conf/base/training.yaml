# A command that trains (or may train) the body-part model: the tracked base and the model's groups.
defaults:
  - /base/tracked@_here_
  - /data: synthetic
  - /sensor: kinect_v2
  - /robot: poppy_humanoid
  - /body_parts: full_skeleton
  - /kernel: rbf
  - /model: shared_gplvm
  - _self_
