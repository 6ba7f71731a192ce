# experiments/imitation.py: Table 1 with its baselines on the configured data.
defaults:
  - paths: default
  - tracking: sqlite
  - data: synthetic
  - sensor: kinect_v2
  - robot: poppy_humanoid
  - body_parts: paper
  - kernel: rbf
  - model: shared_gplvm
  - _self_

seed: 0
human_role: therapist
output: model.pt
overwrite: false
progress: true
threads: null
experiments: [imitation]

# GMM/GMR ideal motion (experiments/imitation.py)
imitation:
  n_components: bic        # or an int
  candidates: [2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20]
  init: time               # or kmeans
  alignment: resample      # time normalisation; or dtw (onto a medoid demonstration), dtw_mean (then at the mean timing)
  baselines: [no_latent, mean_demo, linear_latent]
  figures: true
  replay: true
  seed: ${seed}

hydra:
  job:
    chdir: false
  callbacks:
    prepare_tracking:
      _target_: rehabgp.tracking.callbacks.PrepareTracking
