# One shared back-constrained GP-LVM per body part (mirrors rehabgp.models.SharedGPLVM)
_target_: rehabgp.models.SharedGPLVM
_partial_: true
latent_dim: 3          # the paper: 2 (with body_parts=paper)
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
inducing: null      # an int M: the sparse model with M inducing points per view; auto: M chosen from N (192 at 1,000 frames, 64 from 8,000)
max_exact_frames: 2000  # inducing=null on more frames than this fits the sparse model (inducing=auto) instead; null: always exact
back_centres: null  # back-constraint centres: null (every training point; sparse: max(M, 256)) or a k-means number
warm_start: 0.5     # first fit on this fraction (or number) of the frames (sparse: the exact model, on at most 500); null: none
warm_levels: 1      # warm-start stages, each on half the frames of the next (the last on warm_start's)
warm_iters: 0.5     # each warm-start stage's iterations, as a fraction of max_iter
standardise: view    # one scale per view (view) or per column (column)
view_weights: null   # {view: factor} on a view's log marginal in the training objective, e.g. {robot: 8}
restarts: 1          # optimisations from different starts (PCA, then perturbed); the best objective is kept
restart_scale: 0.5
device: cpu          # where the fits and predictions run (float64): cpu, cuda, cuda:N, or auto (cuda where torch sees a GPU)
