# Baseline: rehabgp.assessment.Assessor over rehabgp.assessment.baselines.DTWMeanScore, each
# frame's distance to the mean demonstration (each part's own standardised features) after DTW.
_target_: rehabgp.assessment.Assessor
strategy:
  _target_: rehabgp.assessment.baselines.DTWMeanScore
  alignment: dtw
  window: 0.15
false_alarm: 0.05
smoothing_s: 0.5
merge_gap_s: 0.3
min_spread: 0.15
calibration: parts
bound: normal
