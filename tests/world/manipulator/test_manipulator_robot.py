"""MobileManipulator: the robot contract, seeding, twist tracking, limits, wrench, hand forces."""

import json

import numpy as np
import pytest

from repertoire.errors import ParameterError, UnknownNameError
from repertoire.world.base import Robot
from repertoire.world.manipulator import ManipAction, MobileManipulator, fixture
from repertoire.world.manipulator.control import admittance_twist

STILL = ManipAction(np.zeros(6))


def move(twist: np.ndarray, **kwargs: object) -> ManipAction:
    """The action that tracks ``twist`` (world frame)."""
    return ManipAction(np.asarray(twist, dtype=float), **kwargs)


@pytest.fixture(scope="module")
def robot() -> MobileManipulator:
    """One door robot shared by the module (each test resets it)."""
    return MobileManipulator("door", seed=0)


def test_bad_rates_and_names_are_one_line_errors():
    with pytest.raises(ParameterError, match="divide"):
        MobileManipulator(physics_rate=500.0, control_rate=30.0)
    with pytest.raises(ParameterError, match="at most"):
        MobileManipulator(physics_rate=500.0, control_rate=1000.0)
    with pytest.raises(ParameterError, match="200 Hz"):
        MobileManipulator(physics_rate=100.0, control_rate=50.0)
    with pytest.raises(UnknownNameError, match="door, window, household, table"):
        MobileManipulator("garage")


def test_it_is_a_robot_and_passes_the_contract_checker():
    from repertoire.checks import check_robot

    robot = MobileManipulator("door")
    assert isinstance(robot, Robot) and robot.rate == 50.0
    check_robot(robot, move([0.02, 0, 0, 0, 0, 0.1]))


def test_reset_with_a_new_seed_relays_the_scene(robot):
    first = robot.reset(seed=0).fixtures["handle"]["grasp_pos"]
    obs = robot.reset(seed=7)
    assert robot.seed == 7 and not np.allclose(obs.fixtures["handle"]["grasp_pos"], first)
    assert not np.allclose(robot.handle_grasp_pose()[0], first)
    robot.reset(seed=0)
    np.testing.assert_allclose(robot.handle_grasp_pose()[0], first)


def rollout(robot: MobileManipulator, seed: int | None, steps: int = 15) -> list[np.ndarray]:
    """Tool positions and wrenches of a short push after ``reset(seed)``."""
    obs = robot.reset(seed)
    out = []
    for _ in range(steps):
        obs = robot.step(move([0.03, 0.02, 0, 0, 0, 0.1], hand_force=[0, 0, 5.0, 0, 0, 0]))
        out.append(np.concatenate((obs.ee_pos, obs.wrench)))
    return out


def test_reset_without_a_seed_is_reproducible_and_keeps_the_layout():
    robot = MobileManipulator("window")
    layout = robot.fixtures()
    a, b = rollout(robot, None), rollout(robot, None)  # a fresh robot, reset() twice
    assert all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))
    assert robot.seed == 0 and robot.reset().fixtures == layout  # the first reset is seed 0
    robot.reset(seed=5)
    c, d = robot.reset().fixtures, MobileManipulator("window", seed=5).fixtures()
    assert c == d and c != layout  # None goes on with seed 5's layout
    assert all(
        np.array_equal(x, y) for x, y in zip(rollout(robot, 5), rollout(robot, None), strict=True)
    )


def test_fixtures_are_json_ready_and_match_the_geometry_helpers():
    robot = MobileManipulator("household", seed=2)
    fixtures = robot.reset().fixtures
    assert json.loads(json.dumps(fixtures)) == fixtures
    assert set(fixtures) == {"handle", "door", "window", "sponge"}
    pos, rot = robot.handle_grasp_pose()
    assert np.array_equal(fixture(fixtures, "handle.grasp_pos"), pos)
    assert np.array_equal(fixture(fixtures, "handle.grasp_rot"), rot)
    assert np.array_equal(fixture(fixtures, "door.hinge"), robot.door_hinge()[0])
    _, normal, _, tangents = robot.window_region()
    assert np.array_equal(fixture(fixtures, "window.normal"), normal)
    assert np.array_equal(fixture(fixtures, "window.tangents"), tangents)
    door_only = MobileManipulator("door").fixtures()
    assert set(door_only) == {"handle", "door"}
    with pytest.raises(ParameterError, match=r"no window.*window or household"):
        fixture(door_only, "window.centre")
    assert set(MobileManipulator("table").fixtures()["objects"]) == {
        "red_box",
        "green_cylinder",
        "blue_box",
    }


def test_observation_fields_and_frames(robot):
    obs = robot.reset()
    assert obs.ee_pos.shape == (3,) and obs.ee_rot.shape == (3, 3) and obs.ee_quat.shape == (4,)
    assert obs.joints.shape == (6,) and obs.base.shape == (3,) and obs.wrench.shape == (6,)
    assert obs.gripper == pytest.approx(1.0) and obs.grasped is None
    assert set(obs.task) >= {"door.angle", "handle.angle", "window.wiped"}
    np.testing.assert_allclose(obs.ee_rot.T @ obs.ee_rot, np.eye(3), atol=1e-9)
    w, x, y, z = obs.ee_quat
    np.testing.assert_allclose(obs.ee_rot[0, 1], 2 * (x * y - w * z), atol=1e-9)
    assert robot.dt == pytest.approx(0.02) and obs.dt == robot.dt


