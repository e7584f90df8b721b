"""The paper's post-processing of per-sample labels: the sliding-window vote and the diagram.

    >>> vote(["a", "a", "b", "a", "b", "b", "b"], window=3, hits=2)
    array(['a', 'a', 'a', 'a', 'b', 'b', 'b'], dtype='<U1')
    >>> final, diagram = post_process(raw, t, window=0.3, hits=13 / 15)   # seconds, fraction

A behavior takes over when it has ``hits`` of the last ``window`` raw votes (eqs. 8-10); the
vote can be moved back by its own delay for offline use. ``vote`` counts in samples (the paper's
equations); ``post_process`` takes the window in SECONDS and hits as a FRACTION of it and turns
them into samples from the demonstration's own ``t`` (``vote_samples``), so a 400 Hz recording
votes over the same 0.3 s as a 50 Hz one, not over 0.04 s. The diagram joins a stand-still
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
    vote adds, so the final labels line up with the raw ones instead of lagging them, and the
    rows before any class first reaches the hits take that class rather than the first raw
    label.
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
    # before any class reaches the hits: the first raw label online; offline, the class that
    # first reaches them (the first raw labels come from partial windows and may be wrong)
    initial = best[int(np.argmax(reached))] if compensate and reached.any() else codes[0]
    final = np.where(last >= 0, best[np.maximum(last, 0)], initial)
    if compensate and hits > 1:
        final = np.concatenate([final[hits - 1 :], np.repeat(final[-1:], hits - 1)])
    return np.asarray(order)[final]


#: Stand-still shorter than this [s] between two segments of one behavior is a hesitation inside
#: it. Our scripted teachers hesitate for up to 1 s, and the recognised stand-still adds the
#: slowing down and speeding up around it (1.44 s on validation seed 209); 1.5 and 2 s scored
#: alike on the validation seeds 200-209, 1 s lost 4 of their 40 sequences. The paper's task
#: sequences have no stand-still between two segments of one behavior.
MAX_PAUSE = 2.0
#: [s] the vote window and the fraction of it a behavior must hold to take over: the paper's
#: 15 samples and 13 hits at its 50 Hz, in seconds and as a fraction, so any rate votes alike
VOTE_WINDOW_S = 0.3
VOTE_HITS = 13 / 15
#: [s] a final segment shorter than this is a flicker, given to a neighbour (chosen on the
#: validation seeds 200-209 of the widened demonstrator, see docs/recognition.md)
MIN_SEGMENT = 0.5
#: [s] the longest vote window taken (a longer one is an old-style window in samples)
MAX_VOTE_WINDOW_S = 5.0


def check_vote_seconds(window: float, hits: float) -> None:
    """Raise ParameterError unless 0 < ``window`` <= ``MAX_VOTE_WINDOW_S`` seconds and
    0 < ``hits`` <= 1 (a fraction of the window).

    An old-style whole number of hits (``--hits 13``) is refused first, with its equivalent
    fraction (of the old window in samples when that is given too, else of the paper's 15).
    """
    if not _positive(hits) or hits > 1:
        if _positive(hits) and hits > 1:
            of = int(window) if _positive(window) and float(window).is_integer() else 15
            of = of if of >= hits else 15
            raise ParameterError(
                f"hits is now a fraction of the vote window, not a count: {hits:g} of {of} "
                f"samples is --hits {hits / of:.3f} (and --window is in seconds: 15 samples "
                f"at 50 Hz are --window {VOTE_WINDOW_S:g})",
                param="hits",
            )
        raise ParameterError(
            f"vote hits must be a fraction of the window in (0, 1], got {hits!r} (the "
            f"paper's 13 of 15 is {VOTE_HITS:.3f})",
            param="hits",
        )
    if not _positive(window) or window > MAX_VOTE_WINDOW_S:
        raise ParameterError(
            f"vote window must be a number of seconds in (0, {MAX_VOTE_WINDOW_S:g}], got "
            f"{window!r}; it is in seconds, not samples: the paper's 15 samples at 50 Hz are "
            f"--window {VOTE_WINDOW_S:g}",
            param="window",
        )


def _positive(value: object) -> bool:
    return (
        isinstance(value, int | float | np.integer | np.floating)
        and not isinstance(value, bool)
        and bool(np.isfinite(value))
        and bool(value > 0)
    )


def vote_samples(
    t: Sequence[float] | np.ndarray, window: float = VOTE_WINDOW_S, hits: float = VOTE_HITS
) -> tuple[int, int]:
    """The vote's window and hits in samples of a demonstration with times ``t``.

    ``window`` [s] becomes round(window / dt) samples (dt the median step, at least 1) and
    ``hits`` (a fraction) ceil(hits * that), at least 1: 0.3 s and 13/15 are the paper's 15 and
    13 at 50 Hz, 150 and 130 at 500 Hz.
    """
    check_vote_seconds(window, hits)
    t = np.asarray(t, dtype=float)
    steps = np.diff(t)
    step = float(np.median(steps)) if len(steps) else 1.0
    if not (step > 0 and np.isfinite(step)):
        raise ParameterError("the demonstration's times do not increase; sort its rows by 't'")
    n = max(1, round(float(window) / step))
    h = min(n, max(1, int(np.ceil(float(hits) * n - 1e-9))))
    return n, h


def post_process(
    raw: Sequence[str] | np.ndarray,
    t: Sequence[float] | np.ndarray,
    window: float = VOTE_WINDOW_S,
    hits: float = VOTE_HITS,
    labels: Sequence[str] | None = None,
    compensate: bool = True,
    max_pause: float = MAX_PAUSE,
    task: str | None = None,
    min_segment: float = MIN_SEGMENT,
) -> tuple[np.ndarray, BehaviorDiagram]:
    """Final labels and the diagram of per-sample raw labels: the paper's post-processing.

    ``window`` is in seconds and ``hits`` a fraction of it; they become samples of this
    demonstration by ``vote_samples`` (from its own ``t``), so every rate votes over the same
    time. The vote (``vote``; ``compensate`` undoes its delay), then the diagram of the final
    labels, each segment with its ``confidence`` (the fraction of its raw labels that agree), and a
    stand-still shorter than ``max_pause`` [s] between two segments of one behavior joined with
    them (``BehaviorDiagram.without_pauses``; 0 keeps every pause). Before the diagram, a
    segment of the final labels shorter than ``min_segment`` [s] is given to a neighbour
    (``absorb_short``; 0 keeps every segment). Any per-sample classifier's labels can be
    post-processed this way, not only the SVM's.
    """
    raw = np.asarray(raw).astype(str)
    t = np.asarray(t, dtype=float)
    n, h = vote_samples(t, window, hits)
    if n > len(raw):
        longest = float(t[-1] - t[0]) if len(t) > 1 else 0.0
        raise ParameterError(
            f"vote window {window:g} s ({n} samples) is longer than the demonstration "
            f"({len(raw)} samples, {longest:.3g} s); use a shorter --window",
            param="window",
        )
    final = vote(raw, n, h, labels, compensate=compensate)
    return diagram_of(raw, absorb_short(final, raw, t, min_segment), t, max_pause, task)


def diagram_of(
    raw: np.ndarray,
    final: np.ndarray,
    t: np.ndarray,
    max_pause: float = MAX_PAUSE,
    task: str | None = None,
) -> tuple[np.ndarray, BehaviorDiagram]:
    """The diagram of final labels (however they were decided), each segment's confidence the
    fraction of its raw labels that agree, and pauses shorter than ``max_pause`` [s] joined."""
    raw = np.asarray(raw).astype(str)
    final = np.asarray(final).astype(str)
    t = np.asarray(t, dtype=float)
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


def absorb_short(
    final: np.ndarray, raw: np.ndarray, t: np.ndarray, min_segment: float = MIN_SEGMENT
) -> np.ndarray:
    """The final labels with every segment shorter than ``min_segment`` [s] given to a neighbour.

    The shortest such segment goes first, to the neighbour its raw labels favour (the longer
    one on a tie; the only one at either end of the demonstration), and a segment between two
    of the same behavior joins them; repeated until none is left. Behaviors of the paper's
    tasks last a second or more, while a flicker of the classifier that outvotes the hits for
    a moment (a 0.3 s turning where the tool stops at the end) does not.
    """
    if not min_segment > 0 or len(final) < 2:
        return final
    final = np.asarray(final).copy()
    steps = np.diff(np.asarray(t, dtype=float))
    step = float(np.median(steps)) if len(steps) else 1.0
    while True:
        change = np.concatenate([[0], np.flatnonzero(final[1:] != final[:-1]) + 1, [len(final)]])
        if len(change) <= 2:
            return final
        starts, ends = change[:-1], change[1:]
        durations = (ends - starts) * step
        k = int(np.argmin(durations))
        if durations[k] >= min_segment:
            return final
        a, b = starts[k], ends[k]
        left = final[a - 1] if k > 0 else None
        right = final[b] if k < len(starts) - 1 else None
        if left is None or right is None:
            final[a:b] = right if left is None else left
            continue
        votes = {lab: int(np.sum(raw[a:b] == lab)) for lab in (left, right)}
        if votes[left] == votes[right]:
            pick = left if durations[k - 1] >= durations[k + 1] else right
        else:
            pick = left if votes[left] > votes[right] else right
        final[a:b] = pick
