"""The room task's fixtures as MJCF: walls, a second table, a status button, photo boxes, a head.

    >>> layout = draw_layout("room", seed=2)     # scene.draw_layout calls draw_room
    >>> places(layout)["door"]                   # (x, y, yaw) to drive to, to see the door

For the paper's graphical-programming experiment (sort two objects into bins; check whether
the door is open and the status lamp lit) the robot works in a closed room (inner faces
``ROOM_X`` x ``ROOM_Y``): it starts facing the work table with its two bins (``scene.py``'s
table), the objects wait on a second table by the left wall (+y), and the door (``scene.py``'s
door with its latch) is in the right wall (-y), behind the robot's start, with a status button
beside its free edge. The door is out of the head camera's view from the start even at full
pan, so the robot must drive to see it.

Objects are boxes with a photograph on every face (``photos.py``); box-local axes: x across
(the width), y along (the length), z up. At yaw 0 a camera looking along +x sees the photo
upright on the top face with the photo's columns along the length (photo up = +x, right = -y).

The head is pan-tilt in this task only: a pan hinge (about the base z) and a tilt hinge (about
the camera's horizontal axis; positive looks down) at ``HEAD_PIVOT``, position-servoed, with a
zoom camera (``HEAD_FOVY``) on the tilt body. The robot's geoms are in group 1 (``childclass``
"robot"), everything else in group 0, so a laser that reads group 0 never sees the robot.
The randomised numbers (table, door, second table poses, parking slots) are drawn from the
layout's generator in the style of ``scene.draw_layout``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from repertoire.errors import ParameterError
from repertoire.world.manipulator.layout import GHOST as _GHOST
from repertoire.world.manipulator.layout import OBJECT as _OBJECT
from repertoire.world.manipulator.layout import STATIC as _STATIC
from repertoire.world.manipulator.layout import Layout, Placement, object_body
from repertoire.world.manipulator.layout import mjcf_numbers as _f
from repertoire.world.manipulator.layout import placed as _placed
from repertoire.world.manipulator.photos import DEFAULT_SIZE, ObjectSpec, texture_png

ROOM_X = (-3.0, 2.0)  # inner faces of the back and front walls [m]
ROOM_Y = (-2.2, 2.2)  # inner faces of the right and left walls [m]
WALL_HALF = 0.06  # half thickness, as the door frame's walls [m]
WALL_HEIGHT = 2.2  # [m]
DOOR_SIDE = 0.8  # the door frame's own wall on each side of the opening [m]
TABLE_TOP = 0.72  # both tables' top surface height [m]
TABLE2_HALF = (0.3, 0.5)  # second table half extents: local x (depth), y (length) [m]
# The arm moves alone in the room (no base motion while it works), so the work spot and the
# bins are where the arm reaches them with the tool pointing down: the work table stands
# TABLE_AHEAD in front of the robot's start, the object near its edge, the bins beside it.
TABLE_AHEAD = 0.86  # work table centre ahead of the start [m]
# the arm's home in the room: tool pointing down at about (0.40, 0.30, 1.0) m, left of the
# head camera's line of sight to the work spot, so the camera sees the table from the start
ARM_HOME = (0.713, -1.392, 0.93, 2.032, 1.571, -0.857)  # [rad]
WORK_SPOT = (-0.16, 0.0)  # nominal object position, work-table frame [m]
BINS = {"bin_left": (-0.18, 0.28), "bin_right": (-0.18, -0.28)}  # work-table frame [m]
BIN_HALF = 0.095  # inner half side of a bin [m]
BIN_WALL = 0.08  # bin wall height [m]
PARK_SLOTS = tuple((x, y) for x in (-0.12, 0.1) for y in (-0.36, -0.18, 0.0, 0.18, 0.36))
BUTTON_OFFSET = 0.25  # button beyond the door's free edge, along the wall [m]
BUTTON_HEIGHT = 1.2  # [m]
LAMP_LIT = (1.0, 0.85, 0.25, 1.0)
LAMP_UNLIT = (0.16, 0.14, 0.12, 1.0)
HEAD_PIVOT = (-0.2, -0.12, 1.48)  # pan and tilt axes cross here, base frame [m]: right of
# the mast, so the arm at home hides nothing around the work spot
HEAD_PAN_RANGE = (-1.0, 1.0)  # [rad]
HEAD_TILT_RANGE = (-0.4, 1.2)  # [rad], positive looks down
HEAD_IMAGE = (960, 720)  # width, height of the head camera's pictures (programs' captures) [px]
HAND_IMAGE = (640, 480)  # of the hand camera's
HEAD_FOVY = 32.0  # vertical field of view of the zoom head camera [deg]
HEAD_KP = 20.0  # head servo stiffness [N m / rad]
DOOR_STANDOFF = 1.6  # the "door" place: base centre this far from the door's wall [m]
TABLE_STANDOFF = 1.0  # the "table2" place: base centre this far from the table centre [m]
OBJECT_MASS = 0.15  # [kg]
MAX_OBJECTS = len(PARK_SLOTS)
ROBOT_GROUP = 1  # geom group of the robot's geoms
WORLD_GROUP = 0  # geom group of everything else


def _nominal_head() -> tuple[float, float]:
    """Pan and tilt that centre an object on the work spot of an undisturbed table [rad]."""
    px, py, pz = HEAD_PIVOT
    dx, dy = TABLE_AHEAD + WORK_SPOT[0] - px, WORK_SPOT[1] - py  # the table's nominal centre
    dz = pz - TABLE_TOP - 0.03  # to the middle of a 6 cm object
    return round(math.atan2(dy, dx), 3), round(math.atan2(dz, math.hypot(dx, dy)), 3)


HEAD_HOME = _nominal_head()  # pan, tilt at reset [rad]


def draw_room(rng: np.random.Generator, names: Sequence[str]) -> dict[str, Any]:
    """The room's randomised ``Layout`` fields, drawn from ``rng`` for objects ``names``."""
    if not 0 < len(names) <= MAX_OBJECTS:
        raise ParameterError(
            f"the room holds 1 to {MAX_OBJECTS} objects, got {len(names)}; pass fewer objects"
        )
    kwargs: dict[str, Any] = {"room": (*ROOM_X, *ROOM_Y)}
    kwargs["table"] = Placement(
        float(rng.uniform(TABLE_AHEAD - 0.025, TABLE_AHEAD + 0.025)),
        float(rng.uniform(-0.05, 0.05)),
        float(rng.uniform(-0.08, 0.08)),
    )
    width = float(rng.uniform(0.76, 0.86))
    kwargs["door_width"] = width
    # the door frame sits in the right wall, local x into the wall (-y world)
    kwargs["door"] = Placement(float(rng.uniform(-1.6, -1.0)), ROOM_Y[0], -math.pi / 2)
    kwargs["handle_height"] = float(rng.uniform(0.95, 1.08))
    kwargs["table2"] = Placement(
        float(rng.uniform(-0.6, 0.0)),
        ROOM_Y[1] - TABLE2_HALF[0] - float(rng.uniform(0.05, 0.15)),
        math.pi / 2 + float(rng.uniform(-0.08, 0.08)),
    )
    slots = rng.permutation(len(PARK_SLOTS))[: len(names)]
    kwargs["objects"] = {
        name: (
            PARK_SLOTS[k][0] + float(rng.uniform(-0.02, 0.02)),
            PARK_SLOTS[k][1] + float(rng.uniform(-0.02, 0.02)),
        )
        for name, k in zip(names, slots)
    }
    return kwargs


