"""Installs the fixed top-level folders as one package, ``corral`` (``corral.trees``, ...).

The folders stay at the top of the repository; setuptools maps ``corral`` onto it. Every
sub-package below them is found here, so a new one cannot be left out of ``pip install .``.
Everything else about the project is in ``pyproject.toml``.
"""

from setuptools import find_packages, setup

TOP = ["trees", "behaviours", "perception", "transport", "sim", "config"]

setup(
    packages=["corral." + name
              for name in find_packages(include=[pattern for top in TOP
                                                 for pattern in (top, f"{top}.*")])],
    package_dir={"corral": "."},
    package_data={"corral.config": ["*.yaml"]},
)