def test_standing_still_is_still_and_feels_nothing(robot):
    obs0 = robot.reset()
    for _ in range(50):
        obs = robot.step(STILL)
    np.testing.assert_allclose(obs.ee_pos, obs0.ee_pos, atol=1e-4)
    np.testing.assert_allclose(obs.wrench, 0.0, atol=1e-6)
    raw = robot.raw_ft()  # the raw sensor does feel the tool's weight
    assert np.linalg.norm(raw[:3]) == pytest.approx(9.81 * robot_tool_mass(robot), rel=0.02)


def robot_tool_mass(robot: MobileManipulator) -> float:
    """Mass of everything behind the F/T sensor."""
    return float(robot.model.body_mass[robot.scene.tool_bodies].sum())


def test_commanded_twist_is_tracked_in_the_world_frame(robot):
    robot.reset()
    twist = np.array([0.05, -0.03, 0.04, 0.0, 0.0, 0.2])
    for _ in range(25):
        obs = robot.step(move(twist))
    np.testing.assert_allclose(obs.ee_twist, twist, atol=5e-3)
    start = robot.reset().ee_pos
    for _ in range(50):
        obs = robot.step(move([0.1, 0, 0, 0, 0, 0]))
    assert obs.ee_pos[0] - start[0] == pytest.approx(0.1, abs=0.01)
    arm_share = np.linalg.norm(obs.joints - robot.reset().joints)
    assert abs(obs.base[0]) < 0.03 and arm_share > 0.05  # the arm does most of a short move


def test_joint_limits_hold_under_a_long_push(robot):
    import mujoco

    hi = robot.model.jnt_range[robot.model.jnt_qposadr.tolist().index(robot.scene.arm_qpos[5]), 1]
    for sign in (1.0, -1.0):
        robot.reset()
        robot.data.qpos[robot.scene.arm_qpos[5]] = hi - 0.1  # wrist 3 near its upper limit
        robot.data.act[:] = robot.data.qpos[np.r_[robot.scene.base_qpos, robot.scene.arm_qpos]]
        mujoco.mj_forward(robot.model, robot.data)
        axis = robot.observation().ee_rot[:, 2]  # wrist 3 turns about tool z
        for _ in range(60):
            obs = robot.step(move(np.r_[0.0, 0.0, 0.0, sign * 1.0 * axis]))
            assert obs.joints[5] <= hi + 1e-3
    assert obs.joints[5] < hi - 0.1  # the other way is free


def test_wrench_equals_an_applied_hand_force_in_the_tool_frame(robot):
    obs = robot.reset()
    force, torque = np.array([8.0, -5.0, 15.0]), np.array([0.3, 0.0, -0.5])
    obs = robot.step(ManipAction(np.zeros(6), hand_force=np.r_[force, torque]))
    np.testing.assert_allclose(obs.wrench[:3], obs.ee_rot.T @ force, rtol=0.03, atol=0.05)
    np.testing.assert_allclose(obs.wrench[3:], obs.ee_rot.T @ torque, rtol=0.03, atol=0.02)
    np.testing.assert_allclose(obs.wrench_world()[:3], force, rtol=0.01)
    obs = robot.step(STILL)  # no hand_force: the hand let go
    np.testing.assert_allclose(obs.wrench, 0.0, atol=1e-6)


def test_force_following_moves_the_tool_along_the_hand(robot):
    obs = robot.reset()
    start = obs.ee_pos.copy()
    push = np.array([0.0, 12.0, 6.0, 0.0, 0.0, 0.0])
    for _ in range(75):
        obs = robot.step(
            move(admittance_twist(obs.wrench_world(), 2.0, 0.3, 0.01, 0.1), hand_force=push)
        )
    moved = obs.ee_pos - start
    assert np.linalg.norm(moved) > 0.1
    cos = moved @ push[:3] / np.linalg.norm(moved) / np.linalg.norm(push)
    assert cos > 0.95
    for _ in range(25):
        obs = robot.step(move(admittance_twist(obs.wrench_world(), 2.0, 0.3, 0.01, 0.1)))
    assert np.linalg.norm(obs.ee_twist[:3]) < 0.01  # let go: it stops


def test_label_and_operator_are_for_the_log_only(robot):
    robot.reset()
    plain = robot.step(move([0.05, 0, 0, 0, 0, 0], gripper=0.0))
    robot.reset()
    logged = robot.step(
        move([0.05, 0, 0, 0, 0, 0], gripper=0.0, label="turning", operator=np.ones(6))
    )
    assert np.array_equal(plain.ee_pos, logged.ee_pos) and plain.gripper == logged.gripper


def test_bad_step_input_is_rejected(robot):
    robot.reset()
    with pytest.raises(ParameterError, match="ManipAction"):
        robot.step(np.zeros(6))  # a bare twist is not an action
    with pytest.raises(ParameterError, match="6 finite"):
        ManipAction(np.zeros(5))
    with pytest.raises(ParameterError, match="6 finite"):
        ManipAction(np.array([np.nan, 0, 0, 0, 0, 0]))
    with pytest.raises(ParameterError, match="hand force"):
        ManipAction(np.zeros(6), hand_force=np.zeros(3))
    with pytest.raises(ParameterError, match="gripper"):
        ManipAction(np.zeros(6), gripper=float("nan"))
    with pytest.raises(ParameterError, match="no window"):
        robot.window_region()
