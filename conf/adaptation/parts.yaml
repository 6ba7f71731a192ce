# The paper's update in the affected body parts only (rehabgp.adaptation.parts.AffectedPartsAdaptation);
# the other parts keep the therapist's back constraint bit for bit.
_target_: rehabgp.adaptation.parts.AffectedPartsAdaptation
parts: auto           # auto (by threshold) or a list, e.g. [left_arm, right_arm]
threshold: 5.0        # discrepancy to X* (per feature, in human-GP noise variances) from which a part is affected
gp_weight: 1.0
robot_weight: 0.0
latent_weight: 0.0
weight_decay: 0.01
anchor_weight: 30.0
anchor_radius: 0.15
anchor_sharpness: 4.0
anchor_space: features
latent_radius: 1.0
optimizer: lbfgs
max_iter: 200
lr: 1.0
tol: 1.0e-10
adapt_bias: true
threads: 1            # torch threads while adapting (small problems: 1 is fastest); null: unchanged
