# torso7 (plugin rehabgp_plugins.torso7): a torso on a waist joint with two 7-DoF arms.
# Needs the entry point  torso7 = "rehabgp_plugins.torso7:make_spec"  in pyproject.toml.
name: torso7
urdf: null      # null: the shipped model
