# Baseline (KERAAL's): rehabgp.assessment.Assessor over rehabgp.assessment.baselines.DataGMMScore,
# a GMM over (normalised time, each part's own standardised features), negative log-likelihood.
_target_: rehabgp.assessment.Assessor
strategy:
  _target_: rehabgp.assessment.baselines.DataGMMScore
  n_components: bic
  candidates: [2, 3, 4, 5, 6, 7, 8, 9, 10]
  reg_covar: 0.001
  seed: 0
false_alarm: 0.05
smoothing_s: 0.5
merge_gap_s: 0.3
min_spread: 0.15
calibration: parts
bound: normal
