"""Trajectory metrics any run can be scored with: path length, clearance, goal reached.

They live in the world layer because recording a run (demonstration) reports them too.

>>> demo = Demonstration.read("run.parquet")
>>> path_length(demo.poses()), min_clearance(world.grid, demo.poses(), PIONEER_3DX)
"""

from __future__ import annotations

import numpy as np

from repertoire.world.grid import OccupancyGrid
from repertoire.world.mobile import RobotSpec


def path_length(poses: np.ndarray) -> float:
    """Length of the driven path [m] from a (T, 3) or (T, 2) pose array."""
    poses = np.asarray(poses, dtype=float)
    if len(poses) < 2:
        return 0.0
    steps = np.diff(poses[:, :2], axis=0)
    return float(np.hypot(steps[:, 0], steps[:, 1]).sum())


def footprint_clearance(grid: OccupancyGrid, poses: np.ndarray, spec: RobotSpec) -> np.ndarray:
    """Per pose, the distance [m] from the robot's outline to the nearest obstacle."""
    poses = np.asarray(poses, dtype=float).reshape(-1, 3)
    outline = spec.footprint(spacing=grid.resolution)
    c, s = np.cos(poses[:, 2:3]), np.sin(poses[:, 2:3])
    px = poses[:, 0:1] + c * outline[:, 0] - s * outline[:, 1]
    py = poses[:, 1:2] + s * outline[:, 0] + c * outline[:, 1]
    return grid.clearance(np.stack((px, py), axis=-1)).min(axis=1)


def min_clearance(grid: OccupancyGrid, poses: np.ndarray, spec: RobotSpec) -> float:
    """Smallest distance [m] between the robot's outline and an obstacle over a run."""
    poses = np.asarray(poses, dtype=float)
    return float(footprint_clearance(grid, poses, spec).min()) if len(poses) else float("nan")


def goal_distance(poses: np.ndarray, goal: tuple[float, float]) -> np.ndarray:
    """Per pose, the distance [m] from the robot's centre to ``goal``."""
    poses = np.asarray(poses, dtype=float)
    return np.hypot(poses[:, 0] - goal[0], poses[:, 1] - goal[1])
