# SLURM clusters through submitit (pip install hydra-submitit-launcher): one array job per sweep,
# each task one Hydra job. Point every job at one MLflow server (docs/cluster.md):
#   rehabgp-demo -m hydra/launcher=slurm hydra.launcher.partition=cpu \
#       tracking.uri=http://tracking-host:5000 'threads=${hydra:launcher.cpus_per_task}' seed=0,1,2,3
defaults:
  - submitit_slurm
  - _self_

submitit_folder: ${hydra.sweep.dir}/.submitit/%j
timeout_min: 120
cpus_per_task: 4
tasks_per_node: 1
nodes: 1
mem_gb: 16
partition: null
array_parallelism: 32
setup: []
