"""Demonstration schemas as data: columns, groups of columns, families, and their checks.

    >>> from repertoire.demonstration.columns import MANIP, NAV
    >>> NAV.names(primitive=["avoid"])[8:11]    # ['vote.avoid.x', 'vote.avoid.y', 'active.avoid']
    >>> MANIP.names(unit="N")                   # ['wrench.fx', 'wrench.fy', 'wrench.fz']
    >>> MANIP.names(group="ee.velocity")        # ['ee.vx', 'ee.vy', 'ee.vz']
    >>> MANIP.column("wrench.tz").unit          # 'N m'

A ``Schema`` is an ordered list of column ``Group``s (``pose.x, pose.y, pose.theta``; the six
``wrench.*``) and ``Family``s: groups repeated for each member of a list, such as the votes and
preconditions of every primitive of a repertoire (``vote.<primitive>.x``, ``active.<primitive>``),
expanded by ``bind(primitive=[...])``. Every column carries its Arrow type, shape, unit and
meaning. This module holds the machinery; ``columns.py`` declares each kind's columns with it
(``NAV``, ``MANIP``), once. From that one declaration come

- the writer: ``recorder.Rows`` fills a table row by row, by column name, in schema order;
- the reader's validation: ``Demonstration.read`` calls ``columns.check_table`` (required
  columns present, types readable), which raises a one-line ``DemonstrationError`` naming the
  column and the fix;
- the documentation: ``format_doc.markdown()`` renders docs/demonstration-format.md, and a test
  fails when the committed file differs;
- feature channels: a learner names the channels it reads by group or unit instead of spelling
  them out. For example ``learning/features.py`` writes ::

      POSITION = tuple(MANIP.names(group="ee.position"))    # ee.x, ee.y, ee.z
      FORCE = tuple(MANIP.names(group="wrench.force"))      # wrench.fx, .fy, .fz
      COMMAND = tuple(MANIP.names(group="cmd", unit="m/s"))  # cmd.vx, .vy, .vz

  and ``MANIP.groups()`` lists every group with its columns, units and meanings.

Types are exact on write and checked by kind on read: a float64 column of ours also reads from
a file that stores it as float32 or int64 (pandas, CSV imports), a bool column from integers.
"""

from __future__ import annotations

import dataclasses
import re
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pyarrow as pa

from repertoire.errors import DemonstrationError
from repertoire.validation import Check, check_fields

FORMAT = "repertoire.demonstration/1"
_F64, _F32, _BOOL, _STR = pa.float64(), pa.float32(), pa.bool_(), pa.string()
#: the Arrow types the declarations use (``columns.py``)
F64, F32, BOOL, STR = _F64, _F32, _BOOL, _STR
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
        name = type_name(self.dtype)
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
    #: what each key must hold (``repertoire.validation`` checks), checked when a file is read
    checks: Mapping[str, Check] = field(default_factory=dict)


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
                    f"{where}: column {column.name!r} holds {type_name(dtype)}, but a "
                    f"{self.kind} demonstration stores it as {column.type_name}; write it with "
                    f"that type (pyarrow: pa.array(values, type=pa.{_factory(column.dtype)}))"
                )

    def check_meta(self, meta: Mapping[str, Any], where: str) -> None:
        """Raise a one-line DemonstrationError unless every declared metadata key present in
        ``meta`` holds what its ``MetaKey.checks`` say (a key may be absent)."""
        for key in self.metadata:
            check_fields(meta, key.checks, f"{where}: metadata", DemonstrationError)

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


def type_name(dtype: pa.DataType) -> str:
    if (
        pa.types.is_list(dtype)
        or pa.types.is_large_list(dtype)
        or pa.types.is_fixed_size_list(dtype)
    ):
        return f"list<{type_name(dtype.value_type)}>"
    if pa.types.is_struct(dtype):
        return "struct<" + ", ".join(f"{f.name}: {type_name(f.type)}" for f in dtype) + ">"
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
