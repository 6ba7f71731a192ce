# Where a run reads and writes. Hydra (>= 1.2) does not change the working directory:
# outputs go to Hydra's runtime output dir, user paths resolve from the launch dir.
output_dir: ${hydra:runtime.output_dir}
launch_dir: ${hydra:runtime.cwd}
