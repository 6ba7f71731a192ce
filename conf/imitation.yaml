# experiments/imitation.py: Table 1 with its baselines on the configured data.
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
output: model.pt
overwrite: false
progress: true
threads: null
experiments: [imitation]

hydra:
  job:
    chdir: false
  callbacks:
    prepare_tracking:
      _target_: rehabgp.tracking.callbacks.PrepareTracking
