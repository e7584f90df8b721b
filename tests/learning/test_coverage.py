"""Vote coverage: the cone of a context's demonstrated votes, per active primitive."""

from __future__ import annotations

import math

import numpy as np
import pytest

from repertoire.learning.coverage import COVERAGE_MARGIN, COVERAGE_SKIP, vote_cones


def test_a_cone_is_the_circular_mean_bearing_and_the_largest_bearing_off_it():
    # bearings straddle the +-pi seam: the mean is pi, not 0, and the half width 20 deg
    bearing = np.radians([160.0, 170.0, 180.0, -170.0])
    votes = np.zeros((4, 3, 2))
    votes[:, 0] = np.column_stack((np.cos(bearing), np.sin(bearing)))
    votes[:, 1] = [0.0, 0.5]
    cones = vote_cones(votes, {"avoid", "wander"}, ["avoid", "wander", "attract"])
    assert set(cones) == {"avoid", "wander"}  # attract is not active in the context
    centre, half = cones["avoid"]
    assert abs(math.remainder(centre - math.radians(175.0), 2 * math.pi)) < 1e-9
    assert half == pytest.approx(math.radians(15.0))
    assert cones["wander"] == pytest.approx((math.pi / 2, 0.0))


def test_votes_without_a_direction_are_left_out():
    votes = np.zeros((3, 2, 2))
    votes[0, 0] = [1.0, 0.0]  # one real vote of the first primitive
    cones = vote_cones(votes, {"a", "b"}, ["a", "b"])
    assert cones == {"a": (0.0, 0.0)}  # the second never voted a direction: no cone


def test_the_defaults_are_twenty_degrees_and_goal_seeking_contexts_skipped():
    assert pytest.approx(math.radians(20.0)) == COVERAGE_MARGIN
    assert COVERAGE_SKIP == ("attract",)
