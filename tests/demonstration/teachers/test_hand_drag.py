"""Teaching MOVE_ARM by dragging the gripper: a scripted person pulls, the robot yields by the
paper's admittance law on its gravity-compensated wrist sensor, MOVE_ARM replays the drag."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from repertoire.demonstration.dataset import Demonstration
from repertoire.demonstration.teachers.hand_drag import (
    DragError,
    DragStyle,
    HandDrag,
    WristSensor,
    drag_demonstration,
)
from repertoire.errors import ParameterError
from repertoire.programs.database import Program
from repertoire.programs.executor import ProgramRun
from repertoire.programs.graph import Graph, Node
from repertoire.world.manipulator import ManipAction, MobileManipulator

SEEDS = (0, 1)
POSITION = ("ee.x", "ee.y", "ee.z")
QUATERNION = ("ee.qw", "ee.qx", "ee.qy", "ee.qz")
FORCE = ("wrench.fx", "wrench.fy", "wrench.fz")


def rotated(quat: np.ndarray, degrees: float) -> np.ndarray:
    """``quat`` (w first) turned about the tool's own z axis: a wrist rotation."""
    turn = Rotation.from_quat(quat, scalar_first=True) * Rotation.from_euler("z", degrees, True)
    return turn.as_quat(scalar_first=True)


def angle_between(q1: np.ndarray, q2: np.ndarray) -> float:
    """The rotation angle between two orientations (w-first quaternions) [rad]."""
    a, b = Rotation.from_quat(q1, scalar_first=True), Rotation.from_quat(q2, scalar_first=True)
    return float((a * b.inv()).magnitude())


def column(demo: Demonstration, names: tuple[str, ...]) -> np.ndarray:
    return np.column_stack([demo.column(n) for n in names]).astype(float)


@pytest.fixture(scope="module")
def robot() -> MobileManipulator:
    return MobileManipulator("table")


@pytest.fixture(scope="module")
def targets(robot):
    """Forward and down 11.7 cm, then 17 cm to the right with a 25 degree wrist rotation."""
    home = robot.reset(seed=0)
    first = home.ee_pos + np.array([0.10, 0.0, -0.06])
    second = first + np.array([0.0, -0.17, 0.0])
    return [(first, home.ee_quat), (second, rotated(home.ee_quat, 25.0))]


@pytest.fixture(scope="module")
def drags(robot, targets, tmp_path_factory):
    """One drag demonstration per seed, written to a parquet file: {seed: (demo, path)}."""
    folder = tmp_path_factory.mktemp("drags")
    out = {}
    for seed in SEEDS:
        path = folder / f"drag-{seed}.parquet"
        out[seed] = (drag_demonstration(robot, targets, seed=seed, out=path), path)
    return out


def test_a_drag_ends_at_the_last_target(drags, targets):
    position, quaternion = targets[-1]
    for demo, path in drags.values():
        end = column(demo, POSITION)[-1]
        assert np.linalg.norm(end - position) < 0.015
        assert angle_between(column(demo, QUATERNION)[-1], quaternion) < math.radians(5.0)
        stored = Demonstration.read(path)
        assert len(stored) == len(demo)
        np.testing.assert_allclose(column(stored, POSITION)[-1], end)
        assert stored.meta["teacher"]["name"] == "hand-drag"
        assert stored.meta["labels"] == ["drag-arm"]
        assert stored.meta["behaviors"]["drag-arm"]["params"]["dead_band_force"] == 2.0


def test_the_recorded_force_stays_within_a_humans_strength(drags):
    for demo, _ in drags.values():
        force = np.linalg.norm(column(demo, FORCE), axis=1)
        assert 10.0 < force.max() < 40.0  # a firm pull, never more than a hand gives
        torque = np.linalg.norm(column(demo, ("wrench.tx", "wrench.ty", "wrench.tz")), axis=1)
        assert torque.max() < 3.0


def test_the_recorded_twist_is_the_robots_response_to_the_felt_force(drags):
    demo, _ = drags[0]
    twist = column(demo, ("cmd.vx", "cmd.vy", "cmd.vz"))
    force = column(demo, FORCE)  # tool frame; the response is to the force one step earlier
    moving = np.linalg.norm(twist, axis=1) > 0.02
    assert moving.sum() > 50 and (~moving).sum() > 20  # it moved, and it stood still
    speed = np.linalg.norm(twist[1:], axis=1)
    assert np.all(speed <= 0.01 * np.linalg.norm(force[:-1], axis=1) + 0.03)