def places(layout: Layout) -> dict[str, tuple[float, float, float]]:
    """Base poses (x, y, yaw) a person drives to: facing the work table, the door and button,
    and the second table."""
    door, table2 = _placed(layout.door, "door"), _placed(layout.table2, "second table")
    along = (BUTTON_OFFSET + 0.06) / 2  # midway between the hinge and the button's far edge
    c, s = math.cos(door.yaw), math.sin(door.yaw)
    door_x = door.x - s * along - c * DOOR_STANDOFF
    door_y = door.y + c * along - s * DOOR_STANDOFF
    c, s = math.cos(table2.yaw), math.sin(table2.yaw)
    return {
        "table": (0.0, 0.0, 0.0),
        "door": (door_x, door_y, door.yaw),
        "table2": (table2.x - TABLE_STANDOFF * c, table2.y - TABLE_STANDOFF * s, table2.yaw),
    }


def parked_pose(layout: Layout, name: str, height: float) -> tuple[np.ndarray, float]:
    """Where object ``name`` of ``height`` [m] rests on the second table: the world position of
    its centre and its yaw (the photo upright seen from the "table2" place)."""
    table2 = _placed(layout.table2, "second table")
    lx, ly = layout.objects[name]
    xy = np.array([table2.x, table2.y]) + table2.rotation()[:2, :2] @ np.array([lx, ly])
    return np.array([xy[0], xy[1], TABLE_TOP + height / 2]), table2.yaw


