# The embedded synthetic KERAAL-like dataset (mirrors rehabgp.data.datasets.SyntheticSource)
_target_: rehabgp.data.datasets.SyntheticSource
seed: ${seed}
n_train_reps: 3
n_test_reps: 1
n_error_reps: 1
n_patient_reps: 1
fps: 30.0
robot_noise_deg: 1.0
exercises: null
amplitude_variability: 0.1    # each human repetition's amplitude: 1 +- this (the robot's is fixed)
duration_variability: 0.15    # and its duration
part_variability: 0.0         # and, on top, the trunk's and each arm's own amplitude: 1 +- this
# training uses every stride-th frame (exact GPs cost O(N^3))
stride: 3
