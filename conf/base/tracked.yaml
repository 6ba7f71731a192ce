# A command whose runs are MLflow runs: the run base, tracking, and the callback that creates the
# MLflow store once before a sweep's parallel jobs race to it.
defaults:
  - /base/run@_here_
  - /tracking: sqlite
  - _self_

hydra:
  callbacks:
    prepare_tracking:
      _target_: rehabgp.tracking.callbacks.PrepareTracking
