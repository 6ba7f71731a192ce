# rehabgp-adapt model_path=... patient=... exercise=...: fit the patient's own back constraint
# (paper, section 3.3) and write the adapted model (patient role included) into the run directory.
defaults:
  - paths: default
  - tracking: sqlite
  - adaptation: paper
  - _self_

model_path: ???       # a model written by rehabgp-train (or an earlier rehabgp-adapt)
patient: ???          # the patient's recording(s) of the exercise: a file, a directory, or a list [a.txt,b.txt]
exercise: ???         # the exercise they perform (e.g. CTK, ELK, RTK)
role: patient         # the back constraint to fit (rehabgp-predict role=patient reads it)
demonstrations: null  # the therapist's correct recordings of the exercise for X*; null: regenerated
                      # from the data source recorded in the model file
ideal:
  alignment: resample # X* against the patient's frames: resample (time normalisation) | dtw
  window: null        # Sakoe-Chiba half-width for dtw
  n_components: bic   # GMM components of the ideal trajectory (an int or bic)
  seed: 0
reset: false          # restart from the therapist's constraint even if the role exists
output: adapted.pt    # relative paths go into the run directory
overwrite: false
seed: 0
threads: null

hydra:
  job:
    chdir: false
  callbacks:
    prepare_tracking:
      _target_: rehabgp.tracking.callbacks.PrepareTracking
