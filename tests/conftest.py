"""Fixtures for every test folder: the shared real maps that CI places beside the clone."""

from pathlib import Path

import pytest

import repertoire as rp

# Chooses MuJoCo's headless OpenGL backend (MUJOCO_GL) before any test module imports mujoco,
# which fixes the backend at its first import.
import repertoire.world.manipulator

SHARED_MAPS = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "maps"


@pytest.fixture
def shared_maps() -> Path:
    """../shared/data/maps beside the clone; tests that need it skip where it is not laid out."""
    if not SHARED_MAPS.is_dir():
        pytest.skip("../shared/data/maps is not beside the clone")
    return SHARED_MAPS


@pytest.fixture(scope="session")
def drives(tmp_path_factory) -> dict[str, Path]:
    """Two keep-left drives from the start of two-corridors (programs tests): short and long."""
    folder = tmp_path_factory.mktemp("drives")
    out = {}
    for name, steps in (("near", 150), ("far", 300)):
        run = rp.record_nav("two-corridors", "keep-left", steps=steps, seed=1)
        out[name] = run.demonstration.write(folder / f"{name}.parquet")
    return out
