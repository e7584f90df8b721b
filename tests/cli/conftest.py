"""Run the ``repertoire`` command of this checkout in a subprocess, as a user would.

The command is ``python -m repertoire`` with this checkout's ``src/`` first on the path, so the
tests exercise the code beside them, never a stale ``repertoire`` installed elsewhere on PATH.
"""

import os
import subprocess
import sys
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[2] / "src"


class Result:
    def __init__(self, proc: subprocess.CompletedProcess):
        self.code, self.out, self.err = proc.returncode, proc.stdout, proc.stderr


@pytest.fixture
def cli(tmp_path):
    """Call ``repertoire ARGS...`` in tmp_path; returns exit code, stdout, stderr."""
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(SRC), *filter(None, [os.environ.get("PYTHONPATH")])]),
    }

    def run(*args: str, cwd: Path = tmp_path) -> Result:
        proc = subprocess.run(
            [sys.executable, "-m", "repertoire", *map(str, args)],
            capture_output=True,
            text=True,
            cwd=cwd,
            timeout=600,
            env=env,
        )
        return Result(proc)

    return run
