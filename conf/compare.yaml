# rehabgp-compare: list the runs of an experiment with their overrides and main metrics.
defaults:
  - paths: default
  - tracking: sqlite
  - _self_

metrics: null         # the columns; null: each listed command's headline metrics (below) that its runs have
sort: null            # a metric to sort by (added to the columns); null: newest first
descending: false
limit: 100
command: null         # only the runs of this command (demo, train, predict, imitate, adapt, replay, ...)
status: null          # only runs of this MLflow status (FINISHED, FAILED, RUNNING)
run_name: null        # the former name of command
headline:
  demo: [imitation.mean.nrmse, imitation.mean.rmse_deg, baselines.no_latent.imitation_nrmse,
         baselines.mean_demo.imitation_nrmse, seconds]
  train: [log_likelihood, train_frames, train_seconds]
  predict: [frames, safety.speed_limited_steps, safety.clipped_angles, unfamiliar]
  imitate: [frames, seconds, mean_std_deg, safety.speed_limited_steps]
  replay: [replay.frames, replay.limit_violations, replay.speed_violation_runs, replay.max_speed_ratio]
  adapt: [frames, seconds]

hydra:
  job:
    chdir: false
  output_subdir: null
  run:
    dir: .