def head_xml() -> str:
    """The pan-tilt head with its zoom camera, for the mobile base (replaces the fixed camera)."""
    lo, hi = HEAD_PAN_RANGE
    tlo, thi = HEAD_TILT_RANGE
    return f"""<body name="head_pan" pos="{_f(*HEAD_PIVOT)}" gravcomp="1">
    <joint name="head_pan" axis="0 0 1" range="{_f(lo, hi)}" damping="1" armature="0.005"/>
    <geom name="head_pan_g" type="cylinder" size="0.035 0.015" pos="-0.05 0 -0.03" mass="0.2"
          rgba="0.2 0.2 0.22 1" {_GHOST}/>
    <body name="head_tilt" gravcomp="1">
      <joint name="head_tilt" axis="0 1 0" range="{_f(tlo, thi)}" damping="1" armature="0.005"/>
      <geom name="head_tilt_g" type="box" size="0.03 0.07 0.025" pos="-0.04 0 0" mass="0.3"
            rgba="0.15 0.15 0.17 1" {_GHOST}/>
      <camera name="head" pos="0 0 0" xyaxes="0 -1 0 0 0 1" fovy="{HEAD_FOVY:g}"/>
    </body>
  </body>"""


def head_actuators() -> list[str]:
    """Position servos of the head's pan and tilt joints."""
    return [
        f'<position name="{joint}_act" joint="{joint}" kp="{HEAD_KP:g}" ctrlrange="{_f(*rng)}"/>'
        for joint, rng in (("head_pan", HEAD_PAN_RANGE), ("head_tilt", HEAD_TILT_RANGE))
    ]


def defaults_and_assets(names: Sequence[str]) -> str:
    """The room's <default> (robot geoms in their own group) and <asset> (photos, lamp) blocks;
    the photo of object ``name`` is the asset file ``obj_<name>.png`` (``texture_assets``)."""
    assets = []
    for name in names:
        body = object_body("room", name)
        assets.append(
            f'<texture name="{body}" type="2d" file="{body}.png"/>\n'
            f'    <material name="{body}" texture="{body}" specular="0.05" shininess="0.1"/>'
        )
    assets.append(f'<material name="lamp" rgba="{_f(*LAMP_UNLIT)}" emission="0" specular="0.3"/>')
    return f"""
  <default>
    <default class="robot">
      <geom group="{ROBOT_GROUP}"/>
    </default>
  </default>
  <asset>
    {(chr(10) + "    ").join(assets)}
  </asset>"""


def texture_assets(objects: Sequence[ObjectSpec]) -> dict[str, bytes]:
    """In-memory PNG files for ``from_xml_string(assets=...)``: one photo per object, turned so
    that MuJoCo's box mapping (texture right = +x, up = +y) puts photo up at +x, right at -y."""
    return {
        f"{object_body('room', spec.name)}.png": texture_png(np.rot90(spec.image, k=-1))
        for spec in objects
    }


