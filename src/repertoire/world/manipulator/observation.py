"""The mobile manipulator's sensor snapshot and its one-step action (pure NumPy, no MuJoCo).

    >>> obs = robot.reset(seed=3)
    >>> obs = robot.step(ManipAction(np.zeros(6), gripper=1.0))     # hold still, gripper open
    >>> obs.wrench[:3]            # force the environment exerts on the tool, tool frame [N]
    >>> obs.task["door.angle"]    # how far the door is open [rad]
    >>> fixture(obs.fixtures, "handle.grasp_pos")   # where the lever is grasped, world [m]

Frames: world is z up; the tool frame has z along the approach direction (out of the flange,
between the fingers), y along the finger opening, x = y cross z. Twists are
``(vx, vy, vz, wx, wy, wz)`` of the tool site in the world frame; wrenches are
``(fx, fy, fz, tx, ty, tz)`` in the tool frame about the tool site (the hand wrench of an
action is in the world frame).

``ManipObservation.fixtures`` is what a person sees of the room, the same JSON-ready dict as
``MobileManipulator.fixtures()`` (the recorder stores it in the demonstration metadata), with
one entry per fixture the scene has::

    handle   grasp_pos (3,), grasp_rot (3, 3) world <- tool pose that grasps the lever,
             pivot (3,), axis (3,) of the lever's hinge (turning it down is positive about it)
    door     hinge (3,) a point on the hinge axis, axis (3,) (opening is positive about it)
    window   centre (3,), normal (3,) toward the robot, half (2,) extents [m] and
             tangents (2, 3) of the wipe region
    sponge   half: the sponge's half side [m] (scenes with a window)
    objects  name -> (3,) grasp point of each table object
    places   (room) table, door, table2 -> (3,) base pose x, y [m], yaw [rad] to drive to
    button   (room) pos (3,) of the status lamp, normal (3,) out of its wall into the room
    bins     (room) bin_left, bin_right -> (3,) centre of the bin's floor
    room     (room) x (2,), y (2,): the inner wall faces [m]

``ManipAction.base`` drives the base directly ((vx, vy, wz) in the base frame; the arm holds
still) and ``ManipAction.head`` points the room task's pan-tilt head; ``ManipObservation.head``
reads it back (pan, tilt [rad]; zeros without a pan-tilt head).

Everything here is importable without MuJoCo, so teachers, behaviors and learners can use it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from repertoire.errors import ParameterError
from repertoire.world.geometry import from_frame, to_frame

#: which task to pick when a fixture is missing, for the error message
_FIXTURE_TASKS = {
    "handle": "door or household",
    "door": "door or household",
    "window": "window or household",
    "sponge": "window or household",
    "objects": "table or room",
    "places": "room",
    "button": "room",
    "bins": "room",
    "room": "room",
}


@dataclass(frozen=True, eq=False)
class ManipObservation:
    """One synchronous reading of the manipulator's sensors at time ``t``."""

    t: float  # simulation time [s]
    dt: float  # control period: time to the next observation [s]
    ee_pos: np.ndarray  # (3,) tool-site position, world frame [m]
    ee_quat: np.ndarray  # (4,) w, x, y, z of world <- tool
    ee_rot: np.ndarray  # (3, 3) world <- tool
    ee_twist: np.ndarray  # (6,) measured tool-site twist, world frame [m/s, rad/s]
    wrench: np.ndarray  # (6,) external wrench ON the tool, tool frame [N, N m];
    # tool gravity and inertia removed, zero when untouched
    joints: np.ndarray  # (6,) arm joint angles [rad]
    base: np.ndarray  # (3,) base x, y [m], yaw [rad]
    gripper: float  # finger opening in [0, 1], 1 = open
    grasped: str | None  # what is held ("handle", an object name) or None
    task: dict[str, float] = field(default_factory=dict)  # door.angle, handle.angle [rad],
    # window.wiped [0, 1], door.latched
    fixtures: dict[str, Any] = field(default_factory=dict)  # what a person sees of the room
    # now (module docstring), JSON-ready
    head: np.ndarray = field(default_factory=lambda: np.zeros(2))  # (2,) head pan, tilt
    # [rad] (room task; zeros without a pan-tilt head)

    def wrench_world(self) -> np.ndarray:
        """The wrench rotated into the world frame (still about the tool site)."""
        return from_frame(self.wrench, self.ee_rot)

    def twist_tool(self) -> np.ndarray:
        """The measured twist rotated into the tool frame."""
        return to_frame(self.ee_twist, self.ee_rot)


