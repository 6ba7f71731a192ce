# rehabgp-demo: the main job on the embedded default (train, then every experiment).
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
  - adaptation: paper
  - assessment: ideal_pose
  - override hydra/launcher: local
  - _self_

seed: 0
human_role: therapist
output: model.pt
overwrite: false
progress: true
threads: null
experiments: [mapping, imitation, transfer, assessment]

hydra:
  job:
    chdir: false
  sweep:
    dir: multirun/${now:%Y-%m-%d}/${now:%H-%M-%S}
  callbacks:
    prepare_tracking:
      _target_: rehabgp.tracking.callbacks.PrepareTracking
