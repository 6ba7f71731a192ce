"""Package layout: the fixed top-level folders become importable packages.

``rehabgp/`` is the core; ``plugins/`` installs as ``rehabgp_plugins`` (robot and
sensor plugins, found through entry points), ``conf/`` as ``rehabgp_conf`` (Hydra
config groups, read with ``pkg://rehabgp_conf``) and ``experiments/`` as
``rehabgp_experiments`` (the paper's tables as Hydra apps).
"""
from setuptools import find_packages, setup

MAPPED = {"rehabgp_plugins": "plugins", "rehabgp_conf": "conf", "rehabgp_experiments": "experiments"}

packages = find_packages(include=["rehabgp", "rehabgp.*"])
package_dir = {"rehabgp": "rehabgp"}
for name, folder in MAPPED.items():
    package_dir[name] = folder
    packages.append(name)
    packages += [f"{name}.{sub}" for sub in find_packages(folder)]

setup(
    packages=packages,
    package_dir=package_dir,
    package_data={
        "rehabgp_conf": ["*.yaml", "*/*.yaml", "*/*/*.yaml"],
        "rehabgp_plugins": ["*/*.json", "*/*.urdf", "*/*/*.urdf", "*/*/*.json"],
        "rehabgp": ["*/*.json"],
    },
)
