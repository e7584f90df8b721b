"""Labelled demonstrations as the recognition learners read them: one or many, labels, times.

``BehaviorRecognizer``, its calibrator and the diagram decoder all take demonstrations in any
form a user holds them (a ``Demonstration``, a Parquet path, a pyarrow table, a DataFrame) and
read the same two columns from them; these helpers are that one reading, below all three.
"""

from __future__ import annotations

import logging
import math
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from repertoire.demonstration.dataset import FORMAT as DEMO_FORMAT
from repertoire.demonstration.dataset import Demonstration
from repertoire.errors import DemonstrationError

log = logging.getLogger(__name__)


def as_demonstration(source: Any) -> Demonstration:
    """A Demonstration from a Demonstration, a Parquet path, a pyarrow Table or a DataFrame."""
    if isinstance(source, Demonstration):
        return source
    if isinstance(source, str | os.PathLike):
        return Demonstration.read(Path(source))
    import pyarrow as pa

    if not isinstance(source, pa.Table) and hasattr(source, "columns"):
        source = pa.Table.from_pandas(source, preserve_index=False)
    if isinstance(source, pa.Table):
        log.warning("a table without repertoire metadata; assuming the rate from its 't' column")
        return Demonstration(source.replace_schema_metadata(None), {"format": DEMO_FORMAT})
    raise DemonstrationError(
        f"cannot recognise behaviors in a {type(source).__name__}; pass a "
        "Demonstration, a Parquet path, a pyarrow Table or a DataFrame"
    )


def as_demonstrations(demos: Any) -> list[Demonstration]:
    """One demonstration (any form ``as_demonstration`` takes) or a sequence of them, as a list."""
    single = (
        isinstance(demos, str | os.PathLike)
        or hasattr(demos, "columns")
        or hasattr(demos, "column_names")
    )  # a Demonstration, an Arrow table or a DataFrame
    if single:
        return [as_demonstration(demos)]
    if not isinstance(demos, Sequence):
        raise DemonstrationError(
            f"cannot read demonstrations from a {type(demos).__name__}; "
            "pass a Demonstration, a Parquet path, or a list of them"
        )
    return [as_demonstration(d) for d in demos]


def sample_rate(demo: Demonstration) -> float:
    """Control rate [Hz]: from the 't' column when it has one, else the metadata."""
    if demo.has("t") and len(demo) > 2:
        step = float(np.median(np.diff(demo.column("t"))))
        if step > 0 and math.isfinite(step):
            return 1.0 / step
    return demo.rate


def labels_of(demo: Demonstration) -> np.ndarray:
    """The demonstrated behavior of every row, as strings."""
    if not demo.has("label"):
        raise DemonstrationError(
            f"{demo.name} has no 'label' column; training needs the "
            "demonstrated behavior of every row"
        )
    labels = demo.table.column("label").to_pylist()
    if any(v is None for v in labels):
        bad = labels.index(None)
        raise DemonstrationError(f"{demo.name}: 'label' is empty at row {bad}; label every row")
    return np.asarray([str(v) for v in labels])


def times_of(demo: Demonstration) -> np.ndarray:
    """The 't' column, or sample times from the rate."""
    return demo.column("t") if demo.has("t") else np.arange(len(demo)) / demo.rate
