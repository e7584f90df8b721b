"""The manipulation scene as MJCF written in code: mobile base, UR5-like arm, door, window, table.

    >>> scene = build_scene("door", seed=3)
    >>> scene.layout.handle_height, scene.model.nq
    >>> build_scene("household", seed=0).tasks       # ("door", "window")
    >>> build_scene("room", seed=1, objects=[parse_object("rice=coffee")])   # photo boxes

Everything is drawn from primitives (boxes, capsules, cylinders); nothing is loaded from disk
(the room task's photo textures are passed to MuJoCo as in-memory PNG assets, ``room.py``).
The robot stands at the world origin facing +x. A seed draws the layout (door frame position
and yaw, door width, handle height, window position, table and object placement) from one
``numpy.random.Generator``; the same seed always gives the same model.

Contacts are kept few on purpose (physics runs at 500 Hz or more): the base, the arm links and
the door are ghosts that collide with nothing; only the tool's fingers and sponge touch the
static world (window pane, table top, bins, floor), and the table objects touch the static world
and each other. The handle and objects are held through weld equality constraints switched on
at run time (see ``robot.py``), not through finger contacts.

Arm: UR5 Denavit-Hartenberg kinematics (d1=0.089159, a2=-0.425, a3=-0.39225, d4=0.10915,
d5=0.09465, d6=0.0823), UR5 link masses, joint limits, armature and damping; the links are
gravity compensated (``gravcomp``), as the UR controller does.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import mujoco
import numpy as np

from repertoire.errors import ParameterError, SceneError, UnknownNameError
from repertoire.world.manipulator.layout import (
    GHOST,
    OBJECT,
    STATIC,
    TASKS,
    TOOL,
    Layout,
    Placement,
    mjcf_numbers,
    object_body,
    placed,
)

if TYPE_CHECKING:
    from repertoire.world.manipulator.photos import ObjectSpec

log = logging.getLogger(__name__)

# collision bits: 1 static world, 2 tool, 4 movable objects (layout.py)
_STATIC, _TOOL, _OBJECT, _GHOST = STATIC, TOOL, OBJECT, GHOST
_f, _placed = mjcf_numbers, placed

# UR5 Denavit-Hartenberg parameters (a, d, alpha) and per-link data
UR5_DH: tuple[tuple[float, float, float], ...] = (
    (0.0, 0.089159, math.pi / 2),
    (-0.425, 0.0, 0.0),
    (-0.39225, 0.0, 0.0),
    (0.0, 0.10915, math.pi / 2),
    (0.0, 0.09465, -math.pi / 2),
    (0.0, 0.0823, 0.0),
)
UR5_MASS = (3.7, 8.393, 2.275, 1.219, 1.219, 0.1879)  # [kg]
UR5_RANGE = (
    (-2 * math.pi, 2 * math.pi),
    (-2 * math.pi, 2 * math.pi),
    (-math.pi, math.pi),
    (-2 * math.pi, 2 * math.pi),
    (-2 * math.pi, 2 * math.pi),
    (-2 * math.pi, 2 * math.pi),
)
UR5_ARMATURE = (0.1, 0.1, 0.1, 0.04, 0.04, 0.04)  # reflected rotor inertia [kg m2]
UR5_DAMPING = (2.0, 2.0, 2.0, 0.5, 0.5, 0.5)  # [N m s / rad]
ARM_KP = (3000.0, 3000.0, 2000.0, 500.0, 500.0, 300.0)  # servo stiffness [N m / rad]
ARM_KV = (200.0, 200.0, 120.0, 12.0, 12.0, 8.0)  # servo damping [N m s / rad]
ARM_HOME = (0.0, -1.9, 1.9, 0.0, 1.5708, 0.0)  # tool forward, horizontal [rad]
ARM_NAMES = ("shoulder_pan", "shoulder_lift", "elbow", "wrist_1", "wrist_2", "wrist_3")
BASE_NAMES = ("base_x", "base_y", "base_yaw")
ARM_MOUNT = (0.22, 0.0, 0.55)  # arm base on the mobile base [m]
TOOL_SITE_Z = 0.15  # tool site (between the fingertips) beyond the flange [m]
SPONGE_REACH = 0.035  # sponge face beyond the tool site, along tool z [m]
SPONGE_HALF = 0.035  # sponge half side [m]
FINGER_TRAVEL = 0.04  # each finger's stroke [m]
GRASPABLE_OBJECTS = ("red_box", "green_cylinder", "blue_box")


@dataclass
class Scene:
    """A compiled scene: the MuJoCo model, its randomized layout and the ids the robot needs."""

    task: str
    layout: Layout
    model: mujoco.MjModel
    xml: str
    tasks: tuple[str, ...]
    ids: dict[str, int]  # named ids (bodies, sites, joints, geoms, eqs)
    arm_qpos: np.ndarray  # (6,) qpos addresses of the arm joints
    arm_dof: np.ndarray  # (6,) dof addresses of the arm joints
    base_qpos: np.ndarray  # (3,) qpos addresses of base x, y, yaw
    base_dof: np.ndarray  # (3,) dof addresses of base x, y, yaw
    tool_bodies: np.ndarray  # bodies of the tool subtree (behind the F/T sensor)
    grasp_eq: dict[str, int]  # weld equality per graspable thing
    wipe_half: tuple[float, float] = (0.25, 0.2)  # wipe region half extents on the pane [m]
    objects: tuple[ObjectSpec, ...] = ()  # room: the photo boxes
    assets: dict[str, bytes] = field(default_factory=dict)  # in-memory files the MJCF names

    @property
    def body_dof(self) -> np.ndarray:
        """The 9 whole-body dofs the controller drives: base x, y, yaw, then the 6 arm joints."""
        return np.concatenate((self.base_dof, self.arm_dof))


def draw_layout(task: str, seed: int, objects: Sequence[str] | None = None) -> Layout:
    """Draw the fixtures' randomized poses for ``task`` from ``seed``; ``objects`` names the
    room task's objects (None: ``photos.DEFAULT_OBJECTS``), other tasks take none."""
    fixtures = _task_fixtures(task)
    rng = np.random.default_rng(seed)
    kwargs: dict = {"seed": int(seed)}
    if "room" in fixtures:
        from repertoire.world.manipulator import photos, room

        names = list(photos.DEFAULT_OBJECTS) if objects is None else list(objects)
        return Layout(**kwargs, **room.draw_room(rng, names))
    if objects is not None:
        raise ParameterError(
            f"the {task!r} task has fixed objects; pass objects only to the room task"
        )
    if "door" in fixtures:
        kwargs["door_width"] = float(rng.uniform(0.76, 0.86))
        # door plane about 0.95 m ahead; the handle (near the free edge) lands in front of the arm
        yaw = float(rng.uniform(-0.12, 0.12))
        lateral = float(rng.uniform(-0.08, 0.08)) - kwargs["door_width"] / 2 + 0.08
        kwargs["door"] = Placement(float(rng.uniform(0.90, 1.00)), lateral, yaw)
        kwargs["handle_height"] = float(rng.uniform(0.95, 1.08))
    if "window" in fixtures:
        y0 = 1.5 if "door" in fixtures else 0.0
        kwargs["window"] = Placement(
            float(rng.uniform(0.86, 0.96)),
            y0 + float(rng.uniform(-0.08, 0.08)),
            float(rng.uniform(-0.12, 0.12)),
        )
        kwargs["window_height"] = float(rng.uniform(1.0, 1.15))
    if "table" in fixtures:
        kwargs["table"] = Placement(
            float(rng.uniform(0.95, 1.05)),
            float(rng.uniform(-0.05, 0.05)),
            float(rng.uniform(-0.08, 0.08)),
        )
        spots: dict[str, tuple[float, float]] = {}
        slots = rng.permutation(np.linspace(-0.18, 0.18, 4))[: len(GRASPABLE_OBJECTS)]
        for name, y in zip(GRASPABLE_OBJECTS, slots):
            spots[name] = (float(rng.uniform(-0.22, -0.05)), float(y + rng.uniform(-0.02, 0.02)))
        kwargs["objects"] = spots
    return Layout(**kwargs)


