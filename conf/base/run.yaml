# What every command shares: where it reads and writes. Hydra (>= 1.2) does not change the working
# directory: outputs go to Hydra's runtime output dir, user paths resolve from the launch dir.
defaults:
  - /paths: default
  - _self_

hydra:
  job:
    chdir: false
