# rehabgp-compare: list the runs of an experiment with their overrides and main metrics.
# Top-level settings and their defaults: rehabgp.schema.Compare (metrics, sort, command, status, headline, ...).
defaults:
  - compare_schema
  - base/run@_here_
  - /tracking: sqlite
  - _self_

hydra:
  output_subdir: null
  run:
    dir: .
