# A Ray cluster (pip install hydra-ray-launcher; start the cluster with `ray start --head` or ray up):
#   rehabgp-demo -m hydra/launcher=ray_cluster hydra.launcher.ray.init.address=auto \
#       tracking.uri=http://tracking-host:5000 'threads=${hydra:launcher.ray.remote.num_cpus}' seed=0,1,2,3
defaults:
  - ray
  - _self_

ray:
  init:
    address: auto
  remote:
    num_cpus: 4
