# GMM/GMR ideal motion (rehabgp.motion.ideal_robot_motion, experiments/imitation.py)
n_components: cv         # leave-one-demonstration-out choice among candidates; bic; or an int
candidates: [2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20]
init: time               # or kmeans
alignment: resample      # time normalisation; or dtw (onto a medoid demonstration), dtw_mean (then at the mean timing)
latent_uncertainty: standard_error   # robot mean over the ideal latent point's uncertainty; none: the GP mean at the GMR mean (the paper)
baselines: [no_latent, mean_demo, linear_latent]   # and mean_demo_parts (opt-in)
figures: true
replay: true
seed: ${seed}
