"""The simulated Pioneer 3DX: kinematics, limits, collisions, and what each sensor reads."""

import math

import numpy as np
import pytest

from repertoire.errors import ParameterError, PoseError
from repertoire.world.base import DEFAULT_SEED, Robot
from repertoire.world.grid import OccupancyGrid
from repertoire.world.mobile import PIONEER_3DX, DiffDriveRobot, RobotSpec
from repertoire.world.observation import Command
from repertoire.world.worlds import Target, World, load_world

INSTANT = RobotSpec(accel_max=1e9, alpha_max=1e9)  # no acceleration limits: exact kinematics


def room(size: float = 10.0, targets=(), walls=()) -> World:
    """A square room with 0.2 m walls, optional interior walls (x0, y0, x1, y1)."""
    grid = OccupancyGrid.blank(size, size, resolution=0.05)
    for x0, y0, x1, y1 in [
        (0, 0, size, 0.2),
        (0, size - 0.2, size, size),
        (0, 0, 0.2, size),
        (size - 0.2, 0, size, size),
        *walls,
    ]:
        grid.fill_rect(x0, y0, x1, y1)
    return World(
        name="room",
        grid=grid,
        targets=list(targets),
        start=None,
        description="test room",
        source="built-in",
    )


def test_straight_and_arc_motion_follow_the_unicycle_model():
    robot = DiffDriveRobot(room(), INSTANT, sensor_noise=0.0)
    robot.reset(start=(3.0, 3.0, 0.0))
    for _ in range(10):
        robot.step(Command(0.5, 0.0))
    np.testing.assert_allclose(robot.pose, [3.5, 3.0, 0.0], atol=1e-9)

    robot.reset(start=(5.0, 3.0, 0.0))
    v, w, steps = 0.4, 0.5, 20
    for _ in range(steps):
        robot.step(Command(v, w))
    t = steps * robot.dt
    expected = [5.0 + v / w * math.sin(w * t), 3.0 + v / w * (1 - math.cos(w * t)), w * t]
    np.testing.assert_allclose(robot.pose, expected, atol=1e-9)


def test_commands_are_limited_to_the_datasheet_speed_and_turn_rate():
    robot = DiffDriveRobot(room(), INSTANT, sensor_noise=0.0)
    robot.reset(start=(5.0, 5.0, 0.0))
    obs = robot.step(Command(10.0, -20.0))
    assert obs.velocity.v == pytest.approx(PIONEER_3DX.v_max)
    assert obs.velocity.omega == pytest.approx(-PIONEER_3DX.omega_max)
    assert PIONEER_3DX.v_max == 1.2 and PIONEER_3DX.omega_max == pytest.approx(math.radians(300))


def test_acceleration_limit_ramps_speed_up():
    robot = DiffDriveRobot(room(), sensor_noise=0.0)
    robot.reset(start=(5.0, 5.0, 0.0))
    speeds = [robot.step(Command(0.5, 0.0)).velocity.v for _ in range(8)]
    assert speeds[0] == pytest.approx(PIONEER_3DX.accel_max * robot.dt)
    assert speeds[-1] == pytest.approx(0.5)


def test_driving_into_a_wall_stops_the_robot_and_counts_one_collision_per_contact():
    robot = DiffDriveRobot(room(), INSTANT, sensor_noise=0.0)
    robot.reset(start=(8.0, 5.0, 0.0))
    hits = [robot.step(Command(1.0, 0.0)).collision for _ in range(30)]
    assert sum(hits) > 10 and robot.collisions == 1  # pushing on against the wall: one contact
    robot.step(Command(-0.5, 0.0))
    robot.step(Command(-0.5, 0.0))
    assert robot.step(Command(1.0, 0.0)).collision or robot.step(Command(1.0, 0.0)).collision
    assert robot.collisions == 2
    # the front of the footprint is at or before the wall face x = 9.8
    assert robot.pose[0] + PIONEER_3DX.length / 2 <= 9.8 + 1e-9
    assert robot.velocity == Command(0.0, 0.0)
    assert robot.world.grid.is_free(robot.pose[:2][None])[0]


def test_a_thin_wall_cannot_be_tunnelled_through_at_full_speed():
    world = room(walls=[(5.0, 0.2, 5.05, 9.8)])  # one cell thick
    robot = DiffDriveRobot(world, INSTANT, sensor_noise=0.0)
    robot.reset(start=(3.0, 5.0, 0.0))
    for _ in range(40):
        robot.step(Command(1.2, 0.0))
    assert robot.pose[0] < 5.0 and robot.collisions > 0


