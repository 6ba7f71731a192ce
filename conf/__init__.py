"""The Hydra configs of rehabgp (installed as ``rehabgp_conf``); importing it registers the commands'
schemas (:mod:`rehabgp.schema`), which the primary configs' defaults lists name."""
from rehabgp.schema import register as _register

_register()
