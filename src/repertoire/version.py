"""The installed version of the package, for provenance in every file the program writes.

>>> from repertoire.version import __version__
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("robot-repertoire")
except PackageNotFoundError:  # running from a source tree that was never installed
    __version__ = "0.0.0+unknown"
