"""The Hydra configs of rehabgp (installed as ``rehabgp_conf``). A primary config's defaults list names
its command's schema (``<command>_schema``), which must be in Hydra's ConfigStore before it is composed:
a command registers its own (:func:`rehabgp.cli.app.hydra_command`); code that composes configs itself
calls :func:`rehabgp.schema.register` first (with no argument: every schema)."""
