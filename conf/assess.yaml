# rehabgp-assess model_path=... exercise=... input=... output=...: judge repetitions of an exercise
# (one recording -> a JSON report; a directory or a glob -> a folder with summary.csv and report.html).
defaults:
  - paths: default
  - tracking: sqlite
  - assessment: ideal_pose
  - _self_

model_path: ???       # a model written by rehabgp-train (or rehabgp-adapt, with role=patient)
exercise: ???         # the exercise performed (e.g. CTK, ELK, RTK)
input: ???            # a recording, a directory of recordings or a glob ("recs/*.txt")
output: ???           # one input: the report (.json; .anvil and .png beside it); several: a folder
role: null            # back constraint to read the human with (therapist by default; patient after rehabgp-adapt)
demonstrations: null  # the therapist's correct recordings of the exercise to calibrate on; null: regenerated
                      # from the data source recorded in the model file (its labelled errors included)
figures: true         # a figure per repetition
progress: true        # a progress bar over several inputs
overwrite: false
seed: 0
threads: null

hydra:
  job:
    chdir: false
  callbacks:
    prepare_tracking:
      _target_: rehabgp.tracking.callbacks.PrepareTracking
