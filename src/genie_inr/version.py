"""The package's version, written here once.

``pyproject.toml`` reads it for the distribution's metadata (setuptools' dynamic ``version``, read from this
file's text without importing the package), ``genie-inr --version`` prints it, and every checkpoint records it
(``package_version``). This module imports nothing, so ``genie-inr --version`` stays as fast as ``--help``.
"""

__version__ = "0.1.0"