def test_the_person_goes_a_little_past_each_target_and_pauses_there(drags, targets):
    for demo, _ in drags.values():
        path = column(demo, POSITION)
        speed = np.linalg.norm(column(demo, ("ee.vx", "ee.vy", "ee.vz")), axis=1)
        start = path[0]
        for position, _ in targets:
            way = (position - start) / np.linalg.norm(position - start)
            past = float(np.max((path - position) @ way))
            assert 0.001 < past < 0.015
            still = (np.linalg.norm(path - position, axis=1) < 0.01) & (speed < 0.002)
            longest = max(len(run) for run in "".join("x" if s else " " for s in still).split())
            assert longest * demo.meta["rate"] ** -1 >= 0.25
            start = position


def test_move_arm_trained_on_the_drag_reproduces_its_end_pose(drags, tmp_path):
    demo, path = drags[0]
    program = Program("move", Graph("arm", {"arm": Node("arm", primitive="MOVE_ARM")}, []))
    program.write(tmp_path / "move.xml")
    poses = {}

    def record(event):
        if event["event"] == "node_finished":
            poses[event["node"]] = [float(v) for v in event["outputs"]["pose"].split(",")]

    run = ProgramRun(program, MobileManipulator("table"), seed=0, snapshots=False, on_event=record)
    assert run.start() == "paused" and run.request.kind == "drag-arm"
    run.train("arm", path)
    assert run.resume() == "succeeded"
    pose = np.array(poses["arm"])
    assert np.linalg.norm(pose[:3] - column(demo, POSITION)[-1]) < 0.01
    assert angle_between(pose[3:], column(demo, QUATERNION)[-1]) < math.radians(5.0)


def test_two_people_drag_with_different_force_profiles(drags):
    profiles, peaks = [], []
    for demo, _ in drags.values():
        force = np.linalg.norm(column(demo, FORCE), axis=1)
        profiles.append(np.interp(np.linspace(0, 1, 300), np.linspace(0, 1, len(force)), force))
        peaks.append(force.max())
    assert float(np.sqrt(np.mean((profiles[0] - profiles[1]) ** 2))) > 1.0
    assert abs(peaks[0] - peaks[1]) > 0.5


def test_a_hand_inside_the_dead_band_does_not_move_the_arm(robot, targets):
    gentle = DragStyle(
        max_force=1.2, min_force=1.0, max_torque=0.12, min_torque=0.1, start_delay=0.0
    )
    source = HandDrag(targets, seed=0, style=gentle, sensor=WristSensor(robot))
    obs = robot.reset(seed=0)
    source.reset(0)
    start, felt = obs.ee_pos.copy(), 0.0
    for _ in range(100):
        action = source(obs)
        assert np.all(action.twist == 0.0)
        obs = robot.step(action)
        felt = max(felt, float(np.linalg.norm(obs.wrench[:3])))
    assert felt > 0.8  # the hand was on the tool all along
    assert np.linalg.norm(obs.ee_pos - start) < 0.001


def test_a_person_who_cannot_reach_a_target_in_time_fails_with_one_line(robot, targets, tmp_path):
    out = tmp_path / "late.parquet"
    with pytest.raises(DragError, match="max_seconds") as info:
        drag_demonstration(robot, targets, seed=0, out=out, max_seconds=1.0)
    assert "\n" not in str(info.value) and "target 1 of 2" in str(info.value)
    assert not out.exists()


def test_gripper_commands_at_targets_pick_an_object_and_drop_it_in_the_bin(robot):
    home = robot.reset(seed=0)
    across = rotated(home.ee_quat, 90.0)  # fingers open sideways, clear of the table top
    box = robot.grasp_point("red_box")
    bin_right = np.array(robot.data.xpos[robot.model.body("bin_right").id])
    targets = [
        (box + np.array([-0.08, 0.0, 0.0]), across),
        (box, across),
        (box + np.array([0.0, 0.0, 0.12]), across),
        (bin_right + np.array([0.0, 0.0, 0.15]), across),
    ]
    demo = drag_demonstration(robot, targets, seed=0, gripper={1: 0.0, 3: 1.0})
    assert "red_box" in set(demo.column("grasped"))
    assert demo.column("gripper").min() < 0.1 and demo.column("gripper")[-1] > 0.9
    for _ in range(50):  # the box falls
        robot.step(ManipAction(np.zeros(6)))
    landed = robot.data.xpos[robot.scene.ids["red_box_body"]]
    assert np.all(np.abs(landed[:2] - bin_right[:2]) < 0.09)


