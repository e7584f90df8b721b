"""The six constraint behaviors and their fusion with the operator twist, on made-up readings."""

from dataclasses import dataclass

import numpy as np
import pytest

from repertoire.behaviors.constraints import (
    SEQUENCES,
    axis_dead_band,
    behavior_names,
    fuse,
    make_behavior,
)
from repertoire.errors import ParameterError, UnknownNameError


@dataclass(frozen=True)
class Obs:
    ee_rot: np.ndarray
    wrench: np.ndarray


def rot_z(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


# The tool looking along world +x (approach axis = tool z = world x): tool x = world -z? Use a
# tool frame whose z is world +x, x is world +z, y is world +y... keep it right-handed:
TOOL_FACING_X = np.array([[0, 0, 1.0], [0, 1.0, 0], [-1.0, 0, 0]])  # columns: tool x, y, z


def obs(wrench=(0, 0, 0, 0, 0, 0), rot=None) -> Obs:
    return Obs(np.eye(3) if rot is None else np.asarray(rot, float), np.asarray(wrench, float))


OPERATOR = np.array([0.1, -0.05, 0.02, 0.3, -0.2, 0.1])


def test_the_paper_behaviors_are_registered_with_their_sequences():
    assert behavior_names()[:6] == [
        "stand-still",
        "force-following",
        "turning",
        "pulling",
        "plane-move",
        "moving-back",
    ]
    for sequence in SEQUENCES.values():
        assert all(name in behavior_names() for name in sequence)
    assert SEQUENCES["door"] == (
        "stand-still",
        "force-following",
        "turning",
        "pulling",
        "stand-still",
    )


def test_stand_still_ignores_operator_and_forces():
    twist = fuse(make_behavior("stand-still"), OPERATOR, obs((50, 0, 0, 0, 0, 3)))
    assert np.array_equal(twist, np.zeros(6))


def test_force_following_moves_along_the_hand_push_in_world_frame():
    b = make_behavior("force-following", force_gain=0.01, force_dead_band=2.0)
    # a hand pushes the tool with 12 N along tool z, which is world +x
    twist = fuse(b, OPERATOR, obs((0, 0, 12, 0, 0, 0), TOOL_FACING_X))
    assert twist[:3] == pytest.approx([0.10, 0, 0])  # 0.01 * (12 - 2)
    assert np.array_equal(twist[3:], np.zeros(3))  # no rotation whatever the operator says


def test_force_axis_dead_band_and_speed_limit():
    b = make_behavior("force-following", force_gain=0.01, force_dead_band=2.0, max_speed=0.2)
    assert np.allclose(fuse(b, OPERATOR, obs((1.5, -1.9, 0, 0, 0, 0))), 0)
    assert fuse(b, OPERATOR, obs((500, 0, 0, 0, 0, 0)))[0] == pytest.approx(0.2)
    assert axis_dead_band(np.array([-3.0, 1.0, 5.0]), np.array([2.0, 2.0, 2.0])).tolist() == [
        -1.0,
        0.0,
        3.0,
    ]


def test_moving_back_is_force_following_with_its_own_label():
    ff, mb = make_behavior("force-following"), make_behavior("moving-back")
    o = obs((-20, 5, 3, 1, 1, 1), rot_z(0.7))
    assert np.allclose(fuse(ff, OPERATOR, o), fuse(mb, OPERATOR, o))
    assert mb.name != ff.name


def test_turning_holds_torque_about_tool_z_and_frees_the_rest():
    b = make_behavior("turning", torque=1.0, torque_gain=0.5, torque_dead_band=0.0)
    # equilibrium: the handle pushes back with -1 N m on the tool -> no turning
    assert fuse(b, np.zeros(6), obs((0, 0, 0, 0, 0, -1.0)))[5] == pytest.approx(0.0)
    # free handle: the tool turns the way it pushes, at gain * torque, about tool z
    twist = fuse(b, np.zeros(6), obs(rot=TOOL_FACING_X))
    assert twist[3:] == pytest.approx(0.5 * TOOL_FACING_X[:, 2])
    # the operator's push along the approach axis (tool z = world x) is dropped, the rest passes
    op = np.array([0.1, 0.05, 0.02, 0, 0, 0])
    twist = fuse(b, op, obs((0, 0, 0, 0, 0, -1.0), TOOL_FACING_X))
    assert twist[:3] == pytest.approx([0.0, 0.05, 0.02])


def test_pulling_backs_off_until_the_door_resists_with_the_set_force():
    b = make_behavior("pulling", force=-15.0, force_gain=0.01, force_dead_band=0.0)
    # nothing resists: the tool moves along -z (toward the robot) at gain * 15
    twist = fuse(b, np.zeros(6), obs(rot=TOOL_FACING_X))
    assert twist[:3] == pytest.approx([-0.15, 0, 0])
    # the door holds the tool with +15 N along tool z: equilibrium
    assert np.allclose(fuse(b, np.zeros(6), obs((0, 0, 15, 0, 0, 0)))[:3], 0)
    # no roll about tool x, yaw from the operator passes
    twist = fuse(b, np.array([0, 0, 0, 0.4, 0, 0.3]), obs())
    assert twist[3:] == pytest.approx([0, 0, 0.3])


def test_plane_move_keeps_the_normal_speed_and_follows_in_plane_forces():
    b = make_behavior("plane-move", speed=0.01, force_gain=0.02, force_dead_band=1.0)
    twist = fuse(b, OPERATOR, obs((0, 6, 40, 0, 0, 0), TOOL_FACING_X))
    local = TOOL_FACING_X.T @ twist[:3]
    assert local == pytest.approx([0.0, 0.1, 0.01])  # x: no force, y: 0.02 * 5, z: set speed
    assert twist[3:] == pytest.approx(OPERATOR[3:])  # rotations are free


def test_fuse_is_frame_consistent_for_free_axes():
    b = make_behavior("turning")
    for angle in (0.0, 0.8, -2.4):
        twist = fuse(b, OPERATOR, obs((0, 0, 0, 0, 0, -b.torque), rot_z(angle)))
        # rot_z keeps tool z = world z, so only vz (constrained) and wz (force) change
        assert twist[[0, 1, 3, 4]] == pytest.approx(OPERATOR[[0, 1, 3, 4]])
        assert twist[2] == 0.0


def test_non_finite_wrench_moves_nothing_and_bad_operator_raises():
    b = make_behavior("force-following")
    assert np.all(np.isfinite(fuse(b, OPERATOR, obs((np.nan, np.inf, 0, 0, 0, 0)))))
    with pytest.raises(ParameterError):
        fuse(b, [0, 0, 0], obs())


def test_registry_errors_name_the_fix():
    with pytest.raises(UnknownNameError, match="choose one of"):
        make_behavior("dancing")
    with pytest.raises(ParameterError, match="no parameter"):
        make_behavior("turning", spin=1)
    with pytest.raises(ParameterError, match="force_gain"):
        make_behavior("pulling", force_gain=-1)


def test_describe_lists_constrained_axes_only():
    d = make_behavior("pulling", force=-10).describe()
    assert d == {
        "frame": "tool",
        "formula": "f_z,ee = const, omega_x,ee = 0",
        "fz": "force -10",
        "wx": "velocity 0",
    }
