"""The navigation step log under the Recorder: one row per step, observation and command
aligned, every primitive's vote, early stop at the goal."""

import numpy as np
import pytest

from repertoire.behaviors.controller import command_vector
from repertoire.demonstration.columns import NAV
from repertoire.demonstration.record import NavLog, Recorder, navigation_repertoire
from repertoire.world.mobile import DiffDriveRobot
from repertoire.world.observation import Command
from repertoire.world.worlds import load_world


class Scripted:
    """A command source that replays a fixed list of commands and remembers what it saw."""

    def __init__(self, commands):
        self.commands, self.seen = list(commands), []

    def reset(self, seed=None):
        self.seen = []

    def __call__(self, obs):
        self.seen.append(obs)
        return self.commands[len(self.seen) - 1]


def _record(commands, world="two-corridors", **kwargs):
    robot = DiffDriveRobot(load_world(world), sensor_noise=0.0)
    source = Scripted(commands)
    run = Recorder(robot, NavLog(navigation_repertoire())).record(
        source, steps=len(commands), **kwargs
    )
    return run, source


def test_row_i_holds_the_observation_at_pose_i_and_the_command_issued_from_it():
    commands = [Command(0.3, 0.2 * np.sin(k / 5)) for k in range(40)]
    run, source = _record(commands, start=np.array([2.0, 5.0, 0.0]))
    demo = run.demonstration
    assert len(demo) == 40 and run.steps == 40
    np.testing.assert_allclose(demo.commands(), np.array(commands))
    np.testing.assert_allclose(demo.poses(), [o.pose for o in source.seen])
    np.testing.assert_allclose(demo.laser(), [o.laser for o in source.seen], rtol=1e-6)
    np.testing.assert_allclose(demo.column("t"), np.arange(40) * 0.1, atol=1e-9)
    expected = np.array([command_vector(c) for c in commands])
    np.testing.assert_allclose(
        np.column_stack((demo.column("cmd.x"), demo.column("cmd.y"))), expected
    )


def test_votes_and_preconditions_of_every_primitive_are_logged():
    run, source = _record([Command(0.2, 0.0)] * 10, start=np.array([2.0, 5.0, 0.0]))
    demo = run.demonstration
    for primitive in navigation_repertoire():
        active, vote = primitive.evaluate(source.seen[3])
        assert demo.active(primitive.name)[3] == active
        np.testing.assert_allclose(demo.votes(primitive.name)[3], vote)
    assert demo.meta["primitives"][0] == {"name": "avoid", "params": {"distance": 1.0}}


def test_recording_stops_when_the_goal_is_reached():
    world = load_world("two-corridors").with_goal(3.0, 5.0)
    robot = DiffDriveRobot(world, sensor_noise=0.0)
    run = Recorder(robot, NavLog(navigation_repertoire())).record(
        Scripted([Command(0.4, 0.0)] * 100), steps=100, start=np.array([2.0, 5.0, 0.0])
    )
    assert run.reached_goal and run.steps < 40
    assert run.summary()["reached_goal"] is True
    assert run.final_pose[0] == pytest.approx(2.5, abs=0.1)


def test_summary_reports_path_length_and_clearance():
    run, _ = _record([Command(0.5, 0.0)] * 20, start=np.array([5.0, 2.0, 0.0]))
    summary = run.summary()
    assert summary["path_length_m"] == pytest.approx(run.final_pose[0] - 5.0, abs=1e-6)
    assert 0 < summary["min_clearance_m"] < 2.0 and summary["collisions"] == 0


def test_columns_are_the_nav_schema_bound_to_the_repertoire_in_order():
    run, _ = _record([Command(0.2, 0.0)] * 5, start=np.array([2.0, 5.0, 0.0]))
    names = [p.name for p in navigation_repertoire()]
    assert run.demonstration.columns == NAV.names(primitive=names)
    assert run.demonstration.columns[:8] == [
        "t",
        "pose.x",
        "pose.y",
        "pose.theta",
        "cmd.v",
        "cmd.omega",
        "cmd.x",
        "cmd.y",
    ]
    assert run.demonstration.columns[8:11] == ["vote.avoid.x", "vote.avoid.y", "active.avoid"]
    for key in (k for m in NAV.metadata for k in m.keys if m.required):
        assert key in run.demonstration.meta, key


def test_a_huge_step_budget_allocates_nothing_up_front():
    world = load_world("two-corridors").with_goal(3.0, 5.0)
    robot = DiffDriveRobot(world, sensor_noise=0.0)
    run = Recorder(robot, NavLog(navigation_repertoire(["avoid"]))).record(
        Scripted([Command(0.4, 0.0)] * 100), steps=10**9, start=np.array([2.0, 5.0, 0.0])
    )
    assert run.reached_goal and run.steps < 40


def test_the_written_file_reads_back_and_validates(tmp_path):
    run, _ = _record([Command(0.3, 0.1)] * 8, start=np.array([2.0, 5.0, 0.0]))
    from repertoire.demonstration.dataset import Demonstration

    back = Demonstration.read(run.demonstration.write(tmp_path / "nav.parquet"))
    assert back.columns == run.demonstration.columns
    assert back.table.equals(run.demonstration.table.combine_chunks())
