# rehabgp-train: fit the body-part model and write model.pt into the run directory.
defaults:
  - paths: default
  - tracking: sqlite
  - data: synthetic
  - sensor: kinect_v2
  - robot: poppy_humanoid
  - body_parts: full_skeleton
  - kernel: rbf
  - model: shared_gplvm
  - _self_

seed: 0
human_role: therapist
output: model.pt
overwrite: false
progress: true
threads: null

hydra:
  job:
    chdir: false
  callbacks:
    prepare_tracking:
      _target_: rehabgp.tracking.callbacks.PrepareTracking
