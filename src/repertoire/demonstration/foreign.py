"""Labelled tables from other tools (Parquet or CSV with other column names) as demonstrations.

    >>> from repertoire.demonstration.foreign import read_foreign
    >>> demo = read_foreign(
    ...     "kinesthetic.csv",
    ...     columns={"ee.x": "pos_x", "ee.y": "pos_y", "ee.z": "pos_z", "label": "phase"},
    ...     rate=100.0,                       # the file has no time column: t = row / 100 Hz
    ... )
    >>> demo.columns                          # ['t', 'ee.x', 'ee.y', 'ee.z', 'label']

A recording made elsewhere (a real arm with a wrist force/torque sensor, phase labels drawn by a
person) rarely names its columns as the manipulator schema does (``demonstration.columns.MANIP``:
``ee.x``, ``ee.vx``, ``wrench.fx``, ``label``, ``t``, ...). ``read_foreign`` reads such a table
through a *column mapping* from our names to theirs (a dict, a YAML or JSON mapping file, or the
CLI's repeated ``--column OURS=THEIRS``) into a ``Demonstration`` whose columns carry our names
and types, so every learner reads it as it reads our own recordings. A column of the file that
already has one of our names is taken as it is unless the mapping says otherwise; every other
column of the file is left out.

Time: ``t`` [s] comes from the file (its own ``t``, or the column mapped to it), or, for a file
without one, from ``rate`` [Hz] as ``row / rate``; a file with neither is refused, as is one with
both (say which one holds). **Units are the user's responsibility**: nothing is converted, so map
columns that already hold our units (m, m/s, rad/s, N, N m, s; see
docs/demonstration-format.md), or convert them first.

Checks, each a one-line ``DemonstrationError`` naming the file, the column and the fix: every
name the mapping gives as ours is a manipulator column; every column it names as theirs exists
in the file (the missing ones are listed with the file's columns, the list cut when long); every
numeric column of ours holds numbers, without missing values, NaN or infinities; ``t`` increases.
``label`` may hold strings or numbers (phase ids become their text, ``"2"``).

Channels the file lacks: the recogniser's features each declare the channels they read
(``learning.features``), and a feature whose channels are absent is *left out*, not refused; the
model records it in ``missing_features`` and recognition holds it at its training mean. So a
file with only tool positions and labels trains a recogniser on the geometric features (plane,
line, flatness, extent); a file with none of the channels any feature reads is refused by the
recogniser, naming them. Nothing here fills an absent channel with zeros, which would look like
a measured stand-still.

Derived channels: a file with tool positions but no linear velocity gets ``ee.vx..vz`` as a
smoothed derivative of the positions over ``t``, and one with orientation quaternions but no
angular velocity gets ``ee.wx..wz`` from them (``demonstration.derive``: a Savitzky-Golay
derivative over a window set in seconds, so it does not depend on the sampling rate). Each is
named, with how it was made, in ``meta["derived"]`` and logged at INFO; ``derive=False`` (CLI
``--no-derive``) leaves them out. A channel with no source (the commands ``cmd.*``, the
gripper, angular velocity without orientation) is never invented.
"""

from __future__ import annotations

import logging
import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc

from repertoire.demonstration.columns import MANIP
from repertoire.demonstration.dataset import MAX_DEMONSTRATION_BYTES, Demonstration
from repertoire.demonstration.derive import derive_velocities
from repertoire.demonstration.schema import FORMAT
from repertoire.errors import DemonstrationError, ParameterError
from repertoire.validation import (
    MAX_SHOWN_CHARS,
    check_input,
    parse_json,
    parse_pairs,
    parse_yaml,
    read_text,
    shown,
)

__all__ = [
    "FOREIGN_SUFFIXES",
    "ColumnMap",
    "column_map",
    "is_foreign",
    "parse_column_args",
    "read_foreign",
]

log = logging.getLogger(__name__)

