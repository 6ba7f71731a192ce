# Poppy Humanoid (plugin rehabgp_plugins.poppy_humanoid): the 13 upper-body motors.
name: poppy_humanoid
urdf: null      # null: the project's generated model; or the official Poppy_Humanoid.URDF
head: false     # add head_z and head_y to the robot space
