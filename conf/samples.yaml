# rehabgp-samples output_dir=DIR: the embedded default's recordings (Kinect text, robot Move JSON) and a
# manifest.csv that data=manifest reads, so that every command can be tried on a file.
defaults:
  - paths: default
  - data: synthetic
  - _self_

seed: 0
output_dir: ???       # the folder to write into (relative to the launch directory); must be empty or new
overwrite: false

hydra:
  job:
    chdir: false
