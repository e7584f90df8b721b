"""The columns of each kind of demonstration, declared once: ``NAV`` and ``MANIP``.

    >>> from repertoire.demonstration.columns import MANIP, NAV, schema_for
    >>> NAV.bind(primitive=["avoid", "attract"]).names()[-8:]
    >>> MANIP.names(group="wrench.force")        # ['wrench.fx', 'wrench.fy', 'wrench.fz']
    >>> schema_for(meta, table.column_names).check(table.schema, "door.parquet")

A navigation demonstration (``NAV``) is one row per 10 Hz control step of the mobile robot:
pose, command, every primitive's vote and precondition, the raw sensors. A manipulator
demonstration (``MANIP``) is one row per control step of the mobile manipulator: tool pose and
twist, the operator's command, the wrist wrench, joints, base, gripper, task state and the
demonstrated behavior label. The machinery (``Column``, ``Group``, ``Family``, ``Schema``) is in
``schema.py``; the page docs/demonstration-format.md is rendered from these declarations by
``format_doc.py``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import pyarrow as pa

from repertoire.demonstration.schema import (
    BOOL,
    F32,
    F64,
    FORMAT,
    STR,
    Column,
    Family,
    Group,
    MetaKey,
    Schema,
    Size,
    type_name,
)
from repertoire.errors import DemonstrationError
from repertoire.validation import (
    check_fields,
    integer,
    list_of,
    number,
    obj,
    optional,
    string,
)


def _group(
    key: str,
    prefix: str,
    parts: Sequence[str],
    units: str | Sequence[str],
    meaning: str,
    doc: str = "",
    dtype: pa.DataType = F64,
    required: bool = True,
) -> Group:
    """A group of float columns ``prefix + part``; ``meaning`` may use ``{part}``."""
    units = [units] * len(parts) if isinstance(units, str) else list(units)
    return Group(
        key,
        tuple(
            Column(f"{prefix}{p}", dtype, u, meaning.format(part=p), required=required)
            for p, u in zip(parts, units, strict=True)
        ),
        doc,
    )


def _one(
    name: str,
    dtype: pa.DataType,
    unit: str,
    meaning: str,
    doc: str = "",
    *,
    key: str | None = None,
    shape: tuple[Size, ...] = (),
    nullable: bool = False,
    required: bool = True,
) -> Group:
    return Group(key or name, (Column(name, dtype, unit, meaning, shape, nullable, required),), doc)


_XYZ = ("x", "y", "z")
_PROVENANCE = MetaKey(
    ("software", "command"),
    "the software version and the command line that wrote the file",
    checks={"software": string(), "command": string()},
)

# -- what the metadata keys hold (checked on reading, ``Schema.check_meta``) ------------------
_XY = list_of(number(), length=2)
_COMMON_CHECKS = {"format": string(), "kind": string(choices=("nav", "manip"))}
_RATE_CHECKS = {"rate": number(positive=True)}
_TARGETS = list_of(obj({"x": number(), "y": number(), "color": string()}, required=("x", "y")))
_PRIMITIVES = list_of(obj({"name": string(), "params": obj()}, required=("name",)))
_FINAL_POSE = list_of(number(), length=3)
_NAV_SENSORS = obj(
    {
        "laser": obj(
            {"origin": _XY, "angles": list_of(number()), "max_range": number(positive=True)}
        ),
        "sonar": obj(
            {
                "origins": list_of(_XY),
                "angles": list_of(number()),
                "cone": number(minimum=0.0),
                "min_range": number(minimum=0.0),
                "max_range": number(positive=True),
            }
        ),
        "camera": obj(
            {"origin": _XY, "fov": number(positive=True), "max_range": number(positive=True)}
        ),
    }
)
#: What any file with our metadata must hold, whatever its kind (a file of no known kind, or
#: of another tool, is checked against these only).
COMMON_META_CHECKS = {
    **_COMMON_CHECKS,
    **_RATE_CHECKS,
    "targets": _TARGETS,
    "primitives": _PRIMITIVES,
    "final_pose": _FINAL_POSE,
}

# -- navigation ---------------------------------------------------------------------------------
BLOB = pa.struct([("color", STR), ("bearing", F32), ("range", F32)])

NAV = Schema(
    kind="nav",
    name="navigation demonstration",
    commands="`repertoire record nav`, `repertoire run nav`",
    intro="""
