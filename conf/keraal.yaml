# experiments/keraal.py: the real-data experiment (Table 1 layout) on a KERAAL folder.
#   python experiments/keraal.py data.root=../shared/data/keraal
# Pairs each Kinect recording with its exercise's Poppy program (DTW on the retargeted pose),
# trains the shared model on the therapist recordings, and reports the RMSE of the GMR robot
# motion against the (aligned) program, beside the retargeting baseline and direct GP regression.
# Top-level settings and their defaults: rehabgp.schema.Keraal (results, save_model, holdout_folds, ...).
defaults:
  - keraal_schema
  - base/training@_here_
  - override data: keraal
  - _self_

data:
  labels: [correct]            # the table is about correct demonstrations
  stride: 3                    # every 3rd frame of the ~195-frame recordings trains (exact GPs cost O(N^3))
model:
  max_iter: 100                # L-BFGS iterations per body part (a few minutes on two CPU cores in all)

gmr:
  n_components: bic            # or an int
  candidates: [2, 3, 4, 5, 6, 7, 8, 9, 10]
  init: time
  alignment: resample          # of several demonstrations of one exercise, before GMR
  variance_samples: 0
gpr:                           # direct GP regression, human features -> robot angles, frame by frame
  kernel: rbf
  ard: true
  noise: 0.1
  max_iter: 100
  max_points: 1500
