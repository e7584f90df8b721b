"""The manipulation scene's shared vocabulary: tasks and their fixtures, where fixtures stand,
the randomised layout of one scene, and the MJCF collision classes.

``scene.py`` writes the MJCF of every task and ``room.py`` the room's own fixtures; both use
these, so they live here, below both.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from repertoire.errors import SceneError

TASKS: dict[str, tuple[str, ...]] = {
    "door": ("door",),
    "window": ("window",),
    "household": ("door", "window"),
    "table": ("table",),
    "room": ("door", "room"),  # work table, second table, door, button: room.py
}

# collision bits: 1 static world, 2 tool, 4 movable objects
STATIC = 'contype="1" conaffinity="6"'
TOOL = 'contype="2" conaffinity="1"'
OBJECT = 'contype="4" conaffinity="5"'
GHOST = 'contype="0" conaffinity="0"'


@dataclass(frozen=True)
class Placement:
    """A fixture's pose on the floor: position x, y [m] and yaw [rad] of its local frame."""

    x: float
    y: float
    yaw: float

    def rotation(self) -> np.ndarray:
        """World <- local rotation about z."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


@dataclass(frozen=True)
class Layout:
    """The randomized numbers of one scene; fixtures absent from the task are None."""

    seed: int
    door: Placement | None = None  # local x into the wall, hinge at local y = -width/2
    door_width: float = 0.8
    handle_height: float = 1.0
    window: Placement | None = None  # local x into the wall, pane centred on the origin
    window_height: float = 1.15  # pane centre height [m]
    table: Placement | None = None  # table centre, local x away from the robot
    objects: dict[str, tuple[float, float]] = field(default_factory=dict)  # table-local x, y
    # (room: parking spots, second-table-local x, y)
    room: tuple[float, float, float, float] | None = None  # inner walls x0, x1, y0, y1 [m]
    table2: Placement | None = None  # room: second table centre, local x toward its wall


def placed(placement: Placement | None, fixture: str) -> Placement:
    """A fixture's placement, or SceneError when the layout was drawn for a task without it."""
    if placement is None:
        raise SceneError(
            f"the layout has no {fixture}; draw it for a task with one (draw_layout(task, seed))"
        )
    return placement


def mjcf_numbers(*values: float) -> str:
    """MJCF number list."""
    return " ".join(f"{v:.6g}" for v in values)


def object_body(task: str, name: str) -> str:
    """The MJCF body name of table object ``name`` (the room prefixes its objects' names)."""
    return f"obj_{name}" if "room" in TASKS.get(task, ()) else name