def build_scene(
    task: str = "door", seed: int = 0, objects: Sequence[ObjectSpec] | None = None
) -> Scene:
    """Draw a layout for ``task`` from ``seed``, write its MJCF and compile it.

    ``objects`` are the room task's photo boxes (None: ``photos.default_objects()``); other
    tasks have fixed objects and reject them.
    """
    specs: tuple[ObjectSpec, ...] = ()
    assets: dict[str, bytes] = {}
    if "room" in _task_fixtures(task):
        from repertoire.world.manipulator import photos, room

        specs = tuple(photos.default_objects() if objects is None else objects)
        _check_objects(specs)
        layout = draw_layout(task, seed, [o.name for o in specs])
        xml = scene_xml(task, layout, objects=specs)
        assets = room.texture_assets(specs)
    else:
        if objects is not None:
            raise ParameterError(
                f"the {task!r} task has fixed objects; pass objects only to the room task"
            )
        layout = draw_layout(task, seed)
        xml = scene_xml(task, layout)
    try:
        model = mujoco.MjModel.from_xml_string(xml, assets)
    except ValueError as exc:  # MuJoCo reports compile errors as ValueError
        first = str(exc).splitlines()[0]
        raise SceneError(
            f"the {task!r} scene (seed {seed}) failed to compile: {first}; check "
            "the MJCF written by scene_xml"
        ) from exc
    scene = _index(task, layout, model, xml)
    scene.objects, scene.assets = specs, assets
    return scene


