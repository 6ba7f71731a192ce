# The default: rehabgp.assessment.Assessor over rehabgp.assessment.ideal_pose.IdealPoseScore.
# Each frame's pose against the human GP's prediction at the ideal latent point (the GMM/GMR of
# the therapist's demonstrations in each part's latent space) of the matched time, on the part's
# own joints, over the GP's predictive variance plus the demonstrations' spread about the ideal.
_target_: rehabgp.assessment.Assessor
strategy:
  _target_: rehabgp.assessment.ideal_pose.IdealPoseScore
  alignment: dtw        # dtw | resample (time normalisation)
  window: 0.15          # DTW band half-width, fraction of the length (wider bands absorb errors)
  n_components: cv      # GMR components: an int, cv or bic
  candidates: [2, 3, 4, 5, 6, 7, 8, 9, 10]
  floor: 0.1            # added to the GMR covariance, fraction of each latent dimension's spread
  spread: 1.0           # weight of the demonstrations' spread about the ideal pose in the variance
  tolerance: 0.0        # discount along the demonstrations' main direction of variation (0: none)
  align_parts: false    # true: each part's pose aligned with its own ideal (false: the latent trajectories together)
  spread_window: auto   # the demonstrations' spread: null pooled over the movement | a fraction: per moment (that
                        # window) | auto: the one under which training's labelled errors stand out most (pooled if none)
  spread_estimate: held_out  # held_out: the spread of demonstrations about the ideal fitted without them | in_sample
  fold_spread: others   # each left-out fold scored under: others: the other folds' held-out spread | shared: all of it
  seed: 0
false_alarm: 0.05       # rate of correct repetitions the threshold is set to flag
smoothing_s: 0.5        # moving average of the frame scores, seconds
merge_gap_s: 0.3        # out-of-bound runs closer than this are one segment
min_spread: 0.15        # least log-spread of the left-out scores
calibration: parts      # parts: a threshold per part (scores in its units: 1 is the threshold) | pooled: one log-spread
                        # over the parts | overall: one threshold on the parts' maximum
bound: normal           # normal: the plug-in quantile | student: the prediction bound of one more repetition
min_match: 0.5          # least cosine between a repetition's deviation and an error kind's template
span_fraction: 0.25     # a segment extends while the score stays above this fraction of its peak (half the deviation)
span_floor: 0.5         # ... and above this multiple of the threshold (either at 1: only the frames above it)
