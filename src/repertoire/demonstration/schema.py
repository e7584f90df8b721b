"""Demonstration schemas as data: every column of each kind of demonstration, declared once.

    >>> NAV.names(primitive=["avoid"])[8:11]    # ['vote.avoid.x', 'vote.avoid.y', 'active.avoid']
    >>> MANIP.names(unit="N")                   # ['wrench.fx', 'wrench.fy', 'wrench.fz']
    >>> MANIP.names(group="ee.velocity")        # ['ee.vx', 'ee.vy', 'ee.vz']
    >>> MANIP.column("wrench.tz").unit          # 'N m'
    >>> schema_for(meta, table.column_names).check(table.schema, "door.parquet")

    $ python -m repertoire.demonstration.schema --out docs/demonstration-format.md

A ``Schema`` is an ordered list of column ``Group``s (``pose.x, pose.y, pose.theta``; the six
``wrench.*``) and ``Family``s: groups repeated for each member of a list, such as the votes and
preconditions of every primitive of a repertoire (``vote.<primitive>.x``, ``active.<primitive>``),
expanded by ``bind(primitive=[...])``. Every column carries its Arrow type, shape, unit and
meaning. From this one declaration come

- the writer: ``recorder.Rows`` fills a table row by row, by column name, in schema order;
- the reader's validation: ``Demonstration.read`` calls ``check`` (required columns present,
  types readable), which raises a one-line ``DemonstrationError`` naming the column and the fix;
- the documentation: ``markdown()`` renders docs/demonstration-format.md, and a test fails when
  the committed file differs;
- feature channels: a learner names the channels it reads by group or unit instead of spelling
  them out. For example ``learning/features.py`` can write ::

      POSITION = tuple(MANIP.names(group="ee.position"))    # ee.x, ee.y, ee.z
      FORCE = tuple(MANIP.names(group="wrench.force"))      # wrench.fx, .fy, .fz
      COMMAND = tuple(MANIP.names(group="cmd", unit="m/s"))  # cmd.vx, .vy, .vz

  and ``MANIP.groups()`` lists every group with its columns, units and meanings.

Types are exact on write and checked by kind on read: a float64 column of ours also reads from
a file that stores it as float32 or int64 (pandas, CSV imports), a bool column from integers.
"""

from __future__ import annotations

import argparse
import dataclasses
import re
import sys
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pyarrow as pa

from repertoire.errors import DemonstrationError

FORMAT = "repertoire.demonstration/1"
_F64, _F32, _BOOL, _STR = pa.float64(), pa.float32(), pa.bool_(), pa.string()
_PLACEHOLDER = re.compile(r"\{(\w+)\}")

#: A list column's length: a number, a size the file's metadata fixes (``"beams"``), or None
#: when it varies from row to row.
Size = int | str | None


@dataclass(frozen=True)
class Column:
    """One column: its name, Arrow type, shape, unit and meaning.

    ``name`` may hold a family placeholder (``vote.{primitive}.x``) until the schema is bound.
    ``shape`` is ``()`` for a scalar and ``(n,)`` for a list column (one list per row).
    ``unit`` is an SI unit, ``"1"`` for a dimensionless number, ``""`` for a non-quantity.
    """

    name: str
    dtype: pa.DataType
    unit: str = ""
    meaning: str = ""
    shape: tuple[Size, ...] = ()
    nullable: bool = False  # holds nulls by design (``grasped`` when nothing is held)
    required: bool = True  # a file of this kind must have it to be read

    @property
    def type_name(self) -> str:
        """The type as the documentation and error messages write it (``list<float32>[beams]``)."""
        name = _type_name(self.dtype)
        if self.shape:
            name += "".join(f"[{'*' if s is None else s}]" for s in self.shape)
        return name + (" (null)" if self.nullable else "")

    def accepts(self, dtype: pa.DataType) -> bool:
        """Whether a file storing this column as ``dtype`` can be read (same kind of values)."""
        return _compatible(self.dtype, dtype)

    def to_arrow(self, values: Sequence[Any]) -> pa.Array:
        """Values of consecutive rows as an Arrow array of this column's type."""
        dtype = self.dtype
        if pa.types.is_floating(dtype) or pa.types.is_integer(dtype) or pa.types.is_boolean(dtype):
            return pa.array(np.asarray(values, dtype=dtype.to_pandas_dtype()), type=dtype)
        if (
            pa.types.is_list(dtype)
            and _is_number(dtype.value_type)
            and self.shape
            and self.shape[0] is not None
        ):
            matrix = np.asarray(values, dtype=dtype.value_type.to_pandas_dtype())
            width = self.shape[0] if isinstance(self.shape[0], int) else -1
            return list_array(
                matrix.reshape(len(values), width if len(values) else 0), dtype.value_type
            )
        return pa.array(list(values), type=dtype)