#: the file kinds read: Parquet and comma-separated text (with a header row)
FOREIGN_SUFFIXES = (".parquet", ".pq", ".csv")
#: the highest --rate taken [Hz]; a wrist F/T sensor streams at most a few kHz
MAX_RATE = 100_000.0
#: the largest column-mapping file read (a few hundred bytes is typical)
MAX_MAP_BYTES = 1024 * 1024
#: how many of a file's column names a message lists before it cuts the list
SHOWN_COLUMNS = 12
#: our columns that hold text, not numbers
_TEXT = frozenset(c.name for c in MANIP.columns() if pa.types.is_string(c.dtype))

#: what a column mapping may be: our name -> theirs, or a YAML / JSON file holding one
ColumnMap = Mapping[str, str] | str | os.PathLike[str]


def _listed(names: Sequence[str]) -> str:
    """Names for a message, at most ``SHOWN_COLUMNS`` of them."""
    head = ", ".join(shown(n) for n in names[:SHOWN_COLUMNS])
    more = len(names) - SHOWN_COLUMNS
    return head + (f", ... ({more} more)" if more > 0 else "")


def _groups() -> str:
    """Our column groups for a message: ``t, ee.x/y/z, ...``."""
    return "t, ee.x/y/z, ee.qw/qx/qy/qz, ee.vx/vy/vz, ee.wx/wy/wz, cmd.vx.., wrench.fx.., label"


def parse_column_args(pairs: Sequence[str], flag: str = "--column") -> dict[str, str]:
    """``["ee.x=pos_x", "label=phase"]`` (the CLI's repeated ``--column OURS=THEIRS``) as a
    dict; ParameterError naming the bad pair otherwise."""
    return parse_pairs(pairs, flag, "OURS=THEIRS", "ee.x=pos_x", "columns")


def column_map(columns: ColumnMap | None) -> dict[str, str]:
    """A column mapping (our name -> theirs) from a dict or a YAML / JSON mapping file.

    A file holds one mapping, ``ee.x: pos_x`` per line in YAML or ``{"ee.x": "pos_x"}`` in
    JSON. Our names are checked against the manipulator schema here, so a typo is refused
    before any data is read.
    """
    if columns is None:
        return {}
    if isinstance(columns, str | os.PathLike):
        path = Path(columns)
        text = read_text(
            path,
            what="column mapping file",
            error=DemonstrationError,
            limit=MAX_MAP_BYTES,
            hint="write one with a line `ee.x: pos_x` per column",
        )
        if path.suffix.lower() == ".json":
            data = parse_json(text, source=str(path), error=DemonstrationError)
        else:
            data = parse_yaml(text, source=str(path), error=DemonstrationError)
        where = str(path)
    else:
        data, where = columns, "the column mapping"
    if not isinstance(data, Mapping):
        raise DemonstrationError(
            f"{where} must map our column names to the file's (ee.x: pos_x), got "
            f"{type(data).__name__}"
        )
    out: dict[str, str] = {}
    for ours, theirs in data.items():
        if not isinstance(ours, str) or not isinstance(theirs, str) or not theirs:
            raise DemonstrationError(
                f"{where}: {shown(ours)}: {shown(theirs)} is not a pair of column names; map "
                "each of our names to a column name of the file, as text"
            )
        if MANIP.find(ours) is None:
            raise DemonstrationError(
                f"{where} maps {shown(ours)}, which is no column of a manipulator "
                f"demonstration; map one of ours ({_groups()}; docs/demonstration-format.md)"
            )
        out[ours] = theirs
    return out


def is_foreign(path: str | os.PathLike[str]) -> bool:
    """Whether ``path`` must be read by ``read_foreign`` even without a mapping (a CSV)."""
    return Path(path).suffix.lower() == ".csv"


