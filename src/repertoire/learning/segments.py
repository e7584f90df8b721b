"""Segmentation of a demonstration where any primitive's precondition changes (paper IV-A).

Every segment is a run of consecutive rows with one context, the set of primitives whose
preconditions hold; the fusion learner estimates one set of weights per context from all the
segments that share it.

    >>> import numpy as np
    >>> active = np.array([[1, 0], [1, 0], [1, 1], [0, 0]], dtype=bool)
    >>> [(s.start, s.stop, sorted(s.context)) for s in segment(active, ["avoid", "wander"])]
    [(0, 2, ['avoid']), (2, 3, ['avoid', 'wander']), (3, 4, [])]

A context with no active primitive is a segment too; learners skip it, since nothing votes there.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from repertoire.demonstration.dataset import Demonstration


@dataclass(frozen=True)
class Segment:
    """Rows ``start`` to ``stop`` (exclusive) of demonstration ``demo``, all in one context."""

    demo: int  # index of the demonstration in the list that was segmented
    start: int  # first row
    stop: int  # one past the last row
    context: frozenset[str]  # names of the primitives active on every row of the segment

    def __len__(self) -> int:
        return self.stop - self.start


def segment(active: np.ndarray, names: Sequence[str], demo: int = 0) -> list[Segment]:
    """Split the rows of a (T, N) precondition matrix wherever any column changes value.

    Boundaries are the rows t where active[t] != active[t - 1] in some column, found with one
    ``np.diff`` over the whole matrix; ``names`` names the N columns.
    """
    active = np.asarray(active, dtype=bool)
    if active.ndim != 2 or active.shape[1] != len(names):
        raise ValueError(
            f"active must be (T, {len(names)}) for {len(names)} names, got shape {active.shape}"
        )
    rows = active.shape[0]
    if rows == 0:
        return []
    changed = np.any(np.diff(active.view(np.int8), axis=0) != 0, axis=1)
    bounds = np.concatenate(([0], np.flatnonzero(changed) + 1, [rows]))
    labels = np.asarray(names, dtype=object)
    return [
        Segment(demo, int(start), int(stop), frozenset(labels[active[start]].tolist()))
        for start, stop in itertools.pairwise(bounds)
    ]


def segments_of(demos: Sequence[Demonstration], names: Sequence[str]) -> list[Segment]:
    """The segments of every demonstration in order, each tagged with its index in ``demos``."""
    segments: list[Segment] = []
    for index, demo in enumerate(demos):
        if not names:
            continue
        active = np.column_stack([demo.active(name) for name in names])
        segments.extend(segment(active, names, demo=index))
    return segments
