# The paper's partition: one latent space per body part. Each part names the human joints
# and robot motors it reads, as lists or as the name of the space's own part map.
left_arm: {human: left_arm, robot: left_arm}
right_arm: {human: right_arm, robot: right_arm}
spine: {human: spine, robot: spine}
