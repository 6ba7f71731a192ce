# @package _global_
# The paper's setting (Devanne & Nguyen 2018): one 2-D latent space per body part, each reading only
# its body part's human joints.  Use with any command that trains:  rehabgp-demo +experiment=paper
defaults:
  - override /body_parts: paper

model:
  latent_dim: 2
