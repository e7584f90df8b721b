"""Which robot a program runs on, and what "do nothing this step" means for it.

Primitives declare the robot they need (``mobile`` or ``manipulator``); the executor asks
``robot_kind`` of the robot it was given and refuses a program whose primitives need another,
before it moves anything.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from repertoire.errors import ParameterError
from repertoire.programs.actions import MANIPULATOR, MOBILE


def robot_kind(robot: Any) -> str:
    """``mobile`` for the differential-drive robot, ``manipulator`` for the mobile manipulator."""
    from repertoire.world.mobile import DiffDriveRobot

    if isinstance(robot, DiffDriveRobot):
        return MOBILE
    if type(robot).__name__ == "MobileManipulator":
        return MANIPULATOR
    kind = getattr(robot, "kind", None)
    if kind in (MOBILE, MANIPULATOR):
        return str(kind)
    raise ParameterError(
        f"{type(robot).__name__} is neither the mobile robot nor the manipulator; give it a "
        "kind attribute ('mobile' or 'manipulator')"
    )


def idle_action(robot: Any) -> Any:
    """The action that holds the robot still for one step."""
    if robot_kind(robot) == MOBILE:
        from repertoire.world.observation import Command

        return Command(0.0, 0.0)
    from repertoire.world.manipulator.observation import ManipAction

    return ManipAction(twist=np.zeros(6))
