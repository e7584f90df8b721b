"""The paper's post-processing of per-sample labels: the sliding-window vote and the diagram.

    >>> vote(["a", "a", "b", "a", "b", "b", "b"], window=3, hits=2)
    array(['a', 'a', 'a', 'a', 'b', 'b', 'b'], dtype='<U1')
    >>> final, diagram = post_process(raw, t, window=15, hits=13)   # labels and the diagram

A behavior takes over when it has ``hits`` of the last ``window`` raw votes (eqs. 8-10); the
vote can be moved back by its own delay for offline use; the diagram joins a stand-still
shorter than ``MAX_PAUSE`` between two segments of one behavior with them. Any per-sample
classifier's labels (the SVM's, a forest's) are post-processed this way.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from repertoire.errors import ParameterError
from repertoire.learning.diagram import BehaviorDiagram, DiagramSegment


def first_appearance(values: np.ndarray, start: Sequence[str] = ()) -> list[str]:
    """``start`` followed by the values not in it, in order of first appearance."""
    order = list(start)
    order += [v for v in dict.fromkeys(values.tolist()) if v not in order]
    return order


def check_vote(window: int, hits: int, length: int | None = None) -> None:
    """Raise ParameterError unless 1 <= hits <= window (<= length, when given)."""
    for name, value in (("window", window), ("hits", hits)):
        if isinstance(value, bool) or int(value) != value or value < 1:
            raise ParameterError(
                f"vote {name} must be a whole number >= 1, got {value}", param=name
            )
    if hits > window:
        raise ParameterError(
            f"hits {hits} is greater than the vote window {window}; use "
            f"hits <= window (the paper uses window 15, hits 13)",
            param="hits",
        )
    if length is not None and window > length:
        raise ParameterError(
            f"vote window {window} is longer than the demonstration "
            f"({length} samples); use a window of at most {length}",
            param="window",
        )


def vote(
    raw_labels: Sequence[str] | np.ndarray,
    window: int = 15,
    hits: int = 13,
    labels: Sequence[str] | None = None,
    compensate: bool = False,
) -> np.ndarray:
    """Final labels: change only when a class has >= hits of the last window raw votes (eq. 10).

    ``compensate`` (offline use) moves every change back by hits - 1 samples, the delay the
    vote adds, so the final labels line up with the raw ones instead of lagging them.
    """
    raw = np.asarray(raw_labels).astype(str)
    check_vote(window, hits, len(raw))
    order = first_appearance(raw, labels if labels is not None else ())
    values, inverse = np.unique(raw, return_inverse=True)
    codes = np.array([order.index(v) for v in values.tolist()], dtype=np.intp)[inverse]
    onehot = np.zeros((len(raw) + 1, len(order)), dtype=np.int32)
    onehot[np.arange(1, len(raw) + 1), codes] = 1
    totals = np.cumsum(onehot, axis=0)  # eq. 9 unrolled: c_k = S_k - S_{k-n}
    rows = np.arange(1, len(raw) + 1)
    counts = totals[rows] - totals[np.maximum(rows - int(window), 0)]  # eq. 8
    best = np.argmax(counts, axis=1)
    reached = counts[np.arange(len(raw)), best] >= hits
    last = np.maximum.accumulate(np.where(reached, np.arange(len(raw)), -1))
    final = np.where(last >= 0, best[np.maximum(last, 0)], codes[0])
    if compensate and hits > 1:
        final = np.concatenate([final[hits - 1 :], np.repeat(final[-1:], hits - 1)])
    return np.asarray(order)[final]


#: Stand-still shorter than this [s] between two segments of one behavior is a hesitation inside
#: it. Our scripted teachers hesitate for up to 0.9 s; a person guiding an arm pauses for about as
#: long. The paper's task sequences have no stand-still between two segments of one behavior.
MAX_PAUSE = 1.0


def post_process(
    raw: Sequence[str] | np.ndarray,
    t: Sequence[float] | np.ndarray,
    window: int = 15,
    hits: int = 13,
    labels: Sequence[str] | None = None,
    compensate: bool = True,
    max_pause: float = MAX_PAUSE,
    task: str | None = None,
) -> tuple[np.ndarray, BehaviorDiagram]:
    """Final labels and the diagram of per-sample raw labels: the paper's post-processing.

    The vote (``vote``; ``compensate`` undoes its delay), then the diagram of the final labels,
    each segment with its ``confidence`` (the fraction of its raw labels that agree), and a
    stand-still shorter than ``max_pause`` [s] between two segments of one behavior joined with
    them (``BehaviorDiagram.without_pauses``; 0 keeps every pause). Any per-sample classifier's
    labels can be post-processed this way, not only the SVM's.
    """
    raw = np.asarray(raw).astype(str)
    t = np.asarray(t, dtype=float)
    final = vote(raw, window, hits, labels, compensate=compensate)
    rough = BehaviorDiagram.from_labels(t, final, task=task)
    change = np.concatenate([[0], np.flatnonzero(final[1:] != final[:-1]) + 1, [len(final)]])
    segments = [
        DiagramSegment(
            s.label, s.start, s.end, {"confidence": round(float(np.mean(raw[a:b] == s.label)), 4)}
        )
        for s, a, b in zip(rough.segments, change[:-1], change[1:], strict=True)
    ]
    diagram = BehaviorDiagram(segments, task).without_pauses(max_pause)
    if len(diagram) < len(segments):
        final = diagram.labels_at(t).astype(final.dtype)
    return final, diagram
