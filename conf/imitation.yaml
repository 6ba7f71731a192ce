# experiments/imitation.py: Table 1 with its baselines on the configured data.
# Top-level settings and their defaults: rehabgp.schema.Imitation.
defaults:
  - imitation_schema
  - base/training@_here_
  - imitation: gmr
  - _self_
