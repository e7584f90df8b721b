"""Segmentation splits a demonstration exactly where a precondition changes (paper IV-A)."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from repertoire.learning.segments import Segment, segment, segments_of
from repertoire.learning.synthetic import demonstration_from_votes

NAMES = ["avoid", "wander", "attract"]


def test_splits_at_every_change_and_nowhere_else():
    active = np.array(
        [
            [1, 0, 0],
            [1, 0, 0],
            [1, 1, 0],  # wander turns on
            [1, 1, 0],
            [1, 1, 0],
            [0, 1, 1],  # two change at once: one boundary
            [0, 0, 0],  # nothing active: a segment too
            [1, 0, 0],
        ],
        dtype=bool,
    )
    segments = segment(active, NAMES, demo=4)
    assert [(s.start, s.stop) for s in segments] == [(0, 2), (2, 5), (5, 6), (6, 7), (7, 8)]
    assert [s.context for s in segments] == [
        frozenset({"avoid"}),
        frozenset({"avoid", "wander"}),
        frozenset({"wander", "attract"}),
        frozenset(),
        frozenset({"avoid"}),
    ]
    assert all(s.demo == 4 for s in segments)
    assert sum(len(s) for s in segments) == len(active)


def test_segments_tile_the_rows_and_hold_one_context_each():
    rng = np.random.default_rng(3)
    active = rng.random((500, 3)) < np.array([0.97, 0.5, 0.1])
    active = np.repeat(active, rng.integers(1, 6, 500), axis=0)  # runs of random length
    segments = segment(active, NAMES)
    assert segments[0].start == 0 and segments[-1].stop == len(active)
    for before, after in itertools.pairwise(segments):
        assert before.stop == after.start
        assert before.context != after.context  # a boundary only where something changed
    for s in segments:
        rows = active[s.start : s.stop]
        assert (rows == rows[0]).all()
        assert s.context == frozenset(n for n, on in zip(NAMES, rows[0], strict=True) if on)


def test_constant_preconditions_give_one_segment_and_no_rows_none():
    assert segment(np.ones((7, 3), dtype=bool), NAMES) == [Segment(0, 0, 7, frozenset(NAMES))]
    assert segment(np.zeros((0, 3), dtype=bool), NAMES) == []


def test_shape_must_match_the_names():
    with pytest.raises(ValueError, match=r"\(T, 3\)"):
        segment(np.ones((4, 2), dtype=bool), NAMES)


def test_segments_of_several_demonstrations_never_cross_a_file():
    first = np.array([[1, 0], [1, 0], [1, 1]], dtype=bool)
    second = np.array([[1, 1], [0, 1]], dtype=bool)
    demos = [
        demonstration_from_votes(
            np.zeros((len(a), 2, 2)),
            np.tile([1.0, 0.0], (len(a), 1)),
            ["avoid", "wander"],
            active=a,
        )
        for a in (first, second)
    ]
    segments = segments_of(demos, ["avoid", "wander"])
    assert [(s.demo, s.start, s.stop) for s in segments] == [
        (0, 0, 2),
        (0, 2, 3),
        (1, 0, 1),
        (1, 1, 2),
    ]
    # the same context at the end of one demo and the start of the next stays two segments
    assert segments[1].context == segments[2].context == frozenset({"avoid", "wander"})
