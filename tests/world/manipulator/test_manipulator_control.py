"""Damped least squares, admittance and the twist/wrench frame helpers (pure NumPy)."""

import numpy as np
import pytest

from repertoire.errors import ParameterError
from repertoire.world.manipulator.control import (
    admittance_twist,
    dls_velocities,
    pose_twist,
    radial_dead_band,
    rotation_error,
    shift_twist,
    shift_wrench,
    twist_tool_to_world,
    twist_world_to_tool,
    wrench_tool_to_world,
    wrench_world_to_tool,
)


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    """A uniformly random rotation matrix."""
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q *= np.sign(np.diag(r))
    return q if np.linalg.det(q) > 0 else -q


def test_dls_tracks_a_reachable_twist_and_matches_the_pseudo_inverse():
    rng = np.random.default_rng(0)
    jac = rng.normal(size=(6, 9))
    twist = rng.normal(size=6)
    qdot = dls_velocities(jac, twist, damping=1e-6)
    np.testing.assert_allclose(jac @ qdot, twist, atol=1e-8)
    np.testing.assert_allclose(qdot, np.linalg.pinv(jac) @ twist, atol=1e-6)


def test_dls_weights_lock_and_share_joints():
    rng = np.random.default_rng(1)
    jac = rng.normal(size=(6, 9))
    twist = rng.normal(size=6)
    weights = np.ones(9)
    weights[:3] = 0.0
    qdot = dls_velocities(jac, twist, damping=1e-6, weights=weights)
    assert np.all(qdot[:3] == 0.0)
    np.testing.assert_allclose(jac @ qdot, twist, atol=1e-6)
    light = dls_velocities(jac, twist, 1e-6, np.r_[np.full(3, 0.05), np.ones(6)])
    heavy = dls_velocities(jac, twist, 1e-6, np.ones(9))
    assert np.linalg.norm(light[:3]) < np.linalg.norm(heavy[:3])


def test_dls_damping_keeps_a_singular_jacobian_bounded():
    jac = np.zeros((6, 6))
    jac[0, 0] = 1e-9  # nearly singular
    qdot = dls_velocities(jac, np.ones(6), damping=0.05)
    assert np.all(np.isfinite(qdot)) and np.abs(qdot).max() < 1e-3
    with pytest.raises(ParameterError):
        dls_velocities(jac, np.ones(5), damping=0.05)
    with pytest.raises(ParameterError):
        dls_velocities(jac, np.ones(6), damping=0.05, weights=-np.ones(6))


def test_admittance_dead_band_and_direction():
    assert np.all(admittance_twist(np.r_[1.5, 0, 0, 0.1, 0, 0], 2.0, 0.2, 0.01, 0.1) == 0.0)
    twist = admittance_twist(np.r_[0, 12.0, 0, 0, 0, 1.2], 2.0, 0.2, 0.01, 0.1)
    np.testing.assert_allclose(twist, [0, 0.1, 0, 0, 0, 0.1], atol=1e-12)
    with pytest.raises(ParameterError):
        admittance_twist(np.zeros(3), 1, 1, 1, 1)


def test_radial_dead_band_keeps_the_direction():
    np.testing.assert_allclose(radial_dead_band(np.array([3.0, 4.0]), 2.5), [1.5, 2.0])
    assert np.all(radial_dead_band(np.array([0.3, -0.4]), 0.5) == 0.0)


def test_frame_changes_round_trip_and_rotate():
    rng = np.random.default_rng(2)
    rot = random_rotation(rng)
    t = rng.normal(size=6)
    np.testing.assert_allclose(twist_world_to_tool(twist_tool_to_world(t, rot), rot), t)
    np.testing.assert_allclose(wrench_world_to_tool(wrench_tool_to_world(t, rot), rot), t)
    np.testing.assert_allclose(wrench_tool_to_world(t, rot)[:3], rot @ t[:3])


def test_shifting_reference_points_follows_rigid_body_rules():
    force = np.array([0.0, 0.0, -10.0])
    w = shift_wrench(np.r_[force, 0, 0, 0], from_point=np.array([1.0, 0, 0]), to_point=np.zeros(3))
    np.testing.assert_allclose(w[3:], [0, 10.0, 0])  # 10 N down, 1 m out along x
    tw = shift_twist(np.r_[0, 0, 0, 0, 0, 1.0], np.zeros(3), np.array([1.0, 0, 0]))
    np.testing.assert_allclose(tw[:3], [0, 1.0, 0])  # spin about z: a point on x moves +y


def test_pose_twist_points_at_the_target_and_rotation_error_inverts():
    rng = np.random.default_rng(3)
    a, b = random_rotation(rng), random_rotation(rng)
    err = rotation_error(a, b)
    angle = np.linalg.norm(err)
    k = err / angle
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    turn = np.eye(3) + np.sin(angle) * kx + (1 - np.cos(angle)) * kx @ kx
    np.testing.assert_allclose(turn @ b, a, atol=1e-9)
    tw = pose_twist(np.array([1.0, 0, 0]), np.eye(3), np.zeros(3), np.eye(3), max_lin=0.2)
    np.testing.assert_allclose(tw, [0.2, 0, 0, 0, 0, 0])


# -- gravity compensation of the wrist F/T sensor (the paper's section V-B) -------------------