One row per control step of the mobile robot (10 Hz unless `rate` says otherwise). Row *i* holds
the observation taken at pose *i* and the command the teacher (or policy) issued from it; the
next row is the result of that command. The recorder is `demonstration.record.NavLog`. The
columns marked required are what the learners need; files from other tools may leave the
others out.
""",
    entries=(
        _one("t", F64, "s", "time since the start of the run"),
        _group(
            "pose",
            "pose.",
            ("x", "y", "theta"),
            ("m", "m", "rad"),
            "robot pose {part} in the world frame",
            "robot pose in the world frame (for evaluation; primitives never see it)",
        ),
        Group(
            "cmd",
            (
                Column("cmd.v", F64, "m/s", "forward speed issued from this row"),
                Column("cmd.omega", F64, "rad/s", "turn rate issued from this row"),
            ),
            "the command issued from this row: forward speed and turn rate",
        ),
        _group(
            "cmd.direction",
            "cmd.",
            ("x", "y"),
            "1",
            "the command as a unit direction, {part} component",
            "the same command as a unit 2-D direction in the voting convention: "
            "phi = clip(omega / heading_gain, -pi, pi), (cos phi, sin phi)",
        ),
        Family(
            "primitive",
            (
                _group(
                    "vote",
                    "vote.{primitive}.",
                    ("x", "y"),
                    "1",
                    "the primitive's vote in the robot frame, {part} component",
                    "the primitive's vote in the robot frame: direction where it pulls, length "
                    "in [0, 1] how hard (the strength of its potential field, e.g. `avoid` grows "
                    "as an obstacle comes closer; `attract` is always 1); zero when inactive or "
                    "without a direction; for every primitive of the repertoire, active or not",
                ),
                _one(
                    "active.{primitive}",
                    BOOL,
                    "",
                    "whether the primitive's precondition held",
                    key="active",
                ),
            ),
            doc="Primitive names contain hyphens (`wall-attract-left`), so the vote of that "
            "primitive is `vote.wall-attract-left.x`. The vote and precondition columns "
            "come primitive by primitive, in the order of the metadata's `primitives`.",
        ),
        _one(
            "obs.laser",
            pa.list_(F32),
            "m",
            "laser ranges, one per beam",
            "laser ranges, one per beam; the beam angles are in the metadata "
            "(`sensors.laser.angles`)",
            shape=("beams",),
            required=False,
        ),
        _one(
            "obs.sonar",
            pa.list_(F32),
            "m",
            "sonar ranges",
            "sonar ranges, front ring then rear ring (16 on the Pioneer 3DX: 0-7 front, "
            "8-15 rear); angles in the metadata",
            shape=("sonars",),
            required=False,
        ),
        _one(
            "obs.blobs",
            pa.list_(BLOB),
            "",
            "colour blobs the camera saw",
            "colour blobs the camera saw (bearing [rad] in the robot frame from the camera, "
            "range [m])",
            shape=(None,),
            required=False,
        ),
        _one(
            "collision",
            BOOL,
            "",
            "whether the step that led to this row hit an obstacle",
            "whether the step that led to this row hit an obstacle (the robot stopped)",
            required=False,
        ),
    ),
    metadata=(
        MetaKey(("format", "kind"), f'`"{FORMAT}"`, `"nav"`', checks=_COMMON_CHECKS),
        MetaKey(("rate",), "control rate [Hz]", checks=_RATE_CHECKS),
        MetaKey(("robot",), 'robot model, e.g. `"pioneer-3dx"`', checks={"robot": string()}),
        MetaKey(
            ("world", "world_source"),
            'world name, and `"built-in"` or the map YAML path',
            checks={"world": string(), "world_source": string()},
        ),
        MetaKey(
            ("targets",),
            "goal targets placed in the world: `[{x, y, color}]`",
            checks={"targets": _TARGETS},
        ),
        MetaKey(
            ("teacher",),
            "what drove: `keep-right`, `fusion:policy.json`, `policy:NAME`, ...",
            checks={"teacher": string()},
        ),
        MetaKey(
            ("seed", "sensor_noise"),
            "seed of the start pose and sensor noise, and the noise scale",
            checks={"seed": optional(integer(minimum=0)), "sensor_noise": number(minimum=0.0)},
        ),
        MetaKey(
            ("heading_gain",),
            "the gain [1/s] that maps `cmd.omega` to the direction in `cmd.x/y`",
            checks={"heading_gain": number(positive=True)},
        ),
        MetaKey(
            ("primitives",),
            "the repertoire whose votes are logged: `[{name, params}]`",
            checks={"primitives": _PRIMITIVES},
        ),
        MetaKey(
            ("sensors",),
            "each sensor's mounting pose in the robot frame and geometry: "
            "`laser: {origin, angles, max_range}`, `sonar: {origins, angles, "
            "cone, min_range, max_range}`, `camera: {origin, fov, max_range}`",
            checks={"sensors": _NAV_SENSORS},
        ),
        MetaKey(("units",), "`{length: m, angle: rad, time: s}`", checks={"units": obj()}),
        MetaKey(
            ("final_pose",),
            "the pose reached by the last row's command (x, y, theta), which no row holds",
            checks={"final_pose": _FINAL_POSE},
        ),
        _PROVENANCE,
    ),
)


def _label_notes() -> str:
    """The label paragraph and the paper's sequences (imported only to render the doc)."""
    from repertoire.behaviors.constraints import SEQUENCES

    rows = "\n".join(f"| `{task}` | {', '.join(labels)} |" for task, labels in SEQUENCES.items())
    return f"""
The `label` is the behavior the operator had selected, so it changes a reaction time *after*
the physical event that ends a phase (the teachers' "late switches"), as in a real
demonstration. The label sequences (consecutive repeats collapsed) are exactly the paper's
(`behaviors.constraints.SEQUENCES`):

| task | sequence |
|---|---|
{rows}
"""