def test_laser_reads_the_distance_to_the_walls_of_the_room():
    robot = DiffDriveRobot(room(), sensor_noise=0.0)
    obs = robot.reset(start=(4.0, 5.0, 0.0))
    assert obs.laser.shape == (181,) and obs.laser_angles[0] == pytest.approx(-math.pi / 2)
    res = robot.world.grid.resolution
    ahead = obs.laser[90]
    assert ahead == pytest.approx(9.8 - 4.0 - 0.17, abs=res)
    left, right = obs.laser[180], obs.laser[0]
    assert left == pytest.approx(9.8 - 5.0, abs=res) and right == pytest.approx(5.0 - 0.2, abs=res)
    points = obs.laser_points()
    assert points[90] == pytest.approx([0.17 + ahead, 0.0])


def test_laser_reports_max_range_when_nothing_is_in_reach():
    robot = DiffDriveRobot(room(size=30.0), sensor_noise=0.0)
    obs = robot.reset(start=(5.0, 15.0, 0.0))
    assert obs.laser[90] == pytest.approx(PIONEER_3DX.laser.max_range)


def test_sonar_rings_see_front_and_rear_walls():
    robot = DiffDriveRobot(room(), sensor_noise=0.0)
    obs = robot.reset(start=(1.0, 5.0, 0.0))  # rear of the robot 0.8 m - half length from wall
    assert obs.sonar.shape == (16,)
    rear = obs.sonar[[11, 12]]  # the two sonars pointing straight back (+-170 deg)
    assert np.all(rear == pytest.approx(1.0 - 0.2 - 0.255, abs=0.08))
    assert obs.sonar[3] == pytest.approx(min(9.8 - 1.0 - 0.166, 5.0), abs=0.08)


def test_sonar_cone_points_span_each_beam_at_its_range():
    robot = DiffDriveRobot(room(), sensor_noise=0.0)
    obs = robot.reset(start=(5.0, 5.0, 0.3))
    assert obs.sonar_cone == PIONEER_3DX.sonar.cone
    cone = obs.sonar_cone_points(samples=5).reshape(16, 5, 2) - obs.sonar_origins[:, None, :]
    ranges = np.hypot(cone[..., 0], cone[..., 1])
    np.testing.assert_allclose(ranges, np.broadcast_to(obs.sonar[:, None], ranges.shape))
    np.testing.assert_allclose(cone[:, 2] + obs.sonar_origins, obs.sonar_points())
    spread = np.arctan2(cone[:, -1, 1], cone[:, -1, 0]) - np.arctan2(cone[:, 0, 1], cone[:, 0, 0])
    np.testing.assert_allclose(np.mod(spread, 2 * math.pi), PIONEER_3DX.sonar.cone)


def test_camera_sees_targets_in_view_and_not_behind_walls_or_behind_it():
    targets = [Target(7.0, 5.0, "green"), Target(2.0, 5.0, "red"), Target(7.0, 8.5, "blue")]
    world = room(targets=targets, walls=[(6.0, 7.0, 9.8, 7.2)])
    robot = DiffDriveRobot(world, sensor_noise=0.0)
    obs = robot.reset(start=(4.0, 5.0, 0.0))
    seen = {b.color: b for b in obs.blobs}
    assert set(seen) == {"green"}  # red is behind the robot, blue behind the interior wall
    assert seen["green"].bearing == pytest.approx(0.0, abs=1e-9)
    assert seen["green"].range == pytest.approx(7.0 - 4.0 - 0.12)
    assert obs.blob("green") is seen["green"] and obs.blob("red") is None


def test_noise_is_seeded_and_zero_noise_is_exact():
    def reading(noise, seed):
        robot = DiffDriveRobot(room(), sensor_noise=noise)
        return robot.reset(seed=seed, start=(4.0, 5.0, 0.0)).laser

    exact = reading(0.0, 1)
    np.testing.assert_array_equal(exact, reading(0.0, 2))
    noisy = reading(0.02, 1)
    np.testing.assert_array_equal(noisy, reading(0.02, 1))
    assert 0.01 < np.std(noisy - exact) < 0.03


