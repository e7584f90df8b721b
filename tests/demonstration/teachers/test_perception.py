"""What a teacher perceives: walls from points, free paths, and the odometry-carried local map."""

from __future__ import annotations

import math

import numpy as np
import pytest

from repertoire.demonstration.teachers import (
    FREE_REACH,
    HEADINGS,
    LocalMap,
    Surroundings,
    nearest_wall,
)
from repertoire.world.geometry import free_path, wrap_angle
from repertoire.world.mobile import DiffDriveRobot
from repertoire.world.observation import Command
from repertoire.world.worlds import load_world


def wall_points(y: float, x0: float = -1.0, x1: float = 3.0, step: float = 0.05) -> np.ndarray:
    """Points of a straight wall y = const running along the robot's heading."""
    xs = np.arange(x0, x1 + 1e-9, step)
    return np.column_stack((xs, np.full_like(xs, y)))


def surroundings(points: np.ndarray, half_width: float = 0.3) -> Surroundings:
    return Surroundings(
        points=points,
        distances=np.hypot(points[:, 0], points[:, 1]),
        free=free_path(points, HEADINGS, half_width, FREE_REACH),
        rear=5.0,
        echoes=np.zeros((0, 2)),
        odometer=0.0,
        half_width=half_width,
    )


def test_nearest_wall_of_a_straight_wall_runs_along_it() -> None:
    right = nearest_wall(wall_points(-0.8), -1)
    assert right is not None
    assert right.distance == pytest.approx(0.8, abs=1e-9)
    assert right.tangent == pytest.approx(0.0, abs=1e-6)
    assert right.across == pytest.approx(0.8, abs=1e-9)
    assert right.direction == pytest.approx(0.0, abs=1e-6)
    assert nearest_wall(wall_points(-0.8), 1) is None  # nothing on the left


def test_nearest_wall_beyond_reach_is_no_wall() -> None:
    assert nearest_wall(wall_points(3.5), 1) is None
    assert nearest_wall(np.zeros((0, 2)), 1) is None


def test_surroundings_split_walls_by_side_and_find_the_open_side() -> None:
    s = surroundings(np.concatenate((wall_points(0.7), wall_points(-1.5))))
    assert s.left is not None and s.left.distance == pytest.approx(0.7, abs=1e-9)
    assert s.right is not None and s.right.distance == pytest.approx(1.5, abs=1e-9)
    assert s.wall(1) is s.left and s.wall(-1) is s.right
    assert s.open_side() == -1  # more room to the right


def test_free_path_is_the_swept_band_up_to_the_reach() -> None:
    block = np.array([[2.0, 0.0], [1.0, 0.3]])  # ahead, and on the band's edge
    s = surroundings(block, half_width=0.3)
    assert s.free_along(0.0) == pytest.approx(2.0)  # the edge point does not block
    assert s.free_along(math.pi / 2) == FREE_REACH  # nothing to the left
    off_grid = 0.01  # between candidate headings
    assert s.free_along(off_grid) == free_path(block, np.array([off_grid]), 0.3, FREE_REACH)[0]


def test_local_map_integrates_the_measured_velocity() -> None:
    # The robot moves on the exact arc of the velocity it then reports, so odometry is exact.
    robot = DiffDriveRobot(load_world("open-room"), sensor_noise=0.0)
    obs = robot.reset(0)
    local = LocalMap()
    assert local.advance(obs) == 0.0
    travelled = 0.0
    for _ in range(20):
        obs = robot.step(Command(0.4, 0.5))
        travelled += abs(obs.velocity.v) * local.advance(obs)
    start = robot.world.start_pose()
    moved = robot.pose - start
    c, s = math.cos(start[2]), math.sin(start[2])
    expected = [c * moved[0] + s * moved[1], c * moved[1] - s * moved[0], wrap_angle(moved[2])]
    np.testing.assert_allclose(local.pose, expected, atol=1e-9)
    assert local.odometer == pytest.approx(travelled)
    assert local.turned(10.0) == pytest.approx(robot.pose[2] - start[2])


def test_local_map_remembers_walls_the_laser_no_longer_sees() -> None:
    robot = DiffDriveRobot(load_world("two-corridors"), sensor_noise=0.0)
    obs = robot.reset(0, start=(6.0, 2.5, 0.0))  # in the 3 m lower corridor
    local = LocalMap()
    for _ in range(15):
        local.advance(obs)
        points = local.update(obs)
        obs = robot.step(Command(0.4, 0.0))
    behind = points[points[:, 0] < obs.laser_origin[0] - 0.02]
    assert len(behind) > 0  # beside the robot, from memory
    assert np.all(behind[:, 0] > -local.behind)