@dataclass(frozen=True)
class Group:
    """Columns documented (and usually read) together: a vector's parts, or one column."""

    key: str  # what a learner asks for: "ee.position", "wrench.force", "vote"
    columns: tuple[Column, ...]
    doc: str = ""  # the documentation's text for the group; default: its one column's meaning
    member: str | None = None  # the family member a bound group belongs to ("avoid")

    @property
    def names(self) -> list[str]:
        """The group's column names in order."""
        return [c.name for c in self.columns]

    @property
    def text(self) -> str:
        """What the documentation says about the group."""
        return self.doc or self.columns[0].meaning

    def values(self, vector: Sequence[float] | np.ndarray) -> dict[str, float]:
        """A row's entries of this group from a vector of its parts, in declaration order."""
        vector = np.asarray(vector, dtype=float).reshape(-1)
        if len(vector) != len(self.columns):
            raise ValueError(
                f"group {self.key} has {len(self.columns)} columns "
                f"({', '.join(self.names)}), got a vector of {len(vector)}"
            )
        return {c.name: float(v) for c, v in zip(self.columns, vector, strict=True)}


@dataclass(frozen=True)
class Family:
    """Groups repeated for every member of a list (every primitive), member by member."""

    key: str  # the placeholder in the column names: "primitive" in "vote.{primitive}.x"
    groups: tuple[Group, ...]
    doc: str = ""  # a note under the table

    def expand(self, members: Sequence[str]) -> list[Group]:
        """The concrete groups: the first member's groups, then the second member's, ..."""
        out = []
        for member in members:
            for group in self.groups:
                columns = tuple(
                    dataclasses.replace(c, name=c.name.format(**{self.key: member}))
                    for c in group.columns
                )
                out.append(dataclasses.replace(group, columns=columns, member=member))
        return out

    def match(self, name: str) -> tuple[Column, str] | None:
        """The template column ``name`` instantiates, and the member it names, if any."""
        for group in self.groups:
            for column in group.columns:
                found = _template(column.name).fullmatch(name)
                if found:
                    return column, found.group(self.key)
        return None


@dataclass(frozen=True)
class MetaKey:
    """A metadata key (or keys documented together) and what it holds."""

    keys: tuple[str, ...]
    meaning: str
    required: bool = True  # every recording of the kind writes it


