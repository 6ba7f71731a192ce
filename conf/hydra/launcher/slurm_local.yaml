# The SLURM launcher's code path without a cluster: submitit runs each job as a local subprocess.
# Useful to rehearse a cluster sweep (and its MLflow logging) on one machine:
#   rehabgp-demo -m hydra/launcher=slurm_local seed=0,1
defaults:
  - submitit_local
  - _self_

submitit_folder: ${hydra.sweep.dir}/.submitit/%j
timeout_min: 120
cpus_per_task: 1
tasks_per_node: 1
nodes: 1
mem_gb: 4
