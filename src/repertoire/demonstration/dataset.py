"""``Demonstration``: one recorded run as a table, stored as one Parquet file.

    >>> demo = Demonstration.read("keep-right.parquet")
    >>> demo.column("cmd.v"), demo.votes("avoid"), demo.laser().shape   # (T,), (T, 2), (T, 181)

One row per control step; row i holds the observation at pose i and the command issued from it.
Column names are flat and dotted (``pose.x``, ``vote.avoid.x``, ``active.avoid``); the schema
metadata key ``repertoire`` holds JSON describing the recording (format, kind, rate, robot,
world, teacher, seed, software, sensors). The columns of each kind are declared once in
``demonstration.columns`` (``NAV``, ``MANIP``): ``read`` validates a file against its kind's
declaration, ``from_columns`` gives declared columns their declared types, and
docs/demonstration-format.md is rendered from it. Every learner reads this one table.
"""

from __future__ import annotations

import json
import logging
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from repertoire.demonstration.columns import NAV, check_table, find_column, schema_for
from repertoire.demonstration.schema import FORMAT, Schema, list_array
from repertoire.errors import DemonstrationError
from repertoire.files import atomic_path
from repertoire.validation import MAX_SHOWN_CHARS, check_input, parse_json

__all__ = ["FORMAT", "METADATA_KEY", "Demonstration", "list_array", "vote_columns"]

log = logging.getLogger(__name__)

METADATA_KEY = b"repertoire"
#: Largest demonstration file read (4 GiB): an hour of navigation at 10 Hz is about 50 MB.
MAX_DEMONSTRATION_BYTES = 4 * 1024 * 1024 * 1024
#: Largest 'repertoire' metadata read (16 MiB): ours is a few KB to a few hundred KB.
MAX_METADATA_BYTES = 16 * 1024 * 1024


def vote_columns(primitive: str) -> tuple[str, ...]:
    """The columns a primitive contributes (``NAV``'s primitive family): its vote's x and y,
    and its precondition."""
    return tuple(
        name
        for group in NAV.groups(primitive=[primitive])
        if group.member == primitive
        for name in group.names
    )


