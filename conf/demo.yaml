# rehabgp-demo: the main job on the embedded default (train, then every experiment).
# Top-level settings and their defaults: rehabgp.schema.Demo (experiments: [mapping, imitation, transfer, assessment], ...).
defaults:
  - demo_schema
  - base/training@_here_
  - imitation: gmr
  - adaptation: paper
  - assessment: ideal_pose
  - override hydra/launcher: local
  - _self_

hydra:
  sweep:
    dir: multirun/${now:%Y-%m-%d}/${now:%H-%M-%S}