def room_xml(layout: Layout, sizes: Mapping[str, tuple[float, float, float]]) -> str:
    """Walls (the right one open where the door frame stands: ``draw_room`` puts the door
    in it), second table, button, and the layout's objects, parked, at their ``sizes``
    (length, width, height; default ``photos.DEFAULT_SIZE``)."""
    x0, x1, y0, y1 = layout.room or (*ROOM_X, *ROOM_Y)
    door = _placed(layout.door, "door")
    gap = layout.door_width / 2 + DOOR_SIDE  # the door frame's half width along the wall
    t, h = WALL_HALF, WALL_HEIGHT / 2
    walls = [
        ("wall_front", (x1 + t, (y0 + y1) / 2), (t, (y1 - y0) / 2 + 2 * t)),
        ("wall_back", (x0 - t, (y0 + y1) / 2), (t, (y1 - y0) / 2 + 2 * t)),
        ("wall_left", ((x0 + x1) / 2, y1 + t), ((x1 - x0) / 2, t)),
        ("wall_right_back", ((x0 + door.x - gap) / 2, y0 - t), ((door.x - gap - x0) / 2, t)),
        ("wall_right_front", ((door.x + gap + x1) / 2, y0 - t), ((x1 - door.x - gap) / 2, t)),
    ]
    parts = [
        f'<geom name="{name}" type="box" size="{_f(hx, hy, h)}" pos="{_f(cx, cy, h)}" '
        f'rgba="0.85 0.82 0.75 1" {_GHOST}/>'
        for name, (cx, cy), (hx, hy) in walls
    ]
    parts.append(_table2_xml(_placed(layout.table2, "second table")))
    parts.append(_button_xml(door, layout.door_width))
    for name in layout.objects:
        length, width, height = sizes.get(name, DEFAULT_SIZE)
        pos, yaw = parked_pose(layout, name, height)
        body = object_body("room", name)
        parts.append(f"""
<body name="{body}" pos="{_f(*pos[:2], pos[2] + 0.001)}" euler="0 0 {yaw:.6f}">
  <freejoint name="{body}_free"/>
  <geom name="{body}_g" type="box" size="{_f(width / 2, length / 2, height / 2)}"
        mass="{OBJECT_MASS}" material="{body}" friction="0.9 0.01 0.0001" {_OBJECT}/>
</body>""")
    return "\n".join(parts)


def _table2_xml(p: Placement) -> str:
    """The second table, where objects are parked while not on the work table."""
    hx, hy = TABLE2_HALF
    return f"""
<body name="table2" pos="{_f(p.x, p.y, 0)}" euler="0 0 {p.yaw:.6f}">
  <geom name="table2_top" type="box" size="{_f(hx, hy)} 0.02" pos="0 0 {TABLE_TOP - 0.02:g}"
        rgba="0.62 0.5 0.38 1" {_STATIC}/>
  <geom name="table2_leg" type="box" size="{_f(hx - 0.08, hy - 0.08)} {(TABLE_TOP - 0.04) / 2:.4f}"
        pos="0 0 {(TABLE_TOP - 0.04) / 2:.4f}" rgba="0.45 0.36 0.28 1" {_GHOST}/>
</body>"""


def _button_xml(door: Placement, width: float) -> str:
    """The status button beside the door's free edge: a wall panel with a lamp (local x into
    the wall, as the door frame)."""
    c, s = math.cos(door.yaw), math.sin(door.yaw)
    along = width / 2 + BUTTON_OFFSET
    x, y = door.x - s * along, door.y + c * along
    return f"""
<body name="button" pos="{_f(x, y, BUTTON_HEIGHT)}" euler="0 0 {door.yaw:.6f}">
  <geom name="button_panel" type="box" size="0.01 0.06 0.09" pos="-0.01 0 0"
        rgba="0.92 0.92 0.9 1" {_GHOST}/>
  <geom name="lamp" type="cylinder" size="0.03 0.012" pos="-0.03 0 0.02" euler="0 1.5708 0"
        material="lamp" {_GHOST}/>
  <site name="lamp" pos="-0.042 0 0.02" size="0.005" rgba="1 1 1 0"/>
</body>"""
