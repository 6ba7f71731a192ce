# rehabgp-train: fit the body-part model and write model.pt into the run directory.
# Top-level settings and their defaults: rehabgp.schema.Train (seed, output, overwrite, progress, threads, ...).
defaults:
  - train_schema
  - base/training@_here_
  - _self_
