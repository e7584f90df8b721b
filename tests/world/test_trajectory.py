"""Trajectory metrics on hand-made paths: lengths and clearances a user can check by hand."""

from __future__ import annotations

import numpy as np
import pytest

from repertoire.world.grid import OccupancyGrid
from repertoire.world.mobile import PIONEER_3DX
from repertoire.world.trajectory import (
    footprint_clearance,
    goal_distance,
    min_clearance,
    path_length,
)


def walled_grid() -> OccupancyGrid:
    """A 4 x 3 m free grid with a 0.2 m wall whose face is at x = 2 m."""
    return OccupancyGrid.blank(4.0, 3.0).fill_rect(2.0, 0.0, 2.2, 3.0)


def test_path_length_of_a_unit_square_is_four_metres() -> None:
    square = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 0]], dtype=float)
    assert path_length(square) == pytest.approx(4.0)
    assert path_length(square[:, :2]) == pytest.approx(4.0)


def test_path_length_of_a_single_pose_or_none_is_zero() -> None:
    assert path_length(np.array([[1.0, 2.0, 0.0]])) == 0.0
    assert path_length(np.zeros((0, 3))) == 0.0


def test_min_clearance_of_a_pose_facing_a_wall_is_the_gap_to_the_bumper() -> None:
    # The Pioneer's front edge is 0.2275 m ahead of its centre, so at x = 1.5 the gap is 0.2725 m.
    pose = np.array([[1.5, 1.5, 0.0]])
    expected = 2.0 - 1.5 - PIONEER_3DX.length / 2
    assert min_clearance(walled_grid(), pose, PIONEER_3DX) == pytest.approx(expected, abs=0.05)


def test_turning_side_on_to_the_wall_widens_the_gap_by_the_body_difference() -> None:
    grid = walled_grid()
    poses = np.array([[1.5, 1.5, 0.0], [1.5, 1.5, np.pi / 2]])
    facing, side_on = footprint_clearance(grid, poses, PIONEER_3DX)
    difference = (PIONEER_3DX.length - PIONEER_3DX.width) / 2
    assert side_on - facing == pytest.approx(difference, abs=0.05)
    assert min_clearance(grid, poses, PIONEER_3DX) == pytest.approx(facing)


def test_min_clearance_of_no_poses_is_nan() -> None:
    assert np.isnan(min_clearance(walled_grid(), np.zeros((0, 3)), PIONEER_3DX))


def test_goal_distance_is_per_pose_from_the_centre() -> None:
    poses = np.array([[0.0, 0.0, 1.0], [3.0, 4.0, -2.0]])
    np.testing.assert_allclose(goal_distance(poses, (3.0, 0.0)), [3.0, 4.0])
