# Local parallel sweeps: Hydra's joblib launcher with n_jobs processes; each job gets cores // n_jobs
# threads (rehabgp.workflow.configure_threads), so parallel jobs do not oversubscribe the machine.
#   rehabgp-demo -m hydra/launcher=local hydra.launcher.n_jobs=2 seed=0,1,2,3
defaults:
  - joblib
  - _self_

n_jobs: 2
