"""Driving helpers shared by the teacher tests: one robot, one teacher, a run's record.

The teachers see observations only; the tests judge them with what the teachers may not use:
the robot's pose and the world's grid.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Callable

import numpy as np
import pytest

from repertoire.demonstration.teachers import make_teacher
from repertoire.world.base import CommandSource
from repertoire.world.mobile import DiffDriveRobot, Start
from repertoire.world.observation import Command, Observation
from repertoire.world.worlds import World, load_world


@dataclasses.dataclass(frozen=True)
class Run:
    """What a drive left behind: every pose, the collision count and the commands sent."""

    world: World
    poses: np.ndarray  # (steps + 1, 3)
    collisions: int
    commands: list[Command]

    @property
    def distance(self) -> float:
        """Path length [m]."""
        return float(np.hypot(*np.diff(self.poses[:, :2], axis=0).T).sum())


def without_goal(name: str) -> World:
    """A built-in world with its goal marker removed, so a tour does not end at the goal."""
    return dataclasses.replace(load_world(name), targets=[])


def sideways(start: np.ndarray, pose: np.ndarray) -> float:
    """How far ``pose`` lies to the right (+) of the line through ``start`` along its heading."""
    right = np.array([math.sin(start[2]), -math.cos(start[2])])
    return float((pose[:2] - start[:2]) @ right)


def drive(
    world: World,
    teacher: CommandSource[Observation, Command] | str,
    steps: int,
    *,
    seed: int = 0,
    noise: float = 0.01,
    start: Start = None,
    until: float | None = None,
) -> Run:
    """Drive ``teacher`` in ``world`` from ``start`` (default: the world's start); with
    ``until``, stop once the robot is that far sideways of the world's start line (into a
    branch of the T-junction, say)."""
    robot = DiffDriveRobot(world, sensor_noise=noise)
    teacher = make_teacher(teacher) if isinstance(teacher, str) else teacher
    obs = robot.reset(seed, start=start)
    teacher.reset(seed)
    poses, commands = [robot.pose.copy()], []
    for _ in range(steps):
        command = teacher(obs)
        commands.append(command)
        obs = robot.step(command)
        poses.append(robot.pose.copy())
        if until is not None and abs(sideways(world.start_pose(), robot.pose)) > until:
            break
    return Run(world, np.array(poses), robot.collisions, commands)


TOUR_STEPS = 1500


@functools.cache
def tour(world_name: str, style: str) -> Run:
    """One 1,500-step tour per world and style from the world's start, shared by the tests."""
    return drive(without_goal(world_name), style, TOUR_STEPS, seed=0, noise=0.01)


@pytest.fixture(name="tour", scope="session")
def tour_fixture() -> Callable[[str, str], Run]:
    """``tour(world_name, style) -> Run``, driven once per session."""
    return tour


@pytest.fixture(name="drive")
def drive_fixture() -> Callable[..., Run]:
    """``drive(world, teacher, steps, seed=, noise=, start=, until=) -> Run``."""
    return drive


@pytest.fixture(name="without_goal")
def without_goal_fixture() -> Callable[[str], World]:
    """``without_goal(name)``: a built-in world with its goal marker removed."""
    return without_goal


@pytest.fixture(name="sideways")
def sideways_fixture() -> Callable[[np.ndarray, np.ndarray], float]:
    """``sideways(start, pose)``: signed distance right of the start line [m]."""
    return sideways