def _check_objects(specs: Sequence[ObjectSpec]) -> None:
    """ParameterError unless ``specs`` are ObjectSpecs with unique names, none "handle"."""
    from repertoire.world.manipulator.photos import ObjectSpec

    names: list[str] = []
    for spec in specs:
        if not isinstance(spec, ObjectSpec):
            raise ParameterError(
                f"objects must be ObjectSpecs, got {type(spec).__name__}; make them with "
                "photos.parse_object('rice=coffee') or ObjectSpec(name, image)"
            )
        if spec.name in names or spec.name == "handle":
            raise ParameterError(
                f"object name {spec.name!r} is "
                f"{'taken by the door handle' if spec.name == 'handle' else 'given twice'}; "
                "give every object its own name"
            )
        names.append(spec.name)


def _task_fixtures(task: str) -> tuple[str, ...]:
    """The fixtures of a task, or UnknownNameError listing the tasks."""
    if task not in TASKS:
        raise UnknownNameError(
            f"unknown manipulator task {task!r}; choose one of {', '.join(TASKS)}"
        )
    return TASKS[task]


def _arm_xml(sponge: bool) -> str:
    """The UR5 chain from the DH table, the F/T flange, gripper, sponge and wrist camera."""
    lines: list[str] = []
    closers = 0
    for i, ((a, d, alpha), mass) in enumerate(zip(UR5_DH, UR5_MASS)):
        name = ARM_NAMES[i]
        lo, hi = UR5_RANGE[i]
        radius = 0.06 if i < 3 else 0.045
        lines.append(f'<body name="{name}_link" gravcomp="1">')
        lines.append(
            f'<joint name="{name}" axis="0 0 1" range="{_f(lo, hi)}" '
            f'armature="{UR5_ARMATURE[i]}" damping="{UR5_DAMPING[i]}"/>'
        )
        segs: list[tuple[tuple[float, ...], tuple[float, ...]]] = []
        if abs(d) > 1e-9:
            segs.append(((0, 0, 0), (0, 0, d)))
        if abs(a) > 1e-9:
            segs.append(((0, 0, d), (a, 0, d)))
        if not segs:
            segs.append(((0, 0, -0.02), (0, 0, 0.02)))
        per = mass / len(segs)
        for k, (p0, p1) in enumerate(segs):
            lines.append(
                f'<geom name="{name}_g{k}" type="capsule" fromto="{_f(*p0, *p1)}" '
                f'size="{radius}" mass="{per:.4f}" rgba="0.55 0.6 0.68 1" {_GHOST}/>'
            )
        if i < 5:
            quat = (math.cos(alpha / 2), math.sin(alpha / 2), 0.0, 0.0)
        else:
            quat = (1.0, 0.0, 0.0, 0.0)
        lines.append(f'<frame pos="{_f(a, 0, d)}" quat="{_f(*quat)}">')
        closers += 1
    # flange: the F/T sensor sits between wrist_3 and the tool body
    tool = [
        '<body name="tool" gravcomp="1">',
        '<site name="ft" size="0.01" rgba="1 0.6 0 1"/>',
        '<geom name="ft_body" type="cylinder" size="0.04 0.015" pos="0 0 0.015" mass="0.3" '
        f'rgba="0.2 0.2 0.2 1" {_GHOST}/>',
        '<geom name="palm" type="box" size="0.04 0.07 0.03" pos="0 0 0.06" mass="0.6" '
        f'rgba="0.25 0.25 0.3 1" {_GHOST}/>',
        f'<site name="tool_site" pos="0 0 {TOOL_SITE_Z}" size="0.008" rgba="0 1 0 1"/>',
        '<camera name="wrist" pos="0.06 0 0.06" xyaxes="1 0 0 0 -1 0" fovy="70"/>',
    ]
    for side, sign in (("left", 1.0), ("right", -1.0)):
        tool += [
            f'<body name="finger_{side}" pos="0 {sign * 0.012:.4f} 0.09" gravcomp="1">',
            f'<joint name="finger_{side}" type="slide" axis="0 {sign:.0f} 0" '
            f'range="0 {FINGER_TRAVEL}" damping="5" armature="0.01"/>',
            f'<geom name="finger_{side}_g" type="box" size="0.012 0.006 0.035" '
            f'pos="0 {sign * 0.006:.4f} 0.035" mass="0.05" rgba="0.3 0.3 0.35 1" {_TOOL}/>',
            "</body>",
        ]
    if sponge:
        c = TOOL_SITE_Z + SPONGE_REACH / 2
        tool.append(
            f'<geom name="sponge" type="box" size="{SPONGE_HALF} {SPONGE_HALF} '
            f'{SPONGE_REACH / 2:.4f}" pos="0 0 {c:.4f}" mass="0.03" '
            f'rgba="0.95 0.85 0.2 1" friction="0.4 0.005 0.0001" '
            f'solref="0.02 1" solimp="0.9 0.95 0.005" {_TOOL}/>'
        )
    tool.append("</body>")
    lines += tool
    lines += ["</frame>\n</body>"] * closers
    return "\n".join(lines)