@dataclass(frozen=True, eq=False)
class ManipAction:
    """One control step's command to the manipulator, and what the teacher did, for the log.

    The robot tracks ``twist``, moves the fingers to ``gripper`` and applies ``hand_force`` to
    the tool; ``label`` and ``operator`` are not acted on, a recorder logs them (``label`` and
    ``cmd.*``). Arrays are converted to float and checked on construction.
    """

    twist: np.ndarray  # (6,) tool twist to track, world frame, already
    # fused (behavior + operator) [m/s, rad/s]
    gripper: float | None = None  # finger opening: 1 open, 0 closed, None unchanged
    hand_force: np.ndarray | None = None  # (6,) wrench a person's hand puts on the tool
    # (fx..tz) about the tool site, world frame
    # [N, N m]; None: nobody touches the tool
    label: str | None = None  # the behavior the teacher selected (logged)
    operator: np.ndarray | None = None  # (6,) raw operator (spacemouse) twist, world
    # frame (logged as cmd.*); None: no operator
    head: tuple[float, float] | None = None  # pan, tilt targets of the pan-tilt head [rad]
    # (room task; clipped to the joint ranges); None: unchanged
    base: np.ndarray | None = None  # (3,) vx, vy [m/s], wz [rad/s] of the base, base
    # frame; given: the base follows it (within the
    # speed limits), the arm holds still and twist
    # is ignored; None: whole-body twist tracking

    def __post_init__(self) -> None:
        object.__setattr__(self, "twist", _six(self.twist, "twist", "vx, vy, vz, wx, wy, wz"))
        if self.hand_force is not None:
            object.__setattr__(
                self, "hand_force", _six(self.hand_force, "hand force", "fx, fy, fz, tx, ty, tz")
            )
        if self.operator is not None:
            object.__setattr__(
                self, "operator", _six(self.operator, "operator twist", "vx, vy, vz, wx, wy, wz")
            )
        if self.head is not None:
            head = np.asarray(self.head, dtype=float)
            if head.shape != (2,) or not np.isfinite(head).all():
                raise ParameterError(
                    f"a head command is 2 finite angles (pan, tilt) [rad], got "
                    f"{head.shape} {head if head.size <= 2 else ''}"
                )
            object.__setattr__(self, "head", (float(head[0]), float(head[1])))
        if self.base is not None:
            base = np.asarray(self.base, dtype=float)
            if base.shape != (3,) or not np.isfinite(base).all():
                raise ParameterError(
                    f"a base command is 3 finite numbers (vx, vy, wz), base frame, got "
                    f"{base.shape} {base if base.size <= 3 else ''}"
                )
            object.__setattr__(self, "base", base)
        if self.gripper is not None and not (
            isinstance(self.gripper, int | float | np.floating) and math.isfinite(self.gripper)
        ):
            raise ParameterError(
                f"the gripper command must be a number in [0, 1] (1 open) or "
                f"None, got {self.gripper!r}"
            )


def _six(values: Any, what: str, axes: str) -> np.ndarray:
    """``values`` as a (6,) float array, or ParameterError naming the axes."""
    array = np.asarray(values, dtype=float)
    if array.shape != (6,) or not np.isfinite(array).all():
        raise ParameterError(
            f"a {what} is 6 finite numbers ({axes}), world frame; got "
            f"{array.shape} {array if array.size <= 6 else ''}"
        )
    return array


def fixture(fixtures: Mapping[str, Any], path: str) -> np.ndarray:
    """The array at ``path`` ("handle.grasp_rot", "door.hinge", "window.normal", ...) of a
    fixtures dict, or ParameterError naming the tasks whose scene has that fixture."""
    name, _, key = path.partition(".")
    entry = fixtures.get(name)
    if entry is None:
        raise ParameterError(
            f"the scene has no {name} (it shows: "
            f"{', '.join(sorted(fixtures)) or 'nothing'}); use a task with one "
            f"({_FIXTURE_TASKS.get(name, 'see scene.TASKS')})"
        )
    if key not in entry:
        raise ParameterError(
            f"the {name} fixture has no {key!r}; it has {', '.join(sorted(entry))}"
        )
    return np.asarray(entry[key], dtype=float)
