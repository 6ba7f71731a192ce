# One shared back-constrained GP-LVM per body part (mirrors rehabgp.models.SharedGPLVM)
_target_: rehabgp.models.SharedGPLVM
_partial_: true
latent_dim: 2
kernel: ${kernel}
noise: 0.1
noise_prior: null
bandwidth: null
bandwidth_scale: 1.0
optimizer: lbfgs
max_iter: 200
lr: 1.0
tol: 1.0e-7
init: pca
seed: ${seed}
inducing: null
standardise: view    # one scale per view (view) or per column (column)
