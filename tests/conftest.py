"""Fixtures for every test folder: the shared real maps that CI places beside the clone."""

from pathlib import Path

import pytest

# Chooses MuJoCo's headless OpenGL backend (MUJOCO_GL) before any test module imports mujoco,
# which fixes the backend at its first import.
import repertoire.world.manipulator  # noqa: F401

SHARED_MAPS = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "maps"


@pytest.fixture
def shared_maps() -> Path:
    """../shared/data/maps beside the clone; tests that need it skip where it is not laid out."""
    if not SHARED_MAPS.is_dir():
        pytest.skip("../shared/data/maps is not beside the clone")
    return SHARED_MAPS