@dataclass(frozen=True)
class Schema:
    """The columns of one kind of demonstration, in table order, plus its metadata keys.

    Framework methods: ``bind`` (expand families), ``groups``/``columns``/``names`` (what a
    writer or a learner iterates), ``column``/``find`` (one column by name), ``check`` (a
    reader's validation), ``markdown`` (the documentation section).
    """

    kind: str  # the metadata's "kind"
    name: str  # what a file of the kind is called: "navigation demonstration"
    commands: str  # what writes one, for the section heading
    entries: tuple[Group | Family, ...]
    metadata: tuple[MetaKey, ...] = ()
    intro: str = ""  # markdown above the column table
    notes: str | Callable[[], str] = ""  # markdown below it (made when rendered)
    members: Mapping[str, tuple[str, ...]] = field(default_factory=dict)  # bound families

    # -- binding and iteration ---------------------------------------------------------------
    def bind(self, **members: Sequence[str]) -> Schema:
        """This schema with the named families expanded for the given members.

        ``NAV.bind(primitive=["avoid", "attract"])`` has the vote and precondition columns of
        those two primitives. Unbound families contribute no columns.
        """
        unknown = set(members) - {e.key for e in self.entries if isinstance(e, Family)}
        if unknown:
            raise KeyError(f"the {self.kind} schema has no family {sorted(unknown)[0]!r}")
        bound = {**self.members, **{k: tuple(v) for k, v in members.items()}}
        return dataclasses.replace(self, members=bound)

    @property
    def families(self) -> dict[str, Family]:
        """The families by key."""
        return {e.key: e for e in self.entries if isinstance(e, Family)}

    def groups(self, **members: Sequence[str]) -> list[Group]:
        """Every concrete group in table order (families as bound, or for ``members``)."""
        schema = self.bind(**members) if members else self
        out: list[Group] = []
        for entry in schema.entries:
            if isinstance(entry, Family):
                out.extend(entry.expand(schema.members.get(entry.key, ())))
            else:
                out.append(entry)
        return out

    def columns(self, **members: Sequence[str]) -> list[Column]:
        """Every concrete column in table order."""
        return [c for g in self.groups(**members) for c in g.columns]

    def names(
        self,
        *,
        group: str | None = None,
        unit: str | None = None,
        prefix: str | None = None,
        required: bool | None = None,
        **members: Sequence[str],
    ) -> list[str]:
        """Column names in table order, optionally only those of a group, unit or prefix.

        >>> MANIP.names(group="cmd", unit="rad/s")     # ['cmd.wx', 'cmd.wy', 'cmd.wz']
        """
        if group is not None and group not in {g.key for g in self.template_groups()}:
            raise KeyError(
                f"the {self.kind} schema has no group {group!r}; groups: "
                f"{', '.join(g.key for g in self.template_groups())}"
            )
        return [
            c.name
            for g in self.groups(**members)
            for c in g.columns
            if (group is None or g.key == group)
            and (unit is None or c.unit == unit)
            and (prefix is None or c.name.startswith(prefix))
            and (required is None or c.required == required)
        ]

    def group(self, key: str, member: str | None = None) -> Group:
        """The concrete group ``key`` (of ``member``, for a family's group)."""
        for g in self.groups(**({} if member is None else self._member_of(key, member))):
            if g.key == key and g.member == member:
                return g
        raise KeyError(
            f"the {self.kind} schema has no group {key!r}" + (f" of {member!r}" if member else "")
        )

    def template_groups(self) -> list[Group]:
        """Every declared group, family groups with their placeholders (for documentation)."""
        return [g for e in self.entries for g in (e.groups if isinstance(e, Family) else (e,))]

    def find(self, name: str) -> Column | None:
        """The column ``name`` (a family's for any member), or None when the kind has none."""
        for entry in self.entries:
            if isinstance(entry, Family):
                found = entry.match(name)
                if found:
                    return dataclasses.replace(found[0], name=name)
            else:
                for column in entry.columns:
                    if column.name == name:
                        return column
        return None

    def column(self, name: str) -> Column:
        """The column ``name``; a KeyError when the kind has no such column."""
        found = self.find(name)
        if found is None:
            raise KeyError(f"a {self.kind} demonstration has no column {name!r}")
        return found

    def column_docs(self) -> dict[str, dict[str, str]]:
        """Unit and meaning of every concrete column, JSON-ready (the metadata's ``columns``)."""
        return {c.name: {"unit": c.unit, "meaning": c.meaning} for c in self.columns()}

    def _member_of(self, key: str, member: str) -> dict[str, tuple[str, ...]]:
        for family in self.families.values():
            if any(g.key == key for g in family.groups):
                return {family.key: (member,)}
        return {}

    # -- validation --------------------------------------------------------------------------
    def check(self, schema: pa.Schema, where: str) -> None:
        """Raise a one-line DemonstrationError unless ``schema`` can be read as this kind.

        Every required column must be present; every column of ours that is present must
        hold the right kind of values (see the module docstring). Other columns are allowed.
        """
        present = {f.name: f.type for f in schema}
        for column in self.columns():
            dtype = present.get(column.name)
            if dtype is None:
                if column.required:
                    raise DemonstrationError(
                        f"{where}: a {self.kind} demonstration needs the column {column.name!r} "
                        f"({column.meaning}), which is missing; re-record it with `repertoire "
                        f"record {self.kind}`, or add the column to the table"
                    )
                continue
            if not column.accepts(dtype):
                raise DemonstrationError(
                    f"{where}: column {column.name!r} holds {_type_name(dtype)}, but a "
                    f"{self.kind} demonstration stores it as {column.type_name}; write it with "
                    f"that type (pyarrow: pa.array(values, type=pa.{_factory(column.dtype)}))"
                )

    # -- documentation -----------------------------------------------------------------------
    def markdown(self) -> str:
        """This kind's documentation section: intro, column table, notes, metadata table."""
        lines = [f"## Columns of a {self.name} ({self.commands})", ""]
        if self.intro:
            lines += [self.intro.strip(), ""]
        lines += ["| column | type | unit | required | meaning |", "|---|---|---|---|---|"]
        for group in self.template_groups():
            names = ", ".join(f"`{_doc_name(c.name)}`" for c in group.columns)
            types = _join_same(c.type_name for c in group.columns)
            units = _join_same(c.unit for c in group.columns)
            needed = _join_same("yes" if c.required else "no" for c in group.columns)
            lines.append(f"| {names} | {types} | {units} | {needed} | {group.text} |")
        for family in self.families.values():
            if family.doc:
                lines += ["", family.doc.strip()]
        notes = self.notes() if callable(self.notes) else self.notes
        if notes:
            lines += ["", notes.strip()]
        if self.metadata:
            lines += ["", f"### Metadata of a {self.name}", "", "| key | meaning |", "|---|---|"]
            lines += [
                f"| {', '.join(f'`{k}`' for k in m.keys)} | {m.meaning} |" for m in self.metadata
            ]
        return "\n".join(lines) + "\n"