# -- manipulation -------------------------------------------------------------------------------
MANIP = Schema(
    kind="manip",
    name="manipulator demonstration",
    commands="`repertoire record manip`, `repertoire run diagram`",
    intro="""
One row per control step of the mobile manipulator (50 Hz by default, `rate` in the metadata;
physics at `physics_rate`, 500 Hz by default). Row *i* holds the observation at step *i*, the
operator's spacemouse twist and the behavior the teacher selected; the robot then executes the
teacher's fused twist (`behaviors.constraints.fuse`) and the next row is the result. The
recorder is `demonstration.record_manip.ManipLog`; a diagram execution
(`programs.sequencer.DiagramExecutor`) is logged in the same format. The metadata key `columns`
repeats each column's unit and meaning.

Frames: the world frame is z up; the tool frame has z along the approach direction (out of the
gripper, into the door handle or the pane), y along the finger opening, x = y × z.
""",
    entries=(
        _one("t", F64, "s", "time since the start of the run"),
        _group(
            "ee.position",
            "ee.",
            _XYZ,
            "m",
            "tool point {part} in the world frame",
            "tool point (between the fingertips) in the world frame",
        ),
        _group(
            "ee.orientation",
            "ee.q",
            ("w", "x", "y", "z"),
            "1",
            "tool orientation quaternion {part} (world <- tool, w first)",
            "tool orientation, unit quaternion of world <- tool, w first",
        ),
        _group(
            "ee.velocity",
            "ee.v",
            _XYZ,
            "m/s",
            "measured tool velocity along world {part}",
            "measured tool-point velocity, world frame",
        ),
        _group(
            "ee.angular",
            "ee.w",
            _XYZ,
            "rad/s",
            "measured tool angular velocity about world {part}",
            "measured tool angular velocity, world frame",
        ),
        Group(
            "cmd",
            (
                *_group(
                    "", "cmd.v", _XYZ, "m/s", "operator command: velocity along world {part}"
                ).columns,
                *_group(
                    "",
                    "cmd.w",
                    _XYZ,
                    "rad/s",
                    "operator command: angular velocity about world {part}",
                ).columns,
            ),
            "the operator's command (spacemouse twist after its dead zone and scaling), world "
            "frame; the behavior replaces its constrained axes, so this is the intention, not "
            "what the robot did (a command source without an operator logs the twist it sent)",
        ),
        _group(
            "wrench.force",
            "wrench.f",
            _XYZ,
            "N",
            "wrist force along tool {part}, on the tool",
            "wrist force in the **tool** frame: what the environment (a handle, the pane, a "
            "person's hand) exerts **on** the tool, gravity compensated",
        ),
        _group(
            "wrench.torque",
            "wrench.t",
            _XYZ,
            "N m",
            "wrist torque about tool {part}, on the tool",
            "wrist torque about the tool point, tool frame, same sign convention",
        ),
        _group(
            "joints",
            "joint.",
            [str(k) for k in range(6)],
            "rad",
            "arm joint {part} position",
            "arm joint positions, shoulder pan to wrist 3",
            required=False,
        ),
        Group(
            "base",
            (
                Column("base.x", F64, "m", "mobile base x in the world frame", (), False, False),
                Column("base.y", F64, "m", "mobile base y in the world frame", (), False, False),
                Column("base.yaw", F64, "rad", "mobile base heading", (), False, False),
            ),
            "mobile base pose (its planar joints) in the world frame",
        ),
        _one("gripper", F64, "1", "gripper opening, 1 open, 0 closed", required=False),
        _one(
            "grasped",
            STR,
            "",
            "name of the grasped object, null when nothing is held",
            "what the gripper holds (`handle`), null when nothing",
            nullable=True,
            required=False,
        ),
        _one(
            "label",
            STR,
            "",
            "the behavior being demonstrated (the operator's selection)",
            "the behavior being demonstrated: `stand-still`, `force-following`, `turning`, "
            "`pulling`, `plane-move`, `moving-back` (the paper's B1-B6); null where the command "
            "source selected none",
            nullable=True,
            required=False,
        ),
        Group(
            "task",
            (
                Column("door.angle", F64, "rad", "door leaf angle from closed", required=False),
                Column("handle.angle", F64, "rad", "door handle angle from rest", required=False),
                Column(
                    "window.wiped",
                    F64,
                    "1",
                    "fraction of the window's wipe region wiped so far",
                    required=False,
                ),
            ),
            "task state: door leaf angle from closed, lever angle from rest (positive pressed "
            "down), fraction of the window's wipe region wiped so far in [0, 1]; 0 in a scene "
            "without that fixture",
        ),
    ),
    notes=_label_notes,
    metadata=(
        MetaKey(("format", "kind"), f'`"{FORMAT}"`, `"manip"`', checks=_COMMON_CHECKS),
        MetaKey(
            ("rate", "physics_rate"),
            "control rate and MuJoCo physics rate [Hz]",
            checks={**_RATE_CHECKS, "physics_rate": number(positive=True)},
        ),
        MetaKey(
            ("robot", "task", "seed"),
            "robot model, task (`door`, `window`, `household`) "
            "and the seed of the scene layout and of the "
            "teacher's style",
            checks={"robot": string(), "task": string(), "seed": optional(integer(minimum=0))},
        ),
        MetaKey(
            ("teacher",),
            "`{name, seed, sequence, style}`: the scripted person and its "
            "drawn style (speed scale, tremor, spacemouse jitter, hesitation "
            "rate and pause lengths, reaction times, grasp offset, press force, "
            "door target angle, stand-still times); for a diagram execution "
            "`{name: diagram-executor, seed, sequence, diagram}`",
            checks={"teacher": obj({"sequence": list_of(string()), "diagram": obj()})},
        ),
        MetaKey(("labels",), "the recorded label sequence", checks={"labels": list_of(string())}),
        MetaKey(
            ("behaviors",),
            "each behavior used: its frame, the paper's constraint formula, "
            "the constrained axes with set points, and its parameters "
            "(gains, dead bands)",
            checks={"behaviors": obj()},
        ),
        MetaKey(
            ("fixtures",),
            "the scene's fixtures as the robot placed them (JSON-ready "
            "poses: door handle and hinge, window region, ...), so a learner "
            "needs no simulator to recover them",
            checks={"fixtures": obj()},
        ),
        MetaKey(
            ("execution",),
            "a diagram execution only: each segment's `{label, start, end, ended_by}`",
            required=False,
            checks={"execution": list_of(obj())},
        ),
        MetaKey(
            ("sensors",),
            "`wrist_ft` (tool frame, on the tool, gravity compensated), "
            "`twist` (world frame), `operator` (spacemouse, world frame)",
            checks={"sensors": obj()},
        ),
        MetaKey(("columns",), "unit and meaning of every column", checks={"columns": obj()}),
        MetaKey(
            ("units",),
            "`{length: m, angle: rad, time: s, force: N, torque: N m}`",
            checks={"units": obj()},
        ),
        _PROVENANCE,
    ),
)

