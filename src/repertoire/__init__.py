"""repertoire: teach a robot tasks by demonstration on top of a behavior-based controller.

    $ repertoire demo            # record a demonstration, drive a fusion policy, write a report

The data flows one way, demonstrate -> learn -> compose -> execute, and the subpackages follow
that order: ``world`` (simulators), ``behaviors`` (the primitive repertoire and its fusion),
``demonstration`` (teachers, recording, the Parquet format), ``evaluation`` (metrics and plots).
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("robot-repertoire")
except PackageNotFoundError:  # running from a source tree that was never installed
    __version__ = "0.0.0+unknown"

__all__ = ["__version__"]
