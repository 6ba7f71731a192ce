# rehabgp-compare: list the runs of an experiment with their overrides and main metrics.
defaults:
  - paths: default
  - tracking: sqlite
  - _self_

metrics:
  - imitation.mean.nrmse
  - imitation.mean.rmse_deg
  - baselines.no_latent.imitation_nrmse
  - baselines.mean_demo.imitation_nrmse
  - seconds
sort: imitation.mean.nrmse
descending: false
limit: 100
run_name: demo

hydra:
  job:
    chdir: false
  output_subdir: null
  run:
    dir: .