#: Every kind of demonstration by its metadata ``kind``.
SCHEMAS: dict[str, Schema] = {s.kind: s for s in (NAV, MANIP)}


def schema_for(meta: Mapping[str, Any], names: Sequence[str] = ()) -> Schema | None:
    """The bound schema a file with metadata ``meta`` and columns ``names`` should follow.

    None when the metadata names no kind we know (a file from another tool: nothing is
    required, though columns with our names must still hold the right kind of values, see
    ``find_column``). A navigation file's vote columns are those of the metadata's
    ``primitives``, else those of the vote columns present.
    """
    schema = SCHEMAS.get(str(meta.get("kind", "")))
    if schema is None:
        return None
    members: dict[str, list[str]] = {}
    for key, family in schema.families.items():
        listed = meta.get(f"{key}s")
        if isinstance(listed, list) and all(isinstance(p, dict) and "name" in p for p in listed):
            members[key] = [str(p["name"]) for p in listed]
        else:
            seen: dict[str, None] = {}
            for name in names:
                found = family.match(name)
                if found:
                    seen.setdefault(found[1])
            members[key] = list(seen)
    return schema.bind(**members)


def find_column(name: str) -> Column | None:
    """The declared column ``name`` of any kind (first kind wins; ``t`` is the same in all)."""
    for schema in SCHEMAS.values():
        found = schema.find(name)
        if found is not None:
            return found
    return None


