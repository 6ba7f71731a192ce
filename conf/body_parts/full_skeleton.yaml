# The paper's three robot parts (one latent space each), every latent space reading the whole
# human skeleton: the other arm and the trunk tell which exercise and phase an arm's pose
# belongs to, which the part's own joints alone leave ambiguous in a low-dimensional latent
# space (README, "Imitation (Table 1) and what it shows"). The default; `body_parts=paper`
# is the paper's partition, where each part reads only its own joints.
left_arm: {human: all, robot: left_arm}
right_arm: {human: all, robot: right_arm}
spine: {human: all, robot: spine}
