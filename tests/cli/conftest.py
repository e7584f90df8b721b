"""Run the real ``repertoire`` command in a subprocess, as a user would."""

import shutil
import subprocess
import sys
from pathlib import Path

import pytest



class Result:
    def __init__(self, proc: subprocess.CompletedProcess):
        self.code, self.out, self.err = proc.returncode, proc.stdout, proc.stderr


@pytest.fixture
def cli(tmp_path):
    """Call ``repertoire ARGS...`` in tmp_path; returns exit code, stdout, stderr."""
    exe = shutil.which("repertoire")
    base = [exe] if exe else [sys.executable, "-m", "repertoire"]

    def run(*args: str, cwd: Path = tmp_path) -> Result:
        proc = subprocess.run([*base, *map(str, args)], capture_output=True, text=True,
                              cwd=cwd, timeout=600)
        return Result(proc)

    return run