@dataclass
class Demonstration:
    """A recorded run: an Arrow table of per-step columns plus its metadata dict."""

    table: pa.Table
    meta: dict[str, Any] = field(default_factory=dict)
    path: Path | None = None

    # -- construction and IO -------------------------------------------------------------------
    @classmethod
    def from_columns(
        cls, columns: Mapping[str, Any], meta: Mapping[str, Any], schema: Schema | None = None
    ) -> Demonstration:
        """Build from a mapping of column name to array (or Arrow array) and metadata.

        A column the schemas declare (``schema``, else any kind's) gets its declared type;
        any other column the type NumPy gives it.
        """
        arrays, names = [], []
        for name, values in columns.items():
            column = schema.find(name) if schema is not None else find_column(name)
            if isinstance(values, pa.Array | pa.ChunkedArray):
                arrays.append(values)
            elif column is not None:
                arrays.append(column.to_arrow(values))
            else:
                arrays.append(pa.array(np.asarray(values)))
            names.append(name)
        meta = {"format": FORMAT, **dict(meta)}
        return cls(pa.Table.from_arrays(arrays, names=names), meta)

    @classmethod
    def read(cls, path: str | os.PathLike[str]) -> Demonstration:
        """Read a demonstration Parquet file; a file without our metadata gets defaults.

        The table is checked against its kind's schema (``columns.check_table``): a missing
        required column or a column of the wrong type is a one-line DemonstrationError.
        """
        path = check_input(
            path,
            what="demonstration file",
            error=DemonstrationError,
            limit=MAX_DEMONSTRATION_BYTES,
            hint="record one with `repertoire record`",
        )
        try:
            table = pq.read_table(path)
        except (pa.ArrowException, OSError, ValueError) as err:
            reason = str(err).splitlines()[0][:MAX_SHOWN_CHARS] if str(err) else type(err).__name__
            raise DemonstrationError(
                f"{path} is not a readable Parquet file ({reason}); pass a file written by "
                "`repertoire record` or by pyarrow/pandas"
            ) from None
        raw = (table.schema.metadata or {}).get(METADATA_KEY)
        if raw is None:
            log.warning("%s has no 'repertoire' metadata; assuming 10 Hz and unknown sensors", path)
            meta: dict[str, Any] = {"format": FORMAT, "rate": 10.0}
        else:
            if len(raw) > MAX_METADATA_BYTES:
                raise DemonstrationError(
                    f"{path} has {len(raw)} bytes of 'repertoire' metadata, at most "
                    f"{MAX_METADATA_BYTES}; re-record it"
                )
            meta = parse_json(
                raw,
                source=f"{path}: the 'repertoire' metadata",
                error=DemonstrationError,
                what="JSON",
                hint="re-record it",
            )
            if not isinstance(meta, dict):
                raise DemonstrationError(
                    f"{path} has 'repertoire' metadata that is not a JSON object; re-record it"
                )
        check_table(table.schema, meta, str(path))
        _check_nulls(table, meta, str(path))
        return cls(table.replace_schema_metadata(None), meta, path)

    def validate(self) -> None:
        """Check the table against its kind's schema, as ``read`` does; DemonstrationError if
        not."""
        check_table(self.table.schema, self.meta, self.name)

    def write(self, path: str | os.PathLike[str]) -> Path:
        """Write atomically as Parquet with the metadata under the 'repertoire' key."""
        path = Path(path)
        table = self.table.replace_schema_metadata({METADATA_KEY: json.dumps(self.meta)})
        with atomic_path(path) as tmp:
            pq.write_table(table, tmp, compression="zstd")
        self.path = path
        return path

    # -- access --------------------------------------------------------------------------------
    def __len__(self) -> int:
        return self.table.num_rows

    @property
    def name(self) -> str:
        """A short name for messages: the file name, or the teacher."""
        return self.path.name if self.path else str(self.meta.get("teacher", "demonstration"))

    @property
    def rate(self) -> float:
        """Control rate [Hz]."""
        return float(self.meta.get("rate", 10.0))

    @property
    def columns(self) -> list[str]:
        """All column names."""
        return list(self.table.column_names)

    def has(self, name: str) -> bool:
        """Whether the column ``name`` exists."""
        return name in self.table.column_names

    def column(self, name: str) -> np.ndarray:
        """One scalar column as a NumPy array; names the column when it is missing."""
        if name not in self.table.column_names:
            raise DemonstrationError(
                f"{self.name} has no column {name!r}; re-record it with a repertoire that "
                f"includes it (columns present: {', '.join(self.columns[:12])}"
                f"{', ...' if len(self.columns) > 12 else ''})"
            )
        return self.table.column(name).to_numpy(zero_copy_only=False)

    @property
    def primitives(self) -> list[str]:
        """Primitives whose votes were recorded, in column order."""
        return [
            c[len("vote.") : -len(".x")]
            for c in self.table.column_names
            if c.startswith("vote.") and c.endswith(".x")
        ]

    def votes(self, primitive: str) -> np.ndarray:
        """The primitive's recorded votes, shape (T, 2)."""
        x, y, _ = vote_columns(primitive)
        return np.column_stack((self.column(x), self.column(y)))

    def active(self, primitive: str) -> np.ndarray:
        """Whether the primitive's precondition held, shape (T,)."""
        return self.column(vote_columns(primitive)[2]).astype(bool)

    def poses(self) -> np.ndarray:
        """Robot poses x, y, theta, shape (T, 3)."""
        return np.column_stack([self.column(c) for c in ("pose.x", "pose.y", "pose.theta")])

    def commands(self) -> np.ndarray:
        """Commands issued (v, omega), shape (T, 2)."""
        return np.column_stack((self.column("cmd.v"), self.column("cmd.omega")))

    def laser(self) -> np.ndarray:
        """Laser ranges, shape (T, n_beams)."""
        return self._matrix("obs.laser")

    def sonar(self) -> np.ndarray:
        """Sonar ranges, shape (T, 16)."""
        return self._matrix("obs.sonar")

    def blobs(self) -> list[list[dict[str, Any]]]:
        """Blob detections per row: lists of {color, bearing, range}."""
        if not self.has("obs.blobs"):
            self.column("obs.blobs")
        return self.table.column("obs.blobs").to_pylist()

    def _matrix(self, name: str) -> np.ndarray:
        if not self.has(name):
            self.column(name)
        chunked = self.table.column(name).combine_chunks()
        if len(chunked) == 0:
            return np.zeros((0, 0))
        width = len(chunked[0].values) if chunked[0].is_valid else 0
        flat = chunked.flatten().to_numpy(zero_copy_only=False)
        if flat.size != len(chunked) * width:
            raise DemonstrationError(
                f"{self.name}: column {name!r} has rows of different lengths; re-record it"
            )
        return flat.reshape(len(chunked), width).astype(float)

    def require_rows(self, minimum: int = 1) -> None:
        """Raise unless the demonstration holds at least ``minimum`` rows."""
        if len(self) < minimum:
            raise DemonstrationError(
                f"{self.name} has {len(self)} rows, at least {minimum} needed; record a longer "
                "run (--steps)"
            )

    def check_finite(self, names: list[str]) -> None:
        """Raise naming the first of ``names`` that holds a NaN or infinity."""
        for name in names:
            values = self.column(name)
            if values.dtype.kind == "f" and not np.all(np.isfinite(values)):
                bad = int(np.argmax(~np.isfinite(values)))
                raise DemonstrationError(
                    f"{self.name}: column {name!r} holds a non-finite value at row {bad}; "
                    "re-record the demonstration or drop that row"
                )


def _check_nulls(table: pa.Table, meta: Mapping[str, Any], where: str) -> None:
    """Refuse missing values (nulls) in a declared column that holds a value in every row.

    A null in ``pose.x`` or ``active.avoid`` would reach a learner as ``None`` (an object
    array, or False after ``astype(bool)``): silently wrong data, so it is refused here.
    """
    kind = schema_for(meta, table.column_names)
    for name in table.column_names:
        column = kind.find(name) if kind is not None else find_column(name)
        if column is None or column.nullable:
            continue
        nulls = table.column(name).null_count
        if nulls:
            raise DemonstrationError(
                f"{where}: column {name!r} holds {nulls} missing values (null), but a "
                f"demonstration has a value in every row of it; re-record it, or fill or drop "
                "those rows"
            )