def _base_xml(sponge: bool, head: str | None = None) -> str:
    """The mobile base on planar x, y, yaw joints, with the head camera and the arm.

    ``head`` replaces the fixed head camera (the room task's pan-tilt head) and puts the
    robot's geoms in the "robot" default class; None gives the other tasks' base unchanged.
    """
    mx, my, mz = ARM_MOUNT
    robot_class = "" if head is None else ' childclass="robot"'
    if head is None:
        head = '<camera name="head" pos="-0.2 0 1.45" xyaxes="0 -1 0 0.5 0 0.866" fovy="70"/>'
    return f"""
<body name="base" pos="0 0 0"{robot_class}>
  <joint name="base_x" type="slide" axis="1 0 0" damping="50"/>
  <joint name="base_y" type="slide" axis="0 1 0" damping="50"/>
  <joint name="base_yaw" type="hinge" axis="0 0 1" damping="20"/>
  <geom name="base_box" type="box" size="0.32 0.26 0.25" pos="0 0 0.27" mass="60"
        rgba="0.3 0.35 0.45 1" {_GHOST}/>
  <geom name="mast" type="box" size="0.03 0.03 0.45" pos="-0.2 0 0.97" mass="3"
        rgba="0.3 0.3 0.3 1" {_GHOST}/>
  {head}
  <body name="arm_base" pos="{_f(mx, my, mz)}" quat="0 0 0 1">
    <geom name="arm_base_g" type="cylinder" size="0.07 0.02" pos="0 0 0.02" mass="4"
          rgba="0.5 0.5 0.55 1" {_GHOST}/>
    {_arm_xml(sponge)}
  </body>
</body>"""


