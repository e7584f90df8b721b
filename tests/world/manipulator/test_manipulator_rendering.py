"""Head and wrist camera images through EGL/OSMesa, and the error when no backend exists."""

import mujoco
import numpy as np
import pytest

from repertoire.errors import ParameterError, RenderingError, UnknownNameError
from repertoire.world.manipulator import ManipAction, MobileManipulator


@pytest.fixture(scope="module")
def robot() -> MobileManipulator:
    """A household robot; skips the module when no OpenGL backend works here."""
    robot = MobileManipulator("household", seed=1)
    try:
        robot.render("head", 64, 48)
    except RenderingError as exc:
        pytest.skip(f"no OpenGL backend for MuJoCo: {exc}")
    return robot


@pytest.mark.parametrize("camera", ["head", "wrist"])
def test_cameras_give_non_empty_images(robot, camera):
    image = robot.render(camera, width=160, height=120)
    assert image.shape == (120, 160, 3) and image.dtype == np.uint8
    assert image.std() > 5.0  # not a blank frame


def test_bad_camera_and_size(robot):
    with pytest.raises(UnknownNameError, match="head"):
        robot.render("tail")
    with pytest.raises(ParameterError):
        robot.render("head", width=5000, height=10)


def test_missing_backend_names_the_debian_packages(monkeypatch):
    def broken(*args, **kwargs):
        raise ImportError("libEGL.so.1: cannot open shared object file")

    monkeypatch.setattr(mujoco, "Renderer", broken)
    robot = MobileManipulator("door", seed=0)
    with pytest.raises(RenderingError, match="libegl1") as info:
        robot.render("head")
    assert "osmesa" in str(info.value).lower() and "\n" not in str(info.value)
    assert np.all(np.isfinite(robot.step(ManipAction(np.zeros(6))).wrench))  # physics works
