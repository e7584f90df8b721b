"""Fixtures for the programs tests: drives to two places, recorded once per session."""

from pathlib import Path

import pytest

import repertoire as rp

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "programs"
WORLD = "two-corridors"


@pytest.fixture(scope="session")
def drives(tmp_path_factory) -> dict[str, Path]:
    """Two keep-left drives from the start of two-corridors: a short one and a long one."""
    folder = tmp_path_factory.mktemp("drives")
    out = {}
    for name, steps in (("near", 150), ("far", 300)):
        run = rp.record_nav(WORLD, "keep-left", steps=steps, seed=1)
        out[name] = run.demonstration.write(folder / f"{name}.parquet")
    return out


@pytest.fixture
def workspace(tmp_path) -> Path:
    """A fresh workspace holding copies of the example programs and database."""
    for source in EXAMPLES.glob("*.xml"):
        (tmp_path / source.name).write_bytes(source.read_bytes())
    return tmp_path