def _door_xml(layout: Layout) -> str:
    """A door in a wall: damped hinge with limits, spring-loaded lever handle, latch equality."""
    p = _placed(layout.door, "door")
    w = layout.door_width
    h = layout.handle_height
    hy = w - 0.08  # handle pivot along the door from the hinge [m]
    return f"""
<body name="door_frame" pos="{_f(p.x, p.y, 0)}" euler="0 0 {p.yaw:.6f}">
  <geom name="wall_hinge_side" type="box" size="0.06 0.4 1.1" pos="0.06 {-w / 2 - 0.4:.4f} 1.1"
        rgba="0.85 0.82 0.75 1" {_GHOST}/>
  <geom name="wall_free_side" type="box" size="0.06 0.4 1.1" pos="0.06 {w / 2 + 0.4:.4f} 1.1"
        rgba="0.85 0.82 0.75 1" {_GHOST}/>
  <geom name="wall_top" type="box" size="0.06 {w / 2 + 0.8:.4f} 0.1" pos="0.06 0 2.1"
        rgba="0.85 0.82 0.75 1" {_GHOST}/>
  <body name="door" pos="0 {-w / 2:.4f} 0">
    <joint name="door_hinge" axis="0 0 1" range="0 1.6" damping="8" frictionloss="0.5"
           armature="0.05"/>
    <geom name="door_panel" type="box" size="0.02 {w / 2 - 0.005:.4f} 0.99"
          pos="0.02 {w / 2:.4f} 1.0" mass="15" rgba="0.6 0.4 0.25 1" {_GHOST}/>
    <geom name="handle_rose" type="cylinder" size="0.025 0.03" pos="-0.03 {hy:.4f} {h:.4f}"
          euler="0 1.5708 0" mass="0.1" rgba="0.75 0.75 0.78 1" {_GHOST}/>
    <body name="handle" pos="-0.065 {hy:.4f} {h:.4f}" gravcomp="1">
      <joint name="handle_hinge" axis="1 0 0" range="0 0.9" stiffness="3" springref="-0.3"
             damping="0.05" armature="0.002"/>
      <geom name="handle_lever" type="capsule" fromto="0 0 0 0 -0.12 0" size="0.011"
            mass="0.15" rgba="0.8 0.8 0.82 1" {_GHOST}/>
      <site name="handle_grasp" pos="0 0 0" xyaxes="0 1 0 0 0 1" size="0.01" rgba="1 0 0 1"/>
    </body>
  </body>
</body>"""


def _window_xml(layout: Layout, half: tuple[float, float]) -> str:
    """A window in a wall: a static pane with the wipe region marked on it."""
    p = _placed(layout.window, "window")
    hz = layout.window_height
    return f"""
<body name="window" pos="{_f(p.x, p.y, 0)}" euler="0 0 {p.yaw:.6f}">
  <geom name="window_wall_low" type="box" size="0.06 0.6 {(hz - 0.34) / 2:.4f}"
        pos="0.08 0 {(hz - 0.34) / 2:.4f}" rgba="0.85 0.82 0.75 1" {_GHOST}/>
  <geom name="window_frame" type="box" size="0.03 0.38 0.33" pos="0.045 0 {hz:.4f}"
        rgba="0.9 0.9 0.92 1" {_GHOST}/>
  <geom name="pane" type="box" size="0.005 0.35 0.3" pos="0.005 0 {hz:.4f}"
        rgba="0.6 0.8 0.95 0.6" friction="0.3 0.005 0.0001" {_STATIC}/>
  <site name="window_centre" pos="0 0 {hz:.4f}" size="0.01" rgba="0 0 1 1"/>
  <site name="wipe_region" type="box" size="0.001 {half[0]} {half[1]}" pos="-0.001 0 {hz:.4f}"
        rgba="1 1 1 0.15"/>
</body>"""