# -- helpers ------------------------------------------------------------------------------------
def list_array(matrix: np.ndarray, value_type: pa.DataType = _F32) -> pa.ListArray:
    """A (T, n) array as an Arrow list column without a Python loop."""
    matrix = np.asarray(matrix)
    rows, width = matrix.shape
    offsets = pa.array(np.arange(rows + 1, dtype=np.int32) * np.int32(width))
    return pa.ListArray.from_arrays(offsets, pa.array(matrix.ravel(), type=value_type))


def _is_number(dtype: pa.DataType) -> bool:
    return pa.types.is_floating(dtype) or pa.types.is_integer(dtype)


def _compatible(want: pa.DataType, got: pa.DataType) -> bool:
    if want.equals(got):
        return True
    if pa.types.is_null(got):  # a column that is null throughout
        return True
    if _is_number(want):
        return _is_number(got) or pa.types.is_boolean(got)
    if pa.types.is_boolean(want):
        return pa.types.is_boolean(got) or pa.types.is_integer(got)
    if pa.types.is_string(want) or pa.types.is_large_string(want):
        return pa.types.is_string(got) or pa.types.is_large_string(got)
    if pa.types.is_list(want):
        if not (
            pa.types.is_list(got) or pa.types.is_large_list(got) or pa.types.is_fixed_size_list(got)
        ):
            return False
        return _compatible(want.value_type, got.value_type)
    if pa.types.is_struct(want):
        have = {f.name: f.type for f in got} if pa.types.is_struct(got) else {}
        return all(f.name in have and _compatible(f.type, have[f.name]) for f in want)
    return False


_NAMES = {
    pa.float64(): "float64",
    pa.float32(): "float32",
    pa.float16(): "float16",
    pa.bool_(): "bool",
    pa.string(): "string",
}


def _type_name(dtype: pa.DataType) -> str:
    if (
        pa.types.is_list(dtype)
        or pa.types.is_large_list(dtype)
        or pa.types.is_fixed_size_list(dtype)
    ):
        return f"list<{_type_name(dtype.value_type)}>"
    if pa.types.is_struct(dtype):
        return "struct<" + ", ".join(f"{f.name}: {_type_name(f.type)}" for f in dtype) + ">"
    return _NAMES.get(dtype, str(dtype))


def _factory(dtype: pa.DataType) -> str:
    """The pyarrow expression that makes ``dtype`` (for error messages)."""
    if pa.types.is_list(dtype):
        return f"list_(pa.{_factory(dtype.value_type)})"
    if pa.types.is_struct(dtype):
        return "struct([...])"
    return {
        "double": "float64()",
        "float": "float32()",
        "bool": "bool_()",
        "string": "string()",
    }.get(str(dtype), f"{dtype}()")


def _template(name: str) -> re.Pattern[str]:
    parts = _PLACEHOLDER.split(name)
    pattern = "".join(re.escape(p) if k % 2 == 0 else f"(?P<{p}>.+)" for k, p in enumerate(parts))
    return re.compile(pattern)


def _doc_name(name: str) -> str:
    return _PLACEHOLDER.sub(r"<\1>", name)