def check_meta(meta: Mapping[str, Any], where: str, names: Sequence[str] = ()) -> None:
    """A reader's validation of the metadata: each declared key holds what it should.

    A ``kind`` must be one we know (``nav``, ``manip``) and agree with the columns ``names``
    (a file whose metadata says ``nav`` but whose columns are a manipulator's is refused);
    the file's kind's ``MetaKey.checks`` apply, and the keys common to every kind
    (``COMMON_META_CHECKS``) always do.
    """
    try:
        check_fields(meta, COMMON_META_CHECKS, f"{where}: metadata", DemonstrationError)
        schema = SCHEMAS.get(meta["kind"]) if isinstance(meta.get("kind"), str) else None
        if schema is None:
            return
        present = set(names)
        if names and not _has_required(schema, present):
            for other in SCHEMAS.values():
                if other is not schema and _has_required(other, present):
                    raise DemonstrationError(
                        f"{where}: its metadata says kind {schema.kind!r}, but its columns are "
                        f"those of a {other.name} (kind {other.kind!r}); fix the metadata's "
                        f"'kind' to {other.kind!r} or re-record the file"
                    )
        schema.check_meta(meta, where)
    except DemonstrationError as error:
        if "re-record" in str(error):
            raise
        raise DemonstrationError(
            f"{error}; re-record the demonstration or fix its 'repertoire' metadata"
        ) from None


def _has_required(schema: Schema, present: set[str]) -> bool:
    """Whether ``present`` holds every required, non-family column of ``schema``."""
    needed = [c.name for c in schema.columns() if c.required and "{" not in c.name]
    return bool(needed) and all(name in present for name in needed)


def check_table(schema: pa.Schema, meta: Mapping[str, Any], where: str) -> None:
    """A reader's validation of a table: its metadata, and its kind's schema, else the known
    columns' types."""
    check_meta(meta, where, schema.names)
    kind = schema_for(meta, schema.names)
    if kind is not None:
        kind.check(schema, where)
        return
    for f in schema:
        column = find_column(f.name)
        if column is not None and not column.accepts(f.type):
            raise DemonstrationError(
                f"{where}: column {f.name!r} holds {type_name(f.type)}, but the demonstration "
                f"format stores it as {column.type_name}; write it with that type or rename "
                "the column"
            )