def _table_xml(layout: Layout) -> str:
    """A table with three small objects and two bins (for the graphical-programming issue)."""
    p = _placed(layout.table, "table")
    top = 0.72
    parts = [_work_table_xml(p, top)]
    shapes = {
        "red_box": ('type="box" size="0.025 0.025 0.025"', 0.025, "0.85 0.15 0.1 1"),
        "green_cylinder": ('type="cylinder" size="0.028 0.045"', 0.045, "0.15 0.7 0.2 1"),
        "blue_box": ('type="box" size="0.03 0.02 0.03"', 0.03, "0.15 0.3 0.85 1"),
    }
    rot = p.rotation()
    for name, (lx, ly) in layout.objects.items():
        shape, hz, rgba = shapes[name]
        wx, wy, _ = np.array([p.x, p.y, 0.0]) + rot @ np.array([lx, ly, 0.0])
        parts.append(f"""
<body name="{name}" pos="{_f(wx, wy, top + hz + 0.001)}" euler="0 0 {p.yaw:.6f}">
  <freejoint name="{name}_free"/>
  <geom name="{name}_g" {shape} mass="0.12" rgba="{rgba}" friction="0.9 0.01 0.0001" {_OBJECT}/>
</body>""")
    return "\n".join(parts)


_TABLE_BINS = {"bin_left": (0.05, 0.36), "bin_right": (0.05, -0.36)}  # table task, table frame


def _work_table_xml(
    p: Placement, top: float = 0.72, bins: Mapping[str, tuple[float, float]] = _TABLE_BINS
) -> str:
    """The table top and its two bins, left (+y) and right (-y) (table and room tasks)."""
    parts = [
        f"""
<body name="table" pos="{_f(p.x, p.y, 0)}" euler="0 0 {p.yaw:.6f}">
  <geom name="table_top" type="box" size="0.4 0.5 0.02" pos="0 0 {top - 0.02}"
        rgba="0.7 0.55 0.4 1" {_STATIC}/>
  <geom name="table_leg" type="box" size="0.3 0.4 {(top - 0.04) / 2:.4f}"
        pos="0 0 {(top - 0.04) / 2:.4f}" rgba="0.5 0.4 0.3 1" {_GHOST}/>"""
    ]
    for name, (x, y) in bins.items():
        parts.append(f"""
  <body name="{name}" pos="{_f(x, y)} {top}">
    <geom type="box" size="0.1 0.1 0.005" pos="0 0 0.005" rgba="0.3 0.5 0.3 1" {_STATIC}/>
    <geom type="box" size="0.1 0.005 0.04" pos="0 0.095 0.04" rgba="0.3 0.5 0.3 1" {_STATIC}/>
    <geom type="box" size="0.1 0.005 0.04" pos="0 -0.095 0.04" rgba="0.3 0.5 0.3 1" {_STATIC}/>
    <geom type="box" size="0.005 0.1 0.04" pos="0.095 0 0.04" rgba="0.3 0.5 0.3 1" {_STATIC}/>
    <geom type="box" size="0.005 0.1 0.04" pos="-0.095 0 0.04" rgba="0.3 0.5 0.3 1" {_STATIC}/>
  </body>""")
    parts.append("</body>")
    return "\n".join(parts)


