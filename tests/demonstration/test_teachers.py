"""The scripted teachers drive safely in any map and show their hidden style.

Each test drives the real simulated Pioneer 3DX at 10 Hz. The teachers see observations only;
the tests judge them with what the teachers may not use: the robot's pose and the world's grid.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from pathlib import Path

import numpy as np
import pytest

from repertoire.demonstration.teachers import Teacher, make_teacher, teacher_names
from repertoire.errors import ParameterError, PolicyError, UnknownNameError
from repertoire.world.mobile import PIONEER_3DX, DiffDriveRobot
from repertoire.world.observation import Command
from repertoire.world.worlds import World, load_world

STYLES = ("keep-right", "keep-left", "center", "slalom")
TOUR_STEPS = 1500


@dataclasses.dataclass(frozen=True)
class Run:
    """What a drive left behind: every pose, the collision count and the distance covered."""

    world: World
    poses: np.ndarray       # (steps + 1, 3)
    collisions: int
    commands: list[Command]

    @property
    def distance(self) -> float:
        """Path length [m]."""
        return float(np.hypot(*np.diff(self.poses[:, :2], axis=0).T).sum())


def without_goal(name: str) -> World:
    """A built-in world with its goal marker removed, so a tour does not end at the goal."""
    return dataclasses.replace(load_world(name), targets=[])


def drive(world: World, teacher: Teacher | str, steps: int, *, seed: int = 0,
          noise: float = 0.01, start: np.ndarray | None = None,
          until: float | None = None) -> Run:
    """Drive ``teacher`` in ``world``; with ``until``, stop once the robot is that far sideways
    of the world's start line (into a branch of the T-junction, say)."""
    robot = DiffDriveRobot(world, sensor_noise=noise)
    teacher = make_teacher(teacher) if isinstance(teacher, str) else teacher
    obs = robot.reset(seed=seed, start=world.start if start is None else start)
    teacher.reset(seed)
    poses, commands = [robot.pose.copy()], []
    for _ in range(steps):
        command = teacher(obs)
        commands.append(command)
        obs = robot.step(command)
        poses.append(robot.pose.copy())
        if until is not None and abs(sideways(world.start, robot.pose)) > until:
            break
    return Run(world, np.array(poses), robot.collisions, commands)


def sideways(start: np.ndarray, pose: np.ndarray) -> float:
    """How far ``pose`` lies to the right (+) of the line through ``start`` along its heading."""
    right = np.array([math.sin(start[2]), -math.cos(start[2])])
    return float((pose[:2] - start[:2]) @ right)


def lateral_offsets(run: Run) -> np.ndarray:
    """Signed offset from the corridor centre line (+ left) at poses in straight corridor stretches.

    The built-in worlds are axis-aligned, so the corridor runs along the axis nearest the robot's
    heading. Rays across it give the free width; a pose counts when that width is a corridor's
    (under 3.3 m) and is the same 0.6 m ahead and behind (no door, no junction).
    """
    grid = run.world.grid
    axis = np.round(run.poses[:, 2] / (math.pi / 2)) * (math.pi / 2)
    along = np.stack((np.cos(axis), np.sin(axis)), axis=1)
    widths, offsets = [], None
    for shift in (0.0, 0.6, -0.6):
        at = run.poses[:, :2] + shift * along
        left = grid.raycast(at, axis + math.pi / 2, 5.0)
        right = grid.raycast(at, axis - math.pi / 2, 5.0)
        widths.append(left + right)
        if offsets is None:
            offsets = (right - left) / 2
    widths = np.array(widths)
    straight = (widths[0] < 3.3) & (np.ptp(widths, axis=0) < 0.1)
    return offsets[straight]


def sign_changes(values: np.ndarray, deadband: float = 0.1) -> int:
    """Sign changes of ``values``, ignoring wiggles within +-deadband of zero."""
    signs = np.sign(values[np.abs(values) > deadband])
    return int(np.count_nonzero(np.diff(signs)))


@functools.cache
def tour(world_name: str, style: str) -> Run:
    """One 1,500-step tour per world and style, shared by the tests below."""
    return drive(without_goal(world_name), style, TOUR_STEPS, seed=0, noise=0.01)


# -- safety and coverage ---------------------------------------------------------------------------
@pytest.mark.parametrize("world_name", ["corridor-floor", "two-corridors"])
@pytest.mark.parametrize("style", STYLES)
def test_tours_are_collision_free_and_cover_ground(world_name: str, style: str) -> None:
    run = tour(world_name, style)
    assert run.collisions == 0
    # Cruise is 0.4 m/s, so 150 s allow at most 60 m; turns and doors cost some of it.
    assert run.distance > 35.0
    span = np.ptp(run.poses[:, :2], axis=0)
    assert math.hypot(*span) > 10.0   # it goes places rather than shuttling on the spot


@pytest.mark.parametrize("style", STYLES)
def test_tours_a_real_ros_map_without_collision(style: str, shared_maps) -> None:
    world = load_world(str(shared_maps / "willow_garage" / "willow-full-0.05.yaml"))
    run = drive(world, style, 1000, seed=3, noise=0.01, start=None)
    assert run.collisions == 0
    assert run.distance > 20.0


def test_heavy_sensor_noise_does_not_break_a_teacher() -> None:
    run = drive(without_goal("two-corridors"), "keep-left", 600, seed=1, noise=0.05)
    assert run.collisions == 0
    assert run.distance > 15.0


def test_commands_respect_the_robot_limits() -> None:
    for style in STYLES:
        for v, omega in tour("two-corridors", style).commands:
            assert abs(v) <= PIONEER_3DX.v_max and abs(omega) <= PIONEER_3DX.omega_max


