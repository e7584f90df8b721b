"""MuJoCo mobile manipulator: scene (MJCF in code), wrist force/torque, whole-body control, camera.

    >>> from repertoire.world.manipulator import ManipAction, MobileManipulator
    >>> robot = MobileManipulator("door")
    >>> obs = robot.reset(seed=1)
    >>> obs = robot.step(ManipAction(np.array([0.05, 0, 0, 0, 0, 0])))   # tool twist, world frame

Importing this package picks the OpenGL backend for camera images before MuJoCo is loaded
(``MUJOCO_GL=egl`` when libEGL is found, else ``osmesa``; a value the user set is kept). MuJoCo
itself loads only with the simulator (``robot``, ``scene``, ``rendering``): ``observation`` and
``control`` are pure NumPy, so teachers and learners import them without it.
"""

import ctypes.util as _ctypes_util
import os as _os
import sys as _sys
from typing import TYPE_CHECKING as _TYPE_CHECKING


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

from repertoire.world.manipulator.observation import (  # noqa: E402
    ManipAction,
    ManipObservation,
    fixture,
)

if _TYPE_CHECKING:
    from repertoire.world.manipulator.robot import MobileManipulator
    from repertoire.world.manipulator.scene import TASKS, Scene, build_scene

_LAZY = {"MobileManipulator": "robot", "Scene": "scene", "TASKS": "scene", "build_scene": "scene"}


def __getattr__(name: str) -> object:
    """The simulator's names, imported (with MuJoCo) on first use."""
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(f"{__name__}.{_LAZY[name]}"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = [
    "TASKS",
    "ManipAction",
    "ManipObservation",
    "MobileManipulator",
    "Scene",
    "build_scene",
    "fixture",
]