def test_the_robot_satisfies_the_robot_contract():
    robot = DiffDriveRobot(room())
    assert isinstance(robot, Robot) and robot.rate == 10.0


def test_reset_without_start_starts_at_the_worlds_start():
    world = load_world("two-corridors")
    robot = DiffDriveRobot(world)
    for seed in (1, 2, None):
        np.testing.assert_array_equal(robot.reset(seed).pose, world.start)
    declared = World("room", room().grid, start=np.array([3.0, 4.0, 7.0]))
    np.testing.assert_allclose(
        DiffDriveRobot(declared).reset(0).pose, [3.0, 4.0, 7.0 - 2 * math.pi]
    )


def test_a_random_start_is_a_free_pose_drawn_from_the_seed():
    world = room()
    a = DiffDriveRobot(world).reset(seed=5, start="random").pose
    b = DiffDriveRobot(world).reset(seed=5, start="random").pose
    c = DiffDriveRobot(world).reset(seed=6, start="random").pose
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, c)
    assert world.grid.clearance(a[None, :2])[0] >= PIONEER_3DX.radius
    # the recorded derivation: the first of two generators spawned from the seed
    layout = np.random.default_rng(np.random.SeedSequence(5).spawn(2)[0])
    robot = DiffDriveRobot(world)
    np.testing.assert_array_equal(
        a, world.grid.sample_free_pose(layout, clearance=robot.start_clearance)
    )


def test_reset_without_a_seed_is_reproducible_and_never_draws_os_entropy(monkeypatch):
    real_rng, real_sequence = np.random.default_rng, np.random.SeedSequence

    def rng(seed=None):
        assert seed is not None, "default_rng() drew OS entropy"
        return real_rng(seed)

    def sequence(entropy=None, **kwargs):
        assert entropy is not None, "SeedSequence() drew OS entropy"
        return real_sequence(entropy, **kwargs)

    monkeypatch.setattr(np.random, "default_rng", rng)
    monkeypatch.setattr(np.random, "SeedSequence", sequence)

    def two_resets(first_seed=None):
        robot = DiffDriveRobot(room(), sensor_noise=0.02)
        first = robot.reset(first_seed, start="random")
        second = robot.reset(start="random")  # goes on from the first reset's generators
        return first, second

    first, second = two_resets()
    again_first, again_second = two_resets()
    for a, b in ((first, again_first), (second, again_second)):
        np.testing.assert_array_equal(a.pose, b.pose)
        np.testing.assert_array_equal(a.laser, b.laser)
    assert not np.array_equal(first.pose, second.pose)
    # the first reset without a seed is DEFAULT_SEED's
    seeded, seeded_second = two_resets(DEFAULT_SEED)
    np.testing.assert_array_equal(first.pose, seeded.pose)
    np.testing.assert_array_equal(first.laser, seeded.laser)
    np.testing.assert_array_equal(second.laser, seeded_second.laser)


def test_noise_goes_on_across_unseeded_resets_at_a_fixed_start():
    robot = DiffDriveRobot(room(), sensor_noise=0.02)
    first = robot.reset(3, start=(4.0, 5.0, 0.0)).laser
    second = robot.reset(start=(4.0, 5.0, 0.0)).laser
    assert not np.array_equal(first, second)
    np.testing.assert_array_equal(first, robot.reset(3, start=(4.0, 5.0, 0.0)).laser)


def test_an_unknown_start_word_is_refused():
    with pytest.raises(ParameterError, match="random"):
        DiffDriveRobot(room()).reset(0, start="anywhere")


@pytest.mark.parametrize(
    "start, message",
    [
        ((0.1, 5.0, 0.0), "inside an obstacle"),
        ((50.0, 5.0, 0.0), "outside world"),
        ((float("nan"), 5.0, 0.0), "finite"),
    ],
)
def test_bad_start_poses_are_refused_with_a_fix(start, message):
    robot = DiffDriveRobot(room())
    with pytest.raises(PoseError, match=message):
        robot.reset(start=start)


def test_bad_rate_noise_and_commands_are_refused():
    with pytest.raises(ParameterError):
        DiffDriveRobot(room(), rate=0)
    with pytest.raises(ParameterError):
        DiffDriveRobot(room(), sensor_noise=-1)
    robot = DiffDriveRobot(room())
    robot.reset(start=(5, 5, 0))
    with pytest.raises(ParameterError):
        robot.step(Command(float("inf"), 0.0))
