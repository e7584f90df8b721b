"""MuJoCo mobile manipulator: scene (MJCF in code), wrist force/torque, whole-body control, camera.

    >>> from repertoire.world.manipulator import MobileManipulator
    >>> robot = MobileManipulator("door", seed=1)
    >>> obs = robot.reset()
    >>> obs = robot.step(np.array([0.05, 0, 0, 0, 0, 0]))   # tool twist, world frame

Importing this package picks the OpenGL backend for camera images before MuJoCo is loaded
(``MUJOCO_GL=egl`` when libEGL is found, else ``osmesa``; a value the user set is kept).
"""

import ctypes.util as _ctypes_util
import os as _os
import sys as _sys


def _choose_gl_backend() -> str | None:
    """MUJOCO_GL for headless images: egl if libEGL is present, else osmesa if libOSMesa is."""
    if _ctypes_util.find_library("EGL"):
        return "egl"
    if _ctypes_util.find_library("OSMesa"):
        return "osmesa"
    return None


if "mujoco" not in _sys.modules and not _os.environ.get("MUJOCO_GL"):
    _backend = _choose_gl_backend()
    if _backend:
        _os.environ["MUJOCO_GL"] = _backend

from repertoire.world.manipulator.observation import ManipObservation  # noqa: E402
from repertoire.world.manipulator.robot import MobileManipulator  # noqa: E402
from repertoire.world.manipulator.scene import TASKS, Scene, build_scene  # noqa: E402

__all__ = ["ManipObservation", "MobileManipulator", "Scene", "TASKS", "build_scene"]