def _read_table(path: Path) -> pa.Table:
    """The file's table: Parquet or CSV by the suffix."""
    suffix = path.suffix.lower()
    if suffix not in FOREIGN_SUFFIXES:
        raise DemonstrationError(
            f"{path}: cannot tell the kind of table from the suffix {suffix or '(none)'}; "
            f"rename it to .parquet or .csv"
        )
    try:
        if suffix == ".csv":
            from pyarrow import csv

            return csv.read_csv(path)
        import pyarrow.parquet as pq

        return pq.read_table(path)
    except (pa.ArrowException, OSError, ValueError) as err:
        reason = str(err).splitlines()[0][:MAX_SHOWN_CHARS] if str(err) else type(err).__name__
        kind = "CSV" if suffix == ".csv" else "Parquet"
        raise DemonstrationError(
            f"{path} is not a readable {kind} file ({reason}); write it with pandas or pyarrow"
        ) from None


def _numeric(path: Path, ours: str, theirs: str, column: pa.ChunkedArray) -> np.ndarray:
    """The column as float64, or a one-line refusal naming it."""
    named = f"column {theirs!r}" + (f" (mapped to {ours!r})" if ours != theirs else "")
    dtype = column.type
    if not (
        pa.types.is_floating(dtype)
        or pa.types.is_integer(dtype)
        or pa.types.is_boolean(dtype)
        or pa.types.is_null(dtype)
    ):
        sample = next((v for v in column.to_pylist() if v is not None), None)
        raise DemonstrationError(
            f"{path}: {named} holds {dtype} values such as {shown(sample)}, but {ours!r} must "
            "be a number; map a numeric column to it or convert that one"
        )
    if column.null_count:
        first = int(np.argmax(column.is_null().to_numpy(zero_copy_only=False)))
        raise DemonstrationError(
            f"{path}: {named} has {column.null_count} missing values (the first at row "
            f"{first}); fill or drop those rows"
        )
    values = column.to_numpy(zero_copy_only=False).astype(float)
    if not np.all(np.isfinite(values)):
        bad = int(np.argmax(~np.isfinite(values)))
        raise DemonstrationError(
            f"{path}: {named} holds a non-finite value ({values[bad]}) at row {bad}; "
            "fill or drop that row"
        )
    return values


def _ours(name: str, values: np.ndarray) -> pa.Array:
    """Numbers as an Arrow array of our column ``name``'s declared type."""
    dtype = MANIP.column(name).dtype
    return pa.array(np.asarray(values, dtype=dtype.to_pandas_dtype()), type=dtype)


def _check_rate(rate: Any) -> float:
    if (
        isinstance(rate, bool)
        or not isinstance(rate, int | float | np.integer | np.floating)
        or not math.isfinite(rate)
        or not 0 < rate <= MAX_RATE
    ):
        raise ParameterError(
            f"the rate must be a number of samples per second in (0, {MAX_RATE:g}] Hz, got "
            f"{shown(rate)}",
            param="rate",
        )
    return float(rate)