def test_gravity_wrench_of_a_horizontal_and_a_hanging_tool():
    from repertoire.world.manipulator.control import gravity_wrench

    # sensor z along world x (the tool sticks out horizontally), COM 0.1 m out along it
    horizontal = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])
    w = gravity_wrench(horizontal, mass=2.0, com_in_sensor=np.array([0, 0, 0.1]), g=10.0)
    np.testing.assert_allclose(w[:3], [20.0, 0, 0], atol=1e-12)  # world down is sensor +x
    np.testing.assert_allclose(w[3:], [0, 2.0, 0], atol=1e-12)  # 20 N at 0.1 m: 2 N m
    hanging = np.diag([1.0, -1.0, -1.0])  # sensor z points down: the weight is along it
    w = gravity_wrench(hanging, mass=2.0, com_in_sensor=np.array([0, 0, 0.1]), g=10.0)
    np.testing.assert_allclose(w, [0, 0, 20.0, 0, 0, 0], atol=1e-12)


def test_a_tool_held_still_in_any_orientation_reads_zero_after_compensation():
    from repertoire.world.manipulator.control import gravity_compensate, gravity_wrench

    rng = np.random.default_rng(7)
    mass, com = 1.3, np.array([0.01, -0.02, 0.06])
    for _ in range(20):
        rot = random_rotation(rng)
        weight = gravity_wrench(rot, mass, com)
        still = -weight  # MuJoCo's sensor: the wrist holds the tool up against its weight
        np.testing.assert_allclose(gravity_compensate(still, rot, mass, com), 0.0, atol=1e-12)
        np.testing.assert_allclose(
            gravity_compensate(weight, rot, mass, com, convention="load"), 0.0, atol=1e-12
        )
        hand = rng.normal(size=6)  # a push on the still tool is all that is left
        pushed = -(weight + hand)
        np.testing.assert_allclose(gravity_compensate(pushed, rot, mass, com), hand, atol=1e-12)
        assert np.linalg.norm(still[:3]) == pytest.approx(mass * 9.81)


def test_gravity_compensate_checks_its_inputs():
    from repertoire.world.manipulator.control import gravity_compensate

    com = np.zeros(3)
    for bad in (
        lambda: gravity_compensate(np.zeros(3), np.eye(3), 1.0, com),
        lambda: gravity_compensate(np.zeros(6), np.eye(2), 1.0, com),
        lambda: gravity_compensate(np.zeros(6), np.eye(3), -1.0, com),
        lambda: gravity_compensate(np.zeros(6), np.eye(3), 1.0, com, convention="jr3"),
    ):
        with pytest.raises(ParameterError) as info:
            bad()
        assert "\n" not in str(info.value)


def test_saturate_caps_the_length_and_keeps_the_direction():
    from repertoire.world.manipulator.control import saturate

    np.testing.assert_allclose(saturate(np.array([30.0, 40.0, 0.0]), 10.0), [6.0, 8.0, 0.0])
    np.testing.assert_allclose(saturate(np.array([0.3, -0.4]), 1.0), [0.3, -0.4])
    with pytest.raises(ParameterError):
        saturate(np.ones(3), -1.0)


def test_mujoco_wrist_sensor_reads_the_reaction_and_compensates_to_zero_in_any_pose():
    """MuJoCo's force/torque sensors report the wrench the wrist exerts on the tool (the
    ``reaction`` convention), about the ``ft`` site, in its frame: a still tool reads its weight
    pointing up. With the tool subtree's mass and COM from the model it compensates to zero."""
    from repertoire.world.manipulator import ManipAction, MobileManipulator
    from repertoire.world.manipulator.control import gravity_compensate

    robot = MobileManipulator("table")
    obs = robot.reset(seed=0)
    ids, m, d = robot.scene.ids, robot.model, robot.data
    body, site = ids["tool_body"], ids["ft_site"]
    mass = float(m.body_subtreemass[body])
    axes = []
    turns = ([0, 0, 0, 0, 0.6, 0], [0, 0, 0, 0.8, 0, 0], [0.1, 0, 0.1, 0, -0.5, 0.5])
    for turn in (np.zeros(6), *turns):
        for _ in range(50):
            obs = robot.step(ManipAction(np.asarray(turn, dtype=float)))
        for _ in range(25):  # hold still
            obs = robot.step(ManipAction(np.zeros(6)))
        rot = d.site_xmat[site].reshape(3, 3)
        com = rot.T @ (d.subtree_com[body] - d.site_xpos[site])
        raw = robot.raw_ft()
        np.testing.assert_allclose(rot @ raw[:3], [0, 0, mass * 9.81], atol=0.05)  # held up
        np.testing.assert_allclose(gravity_compensate(raw, rot, mass, com), 0.0, atol=0.05)
        axes.append(rot[:, 2].copy())
    assert min(float(a @ b) for a in axes for b in axes) < 0.8  # the poses differ (> 35 deg)
    hand = np.array([3.0, -2.0, 5.0, 0.3, 0.1, -0.2])  # world frame, about the tool site
    for _ in range(50):
        obs = robot.step(ManipAction(np.zeros(6), hand_force=hand))
    rot = d.site_xmat[site].reshape(3, 3)
    com = rot.T @ (d.subtree_com[body] - d.site_xpos[site])
    felt = gravity_compensate(robot.raw_ft(), rot, mass, com)
    tool = rot.T @ (d.site_xpos[ids["tool_site"]] - d.site_xpos[site])
    np.testing.assert_allclose(shift_wrench(felt, np.zeros(3), tool), obs.wrench, atol=0.05)
    np.testing.assert_allclose(wrench_tool_to_world(obs.wrench, obs.ee_rot), hand, atol=0.05)
