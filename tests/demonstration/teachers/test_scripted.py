"""The shared pipeline of the scripted teachers: goal, limits, what they read, how they seed."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import pytest

from repertoire.demonstration.teachers import ScriptedTeacher, Surroundings, make_teacher
from repertoire.world.base import CommandSource
from repertoire.world.mobile import PIONEER_3DX, DiffDriveRobot
from repertoire.world.observation import Command
from repertoire.world.worlds import load_world

STYLES = ("keep-right", "keep-left", "center", "slalom")


@dataclass
class Straight(ScriptedTeacher):
    """The smallest style: straight on, either side when blocked (a user-written hook)."""

    def steer(self, s: Surroundings) -> tuple[float, int]:
        return 0.0, 0


def test_every_teacher_is_a_command_source() -> None:
    for style in STYLES:
        assert isinstance(make_teacher(style), CommandSource)
    assert isinstance(Straight(), CommandSource)


@pytest.mark.parametrize("style", STYLES)
def test_every_teacher_drives_to_a_goal_in_view_and_stops(drive, style: str) -> None:
    # On the west corridor of corridor-floor, 5 m ahead of the start and right of the centre line.
    world = load_world("corridor-floor").with_goal(6.4, 13.0)
    goal = np.array([6.4, 13.0])
    run = drive(world, style, 250, seed=2, noise=0.01)
    assert run.collisions == 0
    assert np.hypot(*(run.poses[-1, :2] - goal)) < 0.5
    assert run.commands[-1] == Command(0.0, 0.0)


def test_commands_respect_the_robot_limits(tour) -> None:
    for style in STYLES:
        for v, omega in tour("two-corridors", style).commands:
            assert abs(v) <= PIONEER_3DX.v_max and abs(omega) <= PIONEER_3DX.omega_max


def test_a_style_written_with_one_hook_drives_safely(drive, without_goal) -> None:
    # The pipeline's safety layer, guard and recovery make even "straight on" collision-free.
    run = drive(without_goal("open-room"), Straight(), 400, seed=0)
    assert run.collisions == 0 and run.distance > 5.0


# -- what a teacher may read -----------------------------------------------------------------------
def test_teachers_ignore_the_logged_pose(without_goal) -> None:
    world = without_goal("two-corridors")
    for style in STYLES:
        robot = DiffDriveRobot(world, sensor_noise=0.01)
        honest, blind = make_teacher(style), make_teacher(style)
        obs = robot.reset(seed=4)
        honest.reset(4)
        blind.reset(4)
        for _ in range(150):
            command = honest(obs)
            assert blind(dataclasses.replace(obs, pose=np.full(3, np.nan))) == command
            obs = robot.step(command)


# -- seeding ---------------------------------------------------------------------------------------
def test_same_seed_same_demonstration(drive, without_goal) -> None:
    world = without_goal("t-junction")
    first = drive(world, "center", 120, seed=7)
    again = drive(world, "center", 120, seed=7)
    assert first.commands == again.commands


def test_reset_without_a_seed_goes_on_from_the_last_generator(monkeypatch) -> None:
    # center breaks ties at random; reset() must not draw OS entropy but continue the generator.
    real = np.random.default_rng

    def no_entropy(seed=None):
        assert seed is not None, "a teacher drew OS entropy"
        return real(seed)

    monkeypatch.setattr(np.random, "default_rng", no_entropy)
    fresh, seeded = make_teacher("center"), make_teacher("center")
    fresh.reset()
    seeded.reset(0)  # the first reset without a seed is seed 0
    assert fresh._rng.random() == seeded._rng.random()
    fresh.reset()  # goes on: the next draw, not seed 0's first again
    assert fresh._rng.random() == seeded._rng.random()
    fresh.reset(5)
    assert fresh._rng.random() == real(5).random()


# -- the executor's reflex as the teachers' last safety stage ----------------------------------
@pytest.mark.parametrize("style", ("keep-right", "center"))
def test_with_the_executors_reflex_a_teacher_still_tours_without_collision(
    drive, without_goal, style: str
) -> None:
    run = drive(without_goal("corridor-floor"), make_teacher(style, reflex=True), 800, seed=1)
    assert run.collisions == 0 and run.distance > 15.0


def test_the_reflex_replaces_the_guard_and_is_the_policys(monkeypatch) -> None:
    from repertoire.behaviors.controller import Controller

    teacher = make_teacher("keep-right", reflex=True)
    assert teacher.params()["reflex"] is True
    assert isinstance(teacher._reflex, Controller)
    assert teacher._reflex.horizon == Controller().horizon  # the layer a policy drives with
    assert teacher._reflex.margin == Controller().margin
    calls: list[str] = []
    monkeypatch.setattr(teacher, "_guard", lambda s, c: calls.append("guard") or c)
    monkeypatch.setattr(
        teacher._reflex, "reflex", lambda c, obs: calls.append("reflex") or c, raising=False
    )
    robot = DiffDriveRobot(load_world("two-corridors"), sensor_noise=0.0)
    obs = robot.reset(0)
    teacher.reset(0)
    for _ in range(5):
        obs = robot.step(teacher(obs))
    assert calls and set(calls) == {"reflex"}


def test_reflex_must_be_a_bool() -> None:
    from repertoire.errors import ParameterError

    with pytest.raises(ParameterError, match="reflex must be true or false"):
        make_teacher("keep-left", reflex="yes")
