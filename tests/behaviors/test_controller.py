"""Votes <-> velocities and the Controller with its reflex."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from repertoire.behaviors.controller import (
    HEADING_GAIN,
    Controller,
    command_vector,
    vector_to_command,
)
from repertoire.world.observation import Command


# -- votes <-> velocities ------------------------------------------------------------------------
def test_vector_to_command_steers_onto_the_vector():
    ahead = vector_to_command(np.array([2.0, 0.0]), speed=0.4, omega_max=5.0)
    assert ahead == pytest.approx((0.4, 0.0))
    left = vector_to_command(np.array([0.0, 1.0]), speed=0.4, omega_max=5.0)
    assert left.v == pytest.approx(0.0, abs=1e-12)
    assert left.omega == pytest.approx(HEADING_GAIN * math.pi / 2)
    ahead_right = vector_to_command(np.array([1.0, -1.0]), speed=0.4, omega_max=5.0)
    assert ahead_right.v == pytest.approx(0.4 * math.cos(math.pi / 4))
    assert ahead_right.omega == pytest.approx(-HEADING_GAIN * math.pi / 4)


def test_vector_to_command_limits_the_turn_rate_and_stops_on_zero():
    behind = vector_to_command(np.array([-1.0, 1e-3]), speed=0.4, omega_max=1.0)
    assert behind == pytest.approx((0.0, 1.0))
    assert vector_to_command(np.zeros(2), speed=0.4, omega_max=1.0) == (0.0, 0.0)


@pytest.mark.parametrize("phi", np.linspace(-3.1, 3.1, 13))
def test_command_vector_inverts_vector_to_command(phi):
    vector = np.array([math.cos(phi), math.sin(phi)])
    command = vector_to_command(vector, speed=0.4, omega_max=5.24)
    np.testing.assert_allclose(command_vector(command), vector, atol=1e-12)


def test_command_vector_is_unit_length_and_clips_fast_turns():
    assert np.hypot(*command_vector(Command(0.3, 0.7))) == pytest.approx(1.0)
    np.testing.assert_allclose(command_vector(Command(0.0, 100.0)), [-1.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(command_vector(Command(0.0, 0.0)), [1.0, 0.0])


# -- controller ----------------------------------------------------------------------------------
def test_controller_slows_near_a_wall_ahead(scenes):
    controller = Controller()
    ahead = np.array([1.0, 0.0])
    far = controller.command(ahead, scenes.observe(scenes.wall_ahead(5.0)))
    near = controller.command(ahead, scenes.observe(scenes.wall_ahead(0.17 + 0.5)))
    assert far.v == pytest.approx(0.4)
    assert near.v == pytest.approx(0.4 * 0.5 / 0.6)
    assert controller.slowdown(scenes.observe(scenes.wall_ahead(0.17 + 0.01))) == 0.2


def test_reflex_never_drives_the_footprint_into_a_seen_wall(scenes):
    controller = Controller()  # footprint 0.455 m long: its front edge is 0.23 m ahead
    ahead = np.array([1.0, 0.0])
    for gap in (0.4, 0.3, 0.1, 0.03):  # from the front edge to the wall
        obs = scenes.observe(scenes.wall_ahead(0.2275 + gap))
        command = controller.command(ahead, obs)
        assert command.v * controller.horizon <= max(gap - controller.margin, 0.0) + 1e-9


def test_reflex_backs_away_from_a_wall_it_cannot_turn_in_front_of(scenes):
    controller = Controller()
    # 2 cm from the body's front edge: every forward arc and a turn in place (the front
    # corners swing out to 0.3 m) would touch it, and the way back is clear
    obs = scenes.observe(scenes.wall_ahead(0.25))
    command = controller.command(np.array([1.0, 0.05]), obs)
    assert command.v < 0.0


def test_reflex_turns_in_place_to_the_free_heading_nearest_the_fused_one(scenes):
    controller = Controller()
    # a box right ahead of the body, open space elsewhere: the wanted arc to the left clips
    # the box, and so does the path along the fused direction; the robot turns further left
    obs = scenes.observe(scenes.box(0.45, 0.1, 0.1, 0.12))
    wanted = vector_to_command(np.array([1.0, 0.6]), speed=0.4, omega_max=5.24)
    command = controller.reflex(wanted, obs)
    assert command.v == 0.0
    assert command.omega > wanted.omega > 0.0


def test_reflex_drives_on_straight_at_speed_when_only_the_turn_is_blocked(scenes):
    controller = Controller()
    # a box beside the front left corner: every arc to the left clips it, and the free heading
    # nearest the fused one is straight ahead, clear for far more than the horizon's path, so
    # the robot drives past at cruise speed instead of creeping toward the turn it cannot take
    obs = scenes.observe(scenes.box(0.3, 0.35, 0.08, 0.08))
    wanted = vector_to_command(
        np.array([math.cos(0.35), math.sin(0.35)]), speed=0.4, omega_max=5.24
    )
    assert controller.reflex(wanted, obs) == Command(controller.speed, 0.0)


def test_reflex_lets_a_clear_command_through_and_can_be_switched_off(scenes):
    obs = scenes.observe(scenes.corridor(1.0, 1.0))
    vector = np.array([1.0, -0.3])
    plain = vector_to_command(vector, speed=0.4, omega_max=5.24)
    assert Controller().command(vector, obs) == pytest.approx(plain)
    blocked = scenes.observe(scenes.wall_ahead(0.25))
    assert Controller().command(np.array([1.0, 0.0]), blocked).v <= 0.0
    assert Controller(horizon=0.0).command(np.array([1.0, 0.0]), blocked).v > 0.0


def test_reflex_does_not_steer_a_robot_already_close_to_a_wall_closer(scenes):
    controller = Controller()
    # the right wall 2 cm from the body's side: turning toward it is vetoed, along it is not
    obs = scenes.observe(scenes.corridor(left=1.5, right=0.19 + 0.02))
    toward = controller.command(np.array([1.0, -0.4]), obs)
    along = controller.command(np.array([1.0, 0.0]), obs)
    assert toward.v == 0.0 or toward.omega >= 0.0
    assert along == pytest.approx(Controller(horizon=0.0).command(np.array([1.0, 0.0]), obs))


def test_reflex_takes_a_side_echo_as_coming_from_anywhere_in_the_sonar_beam(scenes):
    controller = Controller()
    # only the sonar pointing left hears something, 0.3 m out, where the laser does not look:
    # on the beam's axis the echo clears the left arc, but the beam's forward edge (82.5 deg)
    # lies in the path the front corner sweeps
    obs = scenes.observe(laser=np.full(181, 8.0), sonar={0: 0.3})
    arc = Command(0.2, 2.0)
    assert controller.reflex(arc, dataclasses.replace(obs, sonar_cone=0.0)) == arc
    assert controller.reflex(arc, obs).v < arc.v


def test_controller_ignores_walls_beside_and_behind(scenes):
    controller = Controller()
    obs = scenes.observe(scenes.corridor(0.6, 0.6) + scenes.box(-0.5, 0.0, 0.1, 0.1))
    assert controller.command(np.array([1.0, 0.0]), obs).v == pytest.approx(0.4)
