"""Fixtures for the programs tests."""

from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "programs"
WORLD = "two-corridors"


@pytest.fixture
def workspace(tmp_path) -> Path:
    """A fresh workspace holding copies of the example programs and database."""
    for source in EXAMPLES.glob("*.xml"):
        (tmp_path / source.name).write_bytes(source.read_bytes())
    return tmp_path
