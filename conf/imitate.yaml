# rehabgp-imitate exercise=... output=...: the ideal robot motion of an exercise (trains unless model_path=...).
# Top-level settings and their defaults: rehabgp.schema.Imitate (exercise, model_path, demos, rate, output,
# safety, max_speed, ...).
defaults:
  - imitate_schema
  - base/training@_here_
  - imitation: gmr
  - _self_