def scene_xml(
    task: str,
    layout: Layout,
    wipe_half: tuple[float, float] = (0.25, 0.2),
    objects: Sequence[ObjectSpec] = (),
) -> str:
    """The complete MJCF of one scene; ``objects`` give the sizes of the room task's photo boxes
    (the layout names them; default size for the rest). The room's MJCF names one photo file
    per object: compile it with ``assets=room.texture_assets(objects)``."""
    fixtures = _task_fixtures(task)
    sponge = "window" in fixtures
    head: str | None = None
    preamble = ""  # the room's <default> and <asset> blocks
    if "room" in fixtures:
        from repertoire.world.manipulator import room

        head, preamble = room.head_xml(), room.defaults_and_assets(list(layout.objects))
    bodies = [_base_xml(sponge, head)]
    if "door" in fixtures:
        bodies.append(_door_xml(layout))
    if "room" in fixtures:
        bodies.append(_work_table_xml(_placed(layout.table, "table"), bins=room.BINS))
        bodies.append(room.room_xml(layout, {o.name: o.size for o in objects}))
    if "window" in fixtures:
        bodies.append(_window_xml(layout, wipe_half))
    if "table" in fixtures:
        bodies.append(_table_xml(layout))
    equality = []
    if "door" in fixtures:
        equality.append(
            '<joint name="door_latch" joint1="door_hinge" polycoef="0 0 0 0 0" solref="0.02 1"/>'
        )
        equality.append(
            '<weld name="grasp_handle" body1="tool" body2="handle" active="false" '
            'solref="0.02 1" solimp="0.9 0.95 0.001"/>'
        )
    for name in layout.objects:
        equality.append(
            f'<weld name="grasp_{name}" body1="tool" body2="{object_body(task, name)}" '
            'active="false" solref="0.02 1" solimp="0.9 0.95 0.001"/>'
        )
    actuators = []
    for name, kp, kv in zip(BASE_NAMES, (20000.0, 20000.0, 4000.0), (2500.0, 2500.0, 400.0)):
        actuators.append(
            f'<intvelocity name="{name}_pos" joint="{name}" kp="{kp}" actrange="-100 100"/>'
        )
        actuators.append(f'<velocity name="{name}_vel" joint="{name}" kv="{kv}"/>')
    for name, kp, kv, (lo, hi) in zip(ARM_NAMES, ARM_KP, ARM_KV, UR5_RANGE):
        actuators.append(
            f'<intvelocity name="{name}_pos" joint="{name}" kp="{kp}" '
            f'actrange="{_f(lo, hi)}" forcerange="-300 300" forcelimited="true"/>'
        )
        actuators.append(
            f'<velocity name="{name}_vel" joint="{name}" kv="{kv}" '
            f'forcerange="-150 150" forcelimited="true"/>'
        )
    actuators.append(
        f'<position name="finger_left_act" joint="finger_left" kp="300" '
        f'ctrlrange="0 {FINGER_TRAVEL}"/>'
    )
    actuators.append(
        f'<position name="finger_right_act" joint="finger_right" kp="300" '
        f'ctrlrange="0 {FINGER_TRAVEL}"/>'
    )
    if "room" in fixtures:
        actuators += room.head_actuators()
    return f"""<mujoco model="repertoire-{task}-{layout.seed}">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast" cone="pyramidal" gravity="0 0 -9.81"/>
  <size memory="8M"/>{preamble}
  <visual>
    <global offwidth="1280" offheight="960"/>
    <quality shadowsize="0" offsamples="0"/>
    <headlight ambient="0.45 0.45 0.45" diffuse="0.5 0.5 0.5" specular="0.1 0.1 0.1"/>
  </visual>
  <worldbody>
    <light name="sun" pos="0 0 4" dir="0.2 0.1 -1" directional="true" castshadow="false"
           diffuse="0.5 0.5 0.5"/>
    <geom name="floor" type="plane" size="6 6 0.1" rgba="0.55 0.55 0.5 1" {_STATIC}/>
    {"".join(bodies)}
  </worldbody>
  <equality>
    {chr(10).join(equality)}
  </equality>
  <actuator>
    {chr(10).join(actuators)}
  </actuator>
  <sensor>
    <force name="ft_force" site="ft"/>
    <torque name="ft_torque" site="ft"/>
  </sensor>
</mujoco>"""