def test_the_wrist_sensor_reads_the_hand_as_the_simulator_does(robot):
    sensor = WristSensor(robot)
    obs = robot.reset(seed=0)
    np.testing.assert_allclose(sensor(obs), 0.0, atol=1e-9)
    mass, com = sensor.tool_load()
    assert mass == pytest.approx(1.0) and com[2] > 0.0
    hand = np.array([4.0, -3.0, 2.0, 0.2, -0.1, 0.3])
    for _ in range(40):
        obs = robot.step(ManipAction(np.zeros(6), hand_force=hand))
    np.testing.assert_allclose(sensor(obs), hand, atol=0.05)


# -- the person alone, on observations the test makes ---------------------------------------


def pulls(robot, style=None, *, offset=(0.5, 0.0, 0.0), seconds=10.0, seed=0):
    """The person's hand forces (n, 6) while the tool stays put ``offset`` short of a target."""
    home = robot.reset(seed=0)
    target = home.ee_pos + np.asarray(offset)
    source = HandDrag([(target, home.ee_quat)], seed=seed, style=style)
    source.reset(seed)
    out = []
    for k in range(round(seconds / home.dt)):
        action = source(dataclasses.replace(home, t=k * home.dt))
        out.append(np.zeros(6) if action.hand_force is None else action.hand_force)
    return np.array(out), home.dt


def test_the_hand_trembles_at_1_to_3_hz_by_a_few_tenths_of_a_newton(robot):
    for seed in range(4):
        forces, dt = pulls(robot, seed=seed)
        across = forces[100:, 1]  # the pull is along x: sideways there is only tremor
        spectrum = np.abs(np.fft.rfft(across - across.mean()))
        peak = np.fft.rfftfreq(len(across), dt)[int(np.argmax(spectrum))]
        assert 1.0 <= peak <= 3.0
        assert 0.1 < across.std() < 0.5


def test_the_pull_saturates_at_a_hand_force_and_its_gain_wanders_slowly(robot):
    style = DragStyle(max_force=22.0)
    far, dt = pulls(robot, style)
    assert np.all(np.linalg.norm(far[100:, :3], axis=1) < 22.0 + 3 * style.tremor)
    assert np.linalg.norm(far[100:, :3], axis=1).mean() == pytest.approx(22.0, abs=0.3)
    near, _ = pulls(robot, style, offset=(0.04, 0.0, 0.0), seconds=20.0)
    second = round(1.0 / dt)
    means = near[100:, 0][: (len(near) - 100) // second * second].reshape(-1, second).mean(1)
    assert (means.max() - means.min()) / means.mean() > 0.1  # the gain wanders
    tenths = near[100:, 0][: (len(near) - 100) // 5 * 5].reshape(-1, 5).mean(1)
    assert np.corrcoef(tenths[:-1], tenths[1:])[0, 1] > 0.8  # slowly: over seconds


def test_a_seed_draws_one_person_and_a_reset_repeats_them(robot):
    once, _ = pulls(robot, seed=5, seconds=2.0)
    again, _ = pulls(robot, seed=5, seconds=2.0)
    other, _ = pulls(robot, seed=6, seconds=2.0)
    np.testing.assert_array_equal(once, again)
    assert not np.allclose(once, other)
    assert DragStyle.from_seed(5) != DragStyle.from_seed(6)


def test_targets_and_gripper_commands_are_checked(targets):
    bad = (
        lambda: HandDrag([], seed=0),
        lambda: HandDrag([(np.zeros(2), np.array([1.0, 0, 0, 0]))], seed=0),
        lambda: HandDrag([(np.zeros(3), np.zeros(4))], seed=0),
        lambda: HandDrag([(np.full(3, np.nan), np.array([1.0, 0, 0, 0]))], seed=0),
        lambda: HandDrag(targets, seed=0, gripper={2: 0.0}),
        lambda: HandDrag(targets, seed=0, gripper={0: 2.0}),
        lambda: DragStyle(max_force=1.0, min_force=2.0),
    )
    for make in bad:
        with pytest.raises(ParameterError) as info:
            make()
        assert "\n" not in str(info.value)


def test_the_description_is_json_ready(targets):
    source = HandDrag(targets, seed=3, gripper={1: 0.0})
    described = json.loads(json.dumps(source.describe()))
    assert described["seed"] == 3 and described["gripper"] == {"1": 0.0}
    assert len(described["targets"]) == 2
    json.dumps(source.behaviors())
    assert source.spec == "hand-drag"
