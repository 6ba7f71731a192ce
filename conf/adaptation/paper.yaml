# The paper's update (section 3.3), rehabgp.adaptation.paper.PaperAdaptation: L-BFGS on the
# patient's back-constraint weights W_P so that the patient's sequence maps onto the ideal
# latent trajectory X* (the therapist GP's likelihood of the ideal poses at the patient's
# latent points), pulled towards the therapist's weights and anchored on the therapist's
# training poses away from the patient's.
_target_: rehabgp.adaptation.paper.PaperAdaptation
gp_weight: 1.0        # GP-likelihood term: |mu_Y(h_P(y_t)) - mu_Y(x*_t)|^2 / (2 s_Y^2)
robot_weight: 0.0     # the same on the robot view of the shared model (0: human view only, as the paper)
latent_weight: 0.0    # plain latent distance |h_P(y_t) - x*_t|^2 / (2 l^2) (0: off)
weight_decay: 0.01    # |W_P - W_T|^2 / |W_T|^2
anchor_weight: 30.0   # keep h_P(c) = h_T(c) on therapist training poses c far from the patient's
anchor_radius: 0.15   # ... released within about this many back-constraint bandwidths of the patient's frames
anchor_sharpness: 4.0 # p of the release 1 - exp(-(d / r)^p / 2) (2: Gaussian, 4: sharper)
anchor_space: features # features | latent | both (latent: distances between therapist latent points)
latent_radius: 1.0    # r in human-GP lengthscales for anchor_space latent / both
optimizer: lbfgs      # lbfgs | adam
max_iter: 200
lr: 1.0
tol: 1.0e-10
adapt_bias: true
threads: 1            # torch threads while adapting (small problems: 1 is fastest); null: unchanged