def _index(task: str, layout: Layout, model: mujoco.MjModel, xml: str) -> Scene:
    """Look up the named ids the robot needs."""
    obj = mujoco.mjtObj

    def find(kind: mujoco.mjtObj, name: str) -> int:
        return mujoco.mj_name2id(model, kind, name)

    ids: dict[str, int] = {
        "tool_body": find(obj.mjOBJ_BODY, "tool"),
        "tool_site": find(obj.mjOBJ_SITE, "tool_site"),
        "ft_site": find(obj.mjOBJ_SITE, "ft"),
        "base_body": find(obj.mjOBJ_BODY, "base"),
        "finger_left": find(obj.mjOBJ_JOINT, "finger_left"),
        "finger_right": find(obj.mjOBJ_JOINT, "finger_right"),
        "finger_left_act": find(obj.mjOBJ_ACTUATOR, "finger_left_act"),
        "finger_right_act": find(obj.mjOBJ_ACTUATOR, "finger_right_act"),
        "ft_force": find(obj.mjOBJ_SENSOR, "ft_force"),
        "ft_torque": find(obj.mjOBJ_SENSOR, "ft_torque"),
        "head": find(obj.mjOBJ_CAMERA, "head"),
        "wrist": find(obj.mjOBJ_CAMERA, "wrist"),
    }
    optional = {
        "door_hinge": obj.mjOBJ_JOINT,
        "handle_hinge": obj.mjOBJ_JOINT,
        "handle_body": obj.mjOBJ_BODY,
        "handle_grasp": obj.mjOBJ_SITE,
        "door_latch": obj.mjOBJ_EQUALITY,
        "pane": obj.mjOBJ_GEOM,
        "sponge": obj.mjOBJ_GEOM,
        "window_centre": obj.mjOBJ_SITE,
        "window_body": obj.mjOBJ_BODY,
        "head_pan": obj.mjOBJ_JOINT,
        "head_tilt": obj.mjOBJ_JOINT,
        "head_pan_act": obj.mjOBJ_ACTUATOR,
        "head_tilt_act": obj.mjOBJ_ACTUATOR,
        "lamp": obj.mjOBJ_GEOM,
        "lamp_material": obj.mjOBJ_MATERIAL,
        "lamp_site": obj.mjOBJ_SITE,
        "table_body": obj.mjOBJ_BODY,
        "table2_body": obj.mjOBJ_BODY,
        "bin_left": obj.mjOBJ_BODY,
        "bin_right": obj.mjOBJ_BODY,
    }
    names = {
        "handle_body": "handle",
        "window_body": "window",
        "lamp_material": "lamp",
        "lamp_site": "lamp",
        "table_body": "table",
        "table2_body": "table2",
    }
    for key, kind in optional.items():
        i = find(kind, names.get(key, key))
        if i >= 0:
            ids[key] = i
    for name in layout.objects:
        ids[f"{name}_body"] = find(obj.mjOBJ_BODY, object_body(task, name))
    arm_j = [find(obj.mjOBJ_JOINT, n) for n in ARM_NAMES]
    base_j = [find(obj.mjOBJ_JOINT, n) for n in BASE_NAMES]
    grasp_eq = {}
    for name in (("handle",) if "handle_body" in ids else ()) + tuple(layout.objects):
        grasp_eq[name] = find(obj.mjOBJ_EQUALITY, f"grasp_{name}")
    tool = ids["tool_body"]
    tool_bodies = [b for b in range(model.nbody) if _descends(model, b, tool)]
    return Scene(
        task=task,
        layout=layout,
        model=model,
        xml=xml,
        tasks=TASKS[task],
        ids=ids,
        arm_qpos=np.array([model.jnt_qposadr[j] for j in arm_j]),
        arm_dof=np.array([model.jnt_dofadr[j] for j in arm_j]),
        base_qpos=np.array([model.jnt_qposadr[j] for j in base_j]),
        base_dof=np.array([model.jnt_dofadr[j] for j in base_j]),
        tool_bodies=np.array(tool_bodies),
        grasp_eq=grasp_eq,
    )


def _descends(model: mujoco.MjModel, body: int, ancestor: int) -> bool:
    """Whether ``body`` is ``ancestor`` or inside its subtree."""
    while body > 0:
        if body == ancestor:
            return True
        body = int(model.body_parentid[body])
    return False