def read_foreign(
    path: str | os.PathLike[str],
    columns: ColumnMap | None = None,
    rate: float | None = None,
    derive: bool = True,
) -> Demonstration:
    """Read a labelled Parquet or CSV table with other column names as a manipulator
    demonstration.

    ``columns`` maps our names to the file's (``{"ee.x": "pos_x", "label": "phase"}``), or
    is the path of a YAML / JSON file holding that mapping; ``rate`` [Hz] builds ``t`` for a
    file without a time column. See the module docstring for what is checked, what is left
    to the user (units) and what happens to features whose channels the file lacks.
    ``derive`` (default on) derives tool velocities the file lacks from its tool poses
    (``demonstration.derive``), named in ``meta["derived"]``; ``derive=False`` leaves them out.
    """
    mapping = column_map(columns)
    if rate is not None:
        rate = _check_rate(rate)
    path = check_input(
        path,
        what="demonstration file",
        error=DemonstrationError,
        limit=MAX_DEMONSTRATION_BYTES,
        hint="pass a Parquet or CSV file with a header row",
    )
    table = _read_table(path)
    available = list(table.column_names)
    absent = [theirs for theirs in mapping.values() if theirs not in available]
    if absent:
        wanted = [f"{o}={t}" for o, t in mapping.items() if t in absent]
        raise DemonstrationError(
            f"{path} has no column {_listed(absent)} (mapped as {_listed(wanted)}); its "
            f"columns are {_listed(available)}; fix the mapping"
        )
    twice = sorted({n for n in available if available.count(n) > 1})
    if twice:
        raise DemonstrationError(
            f"{path} has more than one column named {_listed(twice)}; give each column of "
            "the file its own name"
        )
    sources = dict(mapping)
    for name in available:  # the file's columns that already carry our names
        if name not in sources and MANIP.find(name) is not None:
            sources[name] = name
    if not sources:
        raise DemonstrationError(
            f"{path} has none of our column names and no mapping was given; its columns are "
            f"{_listed(available)}; map them with --column OURS=THEIRS (Python: columns=...)"
        )
    arrays: dict[str, Any] = {}
    for ours in [c.name for c in MANIP.columns() if c.name in sources]:  # schema order
        theirs, column = sources[ours], table.column(sources[ours])
        if ours in _TEXT:
            arrays[ours] = pc.cast(column, pa.string()).combine_chunks()
        else:
            arrays[ours] = _ours(ours, _numeric(path, ours, theirs, column))
    if "t" in arrays:
        if rate is not None:
            raise DemonstrationError(
                f"{path} has a time column ({sources['t']!r}) and a rate was given too; drop "
                "--rate (rate=) to use the file's times, or leave 't' out of the mapping"
            )
        t = arrays["t"].to_numpy(zero_copy_only=False)
        if len(t) > 1 and not np.all(np.diff(t) > 0):
            bad = int(np.argmax(~(np.diff(t) > 0))) + 1
            raise DemonstrationError(
                f"{path}: time column {sources['t']!r} does not increase at row {bad}; sort the "
                "rows by time, or drop 't' from the mapping and give --rate"
            )
        steps = np.diff(t)
        rate = float(1.0 / np.median(steps)) if len(steps) else 1.0
    elif rate is None:
        raise DemonstrationError(
            f"{path} has no time column 't'; map one (--column t=THEIRS, in seconds) or give "
            "the sampling rate (--rate HZ, Python: rate=)"
        )
    else:
        arrays = {"t": _ours("t", np.arange(table.num_rows) / rate), **arrays}
    derived: dict[str, str] = {}
    if derive:
        times = arrays["t"].to_numpy(zero_copy_only=False).astype(float)
        poses = {
            n: arrays[n].to_numpy(zero_copy_only=False).astype(float)
            for n in arrays
            if n.startswith("ee.")
        }
        values, derived = derive_velocities(times, poses)
        arrays.update({n: _ours(n, v) for n, v in values.items()})
    meta: dict[str, Any] = {
        "format": FORMAT,
        "rate": rate,
        "source": {"path": str(path), "columns": dict(sources)},
        "units": {"length": "m", "angle": "rad", "time": "s", "force": "N", "torque": "N m"},
    }
    required = [c.name for c in MANIP.columns() if c.required]
    if all(name in arrays for name in required):
        meta["kind"] = "manip"
    if derived:
        meta["derived"] = derived
    order = [c.name for c in MANIP.columns() if c.name in arrays]  # schema order, "t" first
    demo = Demonstration(pa.table({n: arrays[n] for n in order}), meta, path)
    unmapped = [n for n in available if n not in set(sources.values())]
    log.info(
        "%s: read %d rows, columns %s%s",
        path,
        len(demo),
        ", ".join(order),
        f" (left out: {_listed(unmapped)})" if unmapped else "",
    )
    if derived:
        log.info(
            "%s: derived %s (no such column in the file; derive=False / --no-derive leaves "
            "them out)",
            path,
            "; ".join(f"{n}: {how}" for n, how in derived.items()),
        )
    return demo
