# rehabgp-assess model_path=... exercise=... input=... output=...: judge repetitions of an exercise
# (one recording -> a JSON report; a directory or a glob -> a folder with summary.csv and report.html).
# Top-level settings and their defaults: rehabgp.schema.Assess (role, demonstrations, figures, progress, ...).
defaults:
  - assess_schema
  - base/tracked@_here_
  - assessment: ideal_pose
  - _self_
