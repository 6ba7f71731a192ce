# rehabgp-adapt model_path=... patient=... exercise=...: fit the patient's own back constraint
# (paper, section 3.3) and write the adapted model (patient role included) into the run directory.
# Top-level settings and their defaults: rehabgp.schema.Adapt (role, demonstrations, ideal, reset, output, ...).
defaults:
  - adapt_schema
  - base/tracked@_here_
  - adaptation: paper
  - _self_