# -- style -----------------------------------------------------------------------------------------
def test_keep_right_drives_right_of_centre_and_keep_left_left() -> None:
    for style, sign in (("keep-right", -1.0), ("keep-left", 1.0)):
        offsets = np.concatenate([lateral_offsets(tour(w, style))
                                  for w in ("corridor-floor", "two-corridors")])
        assert len(offsets) > 300, style
        assert sign * np.median(offsets) > 0.15, style
        assert np.mean(sign * offsets > 0.0) > 0.85, style


def test_center_keeps_to_the_middle() -> None:
    offsets = np.concatenate([lateral_offsets(tour(w, "center"))
                              for w in ("corridor-floor", "two-corridors")])
    assert len(offsets) > 300
    assert np.median(np.abs(offsets)) < 0.12


def test_slalom_weaves_across_the_centre_line() -> None:
    for world_name in ("corridor-floor", "two-corridors"):
        offsets = lateral_offsets(tour(world_name, "slalom"))
        assert sign_changes(offsets) >= 6, world_name
        assert np.percentile(np.abs(offsets), 75) > 0.2, world_name


@pytest.mark.parametrize("style, side", [("keep-right", 1.0), ("keep-left", -1.0)])
def test_wall_followers_turn_onto_their_side_at_a_t_junction(style: str, side: float) -> None:
    world = load_world("t-junction")
    turned = 0
    for seed in range(10):
        jitter = np.random.default_rng(seed).uniform([-0.15, -0.1, -0.08], [0.15, 0.1, 0.08])
        run = drive(world, style, 320, seed=seed, start=world.start + jitter, until=1.5)
        assert run.collisions == 0
        turned += side * sideways(world.start, run.poses[-1]) > 1.5
    assert turned >= 9


def test_center_takes_either_branch_without_collision() -> None:
    world = load_world("t-junction")
    for seed in range(3):
        run = drive(world, "center", 320, seed=seed, noise=0.0, until=1.6)
        assert run.collisions == 0
        assert abs(sideways(world.start, run.poses[-1])) > 1.5


# -- the goal --------------------------------------------------------------------------------------
@pytest.mark.parametrize("style", STYLES)
def test_every_teacher_drives_to_a_goal_in_view_and_stops(style: str) -> None:
    # On the west corridor of corridor-floor, 5 m ahead of the start and right of the centre line.
    world = load_world("corridor-floor").with_goal(6.4, 13.0)
    goal = np.array([6.4, 13.0])
    run = drive(world, style, 250, seed=2, noise=0.01)
    assert run.collisions == 0
    assert np.hypot(*(run.poses[-1, :2] - goal)) < 0.5
    assert run.commands[-1] == Command(0.0, 0.0)


# -- what a teacher may read -----------------------------------------------------------------------
def test_teachers_ignore_the_logged_pose() -> None:
    world = without_goal("two-corridors")
    for style in STYLES:
        robot = DiffDriveRobot(world, sensor_noise=0.01)
        honest, blind = make_teacher(style), make_teacher(style)
        obs = robot.reset(seed=4, start=world.start)
        honest.reset(4)
        blind.reset(4)
        for _ in range(150):
            command = honest(obs)
            assert blind(dataclasses.replace(obs, pose=np.full(3, np.nan))) == command
            obs = robot.step(command)


def test_same_seed_same_demonstration() -> None:
    world = without_goal("t-junction")
    first = drive(world, "center", 120, seed=7)
    again = drive(world, "center", 120, seed=7)
    assert first.commands == again.commands


# -- the registry ----------------------------------------------------------------------------------
def test_teacher_names_are_the_four_styles() -> None:
    assert teacher_names() == list(STYLES)
    for name in teacher_names():
        teacher = make_teacher(name)
        assert isinstance(teacher, Teacher)
        assert teacher.name == teacher.spec == name
        assert "goal_color" in teacher.params()


def test_unknown_teacher_error_is_one_line_naming_the_choices() -> None:
    with pytest.raises(UnknownNameError) as caught:
        make_teacher("keep-middle")
    message = str(caught.value)
    assert "\n" not in message and "'keep-middle'" in message
    for name in (*STYLES, "fusion:PATH"):
        assert name in message


def test_bad_teacher_parameters_are_one_line_errors() -> None:
    with pytest.raises(ParameterError) as caught:
        make_teacher("slalom", wiggle=2.0)
    assert "\n" not in str(caught.value) and "wavelength" in str(caught.value)
    with pytest.raises(ParameterError):
        make_teacher("keep-right", distance=-1.0)
    assert make_teacher("keep-left", distance=0.8).params()["distance"] == 0.8


def test_fusion_teacher_drives_by_a_policy_file(tmp_path: Path) -> None:
    from repertoire.behaviors.fusion import hand_tuned_policy

    path = hand_tuned_policy().save(tmp_path / "policy.json")
    teacher = make_teacher(f"fusion:{path}")
    assert teacher.spec == f"fusion:{path}"
    run = drive(without_goal("two-corridors"), teacher, 100, seed=0)
    assert all(isinstance(c, Command) and all(map(math.isfinite, c)) for c in run.commands)
    assert run.distance > 1.0


def test_fusion_teacher_with_a_missing_or_bad_file_raises_policy_error(tmp_path: Path) -> None:
    with pytest.raises(PolicyError) as caught:
        make_teacher(f"fusion:{tmp_path / 'absent.json'}")
    assert "\n" not in str(caught.value)
    bad = tmp_path / "bad.json"
    bad.write_text("{not json", encoding="utf-8")
    with pytest.raises(PolicyError):
        make_teacher(f"fusion:{bad}")
    with pytest.raises(PolicyError):
        make_teacher("fusion:")
