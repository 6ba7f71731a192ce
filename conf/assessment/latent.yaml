# rehabgp.assessment.Assessor over rehabgp.assessment.strategies.LatentGMRScore: the latent
# trajectory's Mahalanobis distance from the exercise's GMR ideal in each part's latent space.
_target_: rehabgp.assessment.Assessor
strategy:
  _target_: rehabgp.assessment.strategies.LatentGMRScore
  alignment: dtw
  window: 0.15
  n_components: cv
  candidates: [2, 3, 4, 5, 6, 7, 8, 9, 10]
  floor: 0.1
  seed: 0
false_alarm: 0.05
smoothing_s: 0.5
merge_gap_s: 0.3
min_spread: 0.15
calibration: parts
bound: normal
