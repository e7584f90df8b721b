"""The generic Recorder and its row buffers: any robot, any command source, any step log."""

import numpy as np
import pyarrow as pa
import pytest

from repertoire.demonstration.recorder import Recorder, Recording, Rows
from repertoire.demonstration.schema import Column, Group, Schema
from repertoire.errors import ParameterError

LINE = Schema(
    kind="line",
    name="line demonstration",
    commands="tests",
    entries=(
        Group("t", (Column("t", pa.float64(), "s", "time"),)),
        Group("x", (Column("x", pa.float64(), "m", "position"),)),
        Group("cmd", (Column("cmd", pa.float64(), "m/s", "speed"),)),
        Group("trace", (Column("trace", pa.list_(pa.float32()), "m", "two readings", (2,)),)),
        Group("note", (Column("note", pa.string(), "", "a word", nullable=True),)),
    ),
)


class LineRobot:
    """A point on a line: the smallest Robot (reset(seed) -> obs, step(action) -> obs)."""

    rate = 10.0

    def reset(self, seed=None, start=0.0):
        self.t, self.x = 0.0, float(start)
        return (self.t, self.x)

    def step(self, speed):
        self.t += 1 / self.rate
        self.x += speed / self.rate
        return (self.t, self.x)


class Constant:
    def __init__(self, speed):
        self.speed, self.resets = speed, []

    def reset(self, seed=None):
        self.resets.append(seed)

    def __call__(self, obs):
        return self.speed


class LineLog:
    """Stops at x >= 1; the result is a bare Recording."""

    schema = LINE

    def __init__(self):
        self.began = None

    def begin(self, robot, source, obs):
        self.began = obs

    def row(self, obs, action):
        return {
            "t": obs[0],
            "x": obs[1],
            "cmd": action,
            "trace": [obs[1], -obs[1]],
            "note": None if action > 0 else "still",
        }

    def done(self, robot, source, obs):
        return obs[1] >= 1.0 - 1e-9

    def metadata(self, robot, source, demo):
        return {"kind": "line", "rate": robot.rate, "rows_seen": len(demo)}

    def result(self, demo, robot, source, obs):
        return Recording(demo, len(demo), extra={"x": obs[1]})


def test_any_robot_and_source_are_recorded_row_by_row_and_stop_when_the_log_says():
    source, step_log = Constant(2.0), LineLog()
    calls = []
    run = Recorder(LineRobot(), step_log).record(
        source,
        steps=10**9,
        seed=4,
        start=0.2,
        meta={"teacher": "constant"},
        on_step=lambda n, total: calls.append(n),
    )
    demo = run.demonstration
    assert run.steps == len(demo) == 4 and calls == [1, 2, 3, 4]
    assert demo.columns == ["t", "x", "cmd", "trace", "note"]
    np.testing.assert_allclose(demo.column("x"), [0.2, 0.4, 0.6, 0.8])
    assert demo.table.schema.field("trace").type == pa.list_(pa.float32())
    assert demo.meta["seed"] == 4 and demo.meta["rows_seen"] == 4 and source.resets == [4]
    assert demo.meta["format"] == "repertoire.demonstration/1" and "software" in demo.meta
    assert demo.meta["teacher"] == "constant" and step_log.began == (0.0, 0.2)
    assert run.summary() == {"steps": 4, "x": pytest.approx(1.0)}


def test_rows_flush_in_chunks_and_keep_nulls_and_order():
    rows = Rows(LINE, chunk=3)
    for k in range(7):
        rows.append(
            {
                "note": None if k % 2 else "w",
                "t": k / 10,
                "x": float(k),
                "cmd": 1.0,
                "trace": np.array([k, k + 1], dtype=float),
            }
        )
    assert len(rows) == 7
    table = rows.table()
    assert table.column_names == LINE.names() and table.column("x").num_chunks == 3
    assert table.column("note").to_pylist() == ["w", None] * 3 + ["w"]
    assert table.column("trace").to_pylist()[6] == [6.0, 7.0]


def test_a_row_with_a_missing_or_unknown_column_names_it():
    rows = Rows(LINE)
    with pytest.raises(KeyError, match=r"missing: \['note'\], unknown: \['nte'\]"):
        rows.append({"t": 0.0, "x": 0.0, "cmd": 0.0, "trace": [0, 0], "nte": None})


def test_an_empty_recording_has_typed_empty_columns():
    table = Rows(LINE).table()
    assert table.num_rows == 0 and table.schema.field("cmd").type == pa.float64()


def test_steps_must_be_a_positive_whole_number():
    with pytest.raises(ParameterError, match="steps"):
        Recorder(LineRobot(), LineLog()).record(Constant(1.0), steps=0)


# -- the manipulator's step log -----------------------------------------------------------------
@pytest.fixture(scope="module")
def door_run():
    pytest.importorskip("mujoco")
    from repertoire.demonstration.record_manip import ManipLog, steps_for
    from repertoire.demonstration.teachers import make_teacher
    from repertoire.world.manipulator.robot import MobileManipulator

    robot = MobileManipulator("door", seed=2)
    seen = []
    teacher = make_teacher("door", seed=2)

    def watched(obs):
        action = teacher(obs)
        seen.append((obs, action))
        return action

    watched.reset = teacher.reset
    watched.describe, watched.behaviors = teacher.describe, teacher.behaviors
    run = Recorder(robot, ManipLog()).record(watched, steps=steps_for(robot, 3.0), seed=2)
    return run, seen, robot


def test_manip_rows_hold_the_observation_and_the_action_by_column_name(door_run):
    from repertoire.demonstration.columns import MANIP

    run, seen, _ = door_run
    demo = run.demonstration
    assert demo.columns == MANIP.names() and len(demo) == len(seen) == 150
    obs, action = seen[100]
    np.testing.assert_array_equal(
        [demo.column(n)[100] for n in MANIP.names(group="wrench.torque")], obs.wrench[3:]
    )
    np.testing.assert_array_equal(
        [demo.column(n)[100] for n in MANIP.names(group="cmd")], action.operator
    )
    assert demo.column("label")[100] == action.label
    assert demo.column("handle.angle")[100] == obs.task["handle.angle"]


def test_manip_metadata_has_every_declared_key_and_the_reset_fixtures(door_run):
    from repertoire.demonstration.columns import MANIP

    run, seen, robot = door_run
    meta = run.demonstration.meta
    for key in (k for m in MANIP.metadata for k in m.keys if m.required):
        assert key in meta, key
    assert meta["fixtures"] == seen[0][0].fixtures
    assert meta["teacher"]["seed"] == 2 and meta["seed"] == robot.seed == 2
    assert meta["columns"]["wrench.fx"] == {
        "unit": "N",
        "meaning": "wrist force along tool x, on the tool",
    }
    assert run.summary()["finished"] is False and run.labels == ["stand-still", "force-following"]
