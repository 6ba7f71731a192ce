# rehabgp-samples output_dir=DIR: the embedded default's recordings (Kinect text, robot Move JSON) and a
# manifest.csv that data=manifest reads, so that every command can be tried on a file.
# Top-level settings and their defaults: rehabgp.schema.Samples.
defaults:
  - samples_schema
  - base/run@_here_
  - data: synthetic
  - _self_