def _join_same(values: Iterable[str]) -> str:
    """One value for a group that shares it; one per equal run when the runs are equally long
    (``m/s, rad/s`` for a twist); else one per column."""
    values = list(values)
    runs = [v for k, v in enumerate(values) if k == 0 or values[k - 1] != v]
    if (
        len(runs) < len(values)
        and len(values) % len(runs) == 0
        and values == [v for v in runs for _ in range(len(values) // len(runs))]
    ):
        return ", ".join(runs)
    return ", ".join(values)


def _group(
    key: str,
    prefix: str,
    parts: Sequence[str],
    units: str | Sequence[str],
    meaning: str,
    doc: str = "",
    dtype: pa.DataType = _F64,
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
    ("software", "command"), "the software version and the command line that wrote the file"
)

# -- navigation ---------------------------------------------------------------------------------
BLOB = pa.struct([("color", _STR), ("bearing", _F32), ("range", _F32)])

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
        _one("t", _F64, "s", "time since the start of the run"),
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
                Column("cmd.v", _F64, "m/s", "forward speed issued from this row"),
                Column("cmd.omega", _F64, "rad/s", "turn rate issued from this row"),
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
                    _BOOL,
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
            pa.list_(_F32),
            "m",
            "laser ranges, one per beam",
            "laser ranges, one per beam; the beam angles are in the metadata "
            "(`sensors.laser.angles`)",
            shape=("beams",),
            required=False,
        ),
        _one(
            "obs.sonar",
            pa.list_(_F32),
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
            _BOOL,
            "",
            "whether the step that led to this row hit an obstacle",
            "whether the step that led to this row hit an obstacle (the robot stopped)",
            required=False,
        ),
    ),
    metadata=(
        MetaKey(("format", "kind"), f'`"{FORMAT}"`, `"nav"`'),
        MetaKey(("rate",), "control rate [Hz]"),
        MetaKey(("robot",), 'robot model, e.g. `"pioneer-3dx"`'),
        MetaKey(("world", "world_source"), 'world name, and `"built-in"` or the map YAML path'),
        MetaKey(("targets",), "goal targets placed in the world: `[{x, y, color}]`"),
        MetaKey(("teacher",), "what drove: `keep-right`, `fusion:policy.json`, `policy:NAME`, ..."),
        MetaKey(
            ("seed", "sensor_noise"), "seed of the start pose and sensor noise, and the noise scale"
        ),
        MetaKey(
            ("heading_gain",), "the gain [1/s] that maps `cmd.omega` to the direction in `cmd.x/y`"
        ),
        MetaKey(("primitives",), "the repertoire whose votes are logged: `[{name, params}]`"),
        MetaKey(
            ("sensors",),
            "each sensor's mounting pose in the robot frame and geometry: "
            "`laser: {origin, angles, max_range}`, `sonar: {origins, angles, "
            "cone, min_range, max_range}`, `camera: {origin, fov, max_range}`",
        ),
        MetaKey(("units",), "`{length: m, angle: rad, time: s}`"),
        MetaKey(
            ("final_pose",),
            "the pose reached by the last row's command (x, y, theta), which no row holds",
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
        _one("t", _F64, "s", "time since the start of the run"),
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
                Column("base.x", _F64, "m", "mobile base x in the world frame", (), False, False),
                Column("base.y", _F64, "m", "mobile base y in the world frame", (), False, False),
                Column("base.yaw", _F64, "rad", "mobile base heading", (), False, False),
            ),
            "mobile base pose (its planar joints) in the world frame",
        ),
        _one("gripper", _F64, "1", "gripper opening, 1 open, 0 closed", required=False),
        _one(
            "grasped",
            _STR,
            "",
            "name of the grasped object, null when nothing is held",
            "what the gripper holds (`handle`), null when nothing",
            nullable=True,
            required=False,
        ),
        _one(
            "label",
            _STR,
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
                Column("door.angle", _F64, "rad", "door leaf angle from closed", required=False),
                Column("handle.angle", _F64, "rad", "door handle angle from rest", required=False),
                Column(
                    "window.wiped",
                    _F64,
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
        MetaKey(("format", "kind"), f'`"{FORMAT}"`, `"manip"`'),
        MetaKey(("rate", "physics_rate"), "control rate and MuJoCo physics rate [Hz]"),
        MetaKey(
            ("robot", "task", "seed"),
            "robot model, task (`door`, `window`, `household`) "
            "and the seed of the scene layout and of the "
            "teacher's style",
        ),
        MetaKey(
            ("teacher",),
            "`{name, seed, sequence, style}`: the scripted person and its "
            "drawn style (speed scale, tremor, spacemouse jitter, hesitation "
            "rate and pause lengths, reaction times, grasp offset, press force, "
            "door target angle, stand-still times); for a diagram execution "
            "`{name: diagram-executor, seed, sequence, diagram}`",
        ),
        MetaKey(("labels",), "the recorded label sequence"),
        MetaKey(
            ("behaviors",),
            "each behavior used: its frame, the paper's constraint formula, "
            "the constrained axes with set points, and its parameters "
            "(gains, dead bands)",
        ),
        MetaKey(
            ("fixtures",),
            "the scene's fixtures as the robot placed them (JSON-ready "
            "poses: door handle and hinge, window region, ...), so a learner "
            "needs no simulator to recover them",
        ),
        MetaKey(
            ("execution",),
            "a diagram execution only: each segment's `{label, start, end, ended_by}`",
            required=False,
        ),
        MetaKey(
            ("sensors",),
            "`wrist_ft` (tool frame, on the tool, gravity compensated), "
            "`twist` (world frame), `operator` (spacemouse, world frame)",
        ),
        MetaKey(("columns",), "unit and meaning of every column"),
        MetaKey(("units",), "`{length: m, angle: rad, time: s, force: N, torque: N m}`"),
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


def check_table(schema: pa.Schema, meta: Mapping[str, Any], where: str) -> None:
    """A reader's validation of a table: its kind's schema, else the known columns' types."""
    kind = schema_for(meta, schema.names)
    if kind is not None:
        kind.check(schema, where)
        return
    for f in schema:
        column = find_column(f.name)
        if column is not None and not column.accepts(f.type):
            raise DemonstrationError(
                f"{where}: column {f.name!r} holds {_type_name(f.type)}, but the demonstration "
                f"format stores it as {column.type_name}; write it with that type or rename "
                "the column"
            )


# -- the documentation --------------------------------------------------------------------------
DOC_PATH = "docs/demonstration-format.md"
REGENERATE = f"python -m repertoire.demonstration.schema --out {DOC_PATH}"

_HEAD = f"""# The demonstration format (`{FORMAT}`)

<!-- Generated from src/repertoire/demonstration/schema.py; do not edit by hand.
     Regenerate with: {REGENERATE} -->

A demonstration is **one Parquet file**, one row per control step (10 Hz for the mobile robot,
50 Hz for the manipulator, unless the metadata says otherwise). Row *i* holds the observation
taken at step *i* and the command the teacher (or policy) issued from it; the next row is the
result of that command. Every learner reads this one table, and files written by other tools
(pyarrow, pandas) are accepted as long as they carry the columns a learner needs.

Column names are flat and dotted. SI units (`1`: a dimensionless number), angles in radians
wrapped to (-pi, pi], the robot frame has x forward and y to the left. A list column's type ends
in its length: a number, a size the metadata fixes (`beams`: one per laser beam), or `*` when it
varies from row to row. Columns marked required must be present in a file of that kind (the
metadata's `kind`) for it to be read; a column of ours in a file must hold the right kind of
values (float64 columns also read from float32 or integers). `Demonstration.read` checks both
and names the column and the fix when a file fails.
"""

_TAIL = f"""## Metadata

The Parquet schema metadata key `repertoire` holds one JSON object: the keys listed above for
each kind, always with `format` (`"{FORMAT}"`), `kind` and `rate`. A file without this key is
still read (nothing is required then): it gets a 10 Hz rate, and a warning says the defaults
were assumed.

## Reading one

```python
from repertoire.demonstration.dataset import Demonstration

demo = Demonstration.read("keep-right.parquet")
demo.poses()          # (T, 3)
demo.votes("avoid")   # (T, 2)
demo.active("avoid")  # (T,) bool
demo.laser()          # (T, 181)
demo.meta["sensors"]["laser"]["angles"]

door = Demonstration.read("door.parquet")
door.column("wrench.fz"), door.column("label"), door.meta["behaviors"]["turning"]
```

or with pandas: `pandas.read_parquet("keep-right.parquet")` and
`json.loads(pyarrow.parquet.read_schema(path).metadata[b"repertoire"])`.

The columns are declared once, as data, in `repertoire/demonstration/schema.py` (`NAV`,
`MANIP`): the recorders' rows, this page, the reader's checks and the learners' channel names
all come from that declaration.
"""


def markdown() -> str:
    """The whole of docs/demonstration-format.md, rendered from the schemas."""
    return "\n".join([_HEAD, *(s.markdown() for s in SCHEMAS.values()), _TAIL])


def main(argv: Sequence[str] | None = None) -> int:
    """Print the format documentation, or write it atomically with ``--out``."""
    parser = argparse.ArgumentParser(
        prog="python -m repertoire.demonstration.schema",
        description="Render docs/demonstration-format.md.",
    )
    parser.add_argument(
        "--out", help="write the documentation here (atomically) instead of printing it"
    )
    args = parser.parse_args(argv)
    text = markdown()
    if args.out:
        from repertoire.files import write_text

        write_text(args.out, text)
    else:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
