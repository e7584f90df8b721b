"""The manipulation teachers: scripted door, window and household demonstrations."""

from pathlib import Path

import numpy as np
import pytest

from repertoire.behaviors.constraints import SEQUENCES
from repertoire.demonstration.record_manip import (
    MANIP,
    ManipLog,
    Recorder,
    label_sequence,
    label_spans,
    steps_for,
)
from repertoire.demonstration.teachers import (
    TASKS,
    DoorTeacher,
    HouseholdTeacher,
    ManipulationStyle,
    WindowTeacher,
    make_teacher,
)
from repertoire.errors import ParameterError, UnknownNameError
from repertoire.world.base import CommandSource

pytest.importorskip("mujoco")
from repertoire.world.manipulator import ManipAction, MobileManipulator

DOCS = Path(__file__).resolve().parents[3] / "docs" / "demonstration-format.md"
WRENCH = [f"wrench.{a}" for a in ("fx", "fy", "fz", "tx", "ty", "tz")]


def record(task, seed, max_seconds=200.0):
    robot = MobileManipulator(task)
    return Recorder(robot, ManipLog()).record(
        make_teacher(task, seed=seed), seed=seed, steps=steps_for(robot, max_seconds)
    )


@pytest.fixture(scope="module")
def door():
    return record("door", 3)


@pytest.fixture(scope="module")
def window():
    return record("window", 5)


def wrench_of(run):
    return np.column_stack([run.demonstration.column(c) for c in WRENCH])


def test_door_opens_past_one_radian_with_the_paper_sequence(door):
    assert door.summary()["finished"]
    assert label_sequence(door.demonstration.column("label")) == list(SEQUENCES["door"])
    assert door.door_angle > 1.0
    wrench = wrench_of(door)
    assert np.all(np.isfinite(wrench)) and np.abs(wrench).max() < 500.0


def test_window_wipes_most_of_the_region(window):
    assert label_sequence(window.demonstration.column("label")) == list(SEQUENCES["window"])
    assert window.wiped > 0.6
    assert np.all(np.isfinite(wrench_of(window))) and window.max_force < 500.0


@pytest.mark.parametrize(
    "task,seed", [("door", 11), ("door", 29), ("door", 46), ("window", 13), ("window", 38)]
)
def test_forces_stay_bounded_over_seeds(task, seed):
    run = record(task, seed)
    assert run.labels == list(SEQUENCES[task])
    assert run.finite and run.max_force < 500.0 and run.max_torque < 100.0
    if task == "door":
        assert run.door_angle > 1.0
    else:
        assert run.wiped > 0.6


def test_household_runs_window_then_door():
    run = record("household", 2, max_seconds=240.0)
    assert run.labels == list(SEQUENCES["household"])
    assert run.wiped > 0.6 and run.door_angle > 1.0 and run.max_force < 500.0


def test_columns_are_exactly_the_declared_schema_and_documented(door):
    demo = door.demonstration
    assert demo.columns == MANIP.names()
    text = DOCS.read_text()
    missing = [name for name in MANIP.names() if f"`{name}`" not in text]
    assert not missing, f"undocumented columns: {missing}"
    meta = demo.meta
    for key in (
        "format",
        "kind",
        "rate",
        "physics_rate",
        "robot",
        "task",
        "seed",
        "labels",
        "software",
        "sensors",
        "behaviors",
        "fixtures",
    ):
        assert key in meta, key
    assert meta["teacher"]["name"] == "door-teacher"
    assert meta["fixtures"] == MobileManipulator("door", seed=3).fixtures()  # at the reset
    assert meta["rate"] == 50.0 and meta["physics_rate"] == 500.0 and meta["kind"] == "manip"
    assert meta["labels"] == list(SEQUENCES["door"])
    t = demo.column("t")
    assert np.allclose(np.diff(t), 0.02)


def test_written_file_reads_back(door, tmp_path):
    from repertoire.demonstration.dataset import Demonstration

    path = door.demonstration.write(tmp_path / "door.parquet")
    back = Demonstration.read(path)
    assert back.columns == MANIP.names()
    assert list(back.column("label")) == list(door.demonstration.column("label"))
    grasped = back.column("grasped")
    assert grasped[0] is None and "handle" in set(grasped[grasped != None])  # noqa: E711


def test_labels_switch_late_after_the_physical_change(door):
    demo = door.demonstration
    spans = {
        label: (a, b)
        for label, a, b in label_spans(demo.column("label"))
        if label in ("turning", "pulling")
    }
    handle = demo.column("handle.angle")
    first_pull = spans["pulling"][0]
    turned = int(np.argmax(handle >= 0.5))  # the lever is down: the person may switch
    assert 0 < turned < first_pull  # ... and does so a reaction time later
    grasped = demo.column("grasped")
    first_turn = spans["turning"][0]
    assert grasped[first_turn] == "handle"


def test_style_varies_by_seed_and_is_reproducible():
    a, b = ManipulationStyle.from_seed(1), ManipulationStyle.from_seed(2)
    assert a == ManipulationStyle.from_seed(1) and a != b
    assert 0.7 < a.speed < 1.35 and a.door_target > 1.1


def drive(robot, teacher, seed, steps=150):
    """``steps`` actions of ``teacher`` after resetting both with ``seed``."""
    obs = robot.reset(seed)
    teacher.reset(seed)
    actions = []
    for _ in range(steps):
        actions.append(action := teacher(obs))
        obs = robot.step(action)
    return actions


def same(a, b):
    return all(
        np.array_equal(x.twist, y.twist)
        and x.label == y.label
        and np.array_equal(x.operator, y.operator)
        for x, y in zip(a, b, strict=True)
    )


def test_teachers_are_command_sources_made_by_name():
    assert TASKS == ("door", "window", "household")
    for task, cls in (
        ("door", DoorTeacher),
        ("window", WindowTeacher),
        ("household", HouseholdTeacher),
    ):
        teacher = make_teacher(task, seed=3)
        assert isinstance(teacher, cls) and isinstance(teacher, CommandSource)
        assert teacher.spec == task and teacher.sequence == SEQUENCES[task]
        assert teacher.params()["seed"] == 3 and not teacher.done
    style = ManipulationStyle(speed=1.1)
    assert make_teacher("window", style=style).style == style
    with pytest.raises(ParameterError, match="seed, style"):
        make_teacher("door", distance=0.8)


def test_a_teacher_fuses_and_returns_manip_actions():
    robot, teacher = MobileManipulator("door"), make_teacher("door")
    actions = drive(robot, teacher, seed=2, steps=200)
    assert all(isinstance(a, ManipAction) for a in actions)
    assert actions[0].label == "stand-still" and np.array_equal(actions[0].twist, np.zeros(6))
    reaching = [a for a in actions if a.label == "force-following"]
    assert reaching and any(a.hand_force is not None for a in reaching)  # the hand drags
    assert all(a.operator is not None and a.gripper in (0.0, 1.0) for a in actions)


def test_reset_with_a_seed_repeats_and_without_goes_on():
    robot, teacher = MobileManipulator("door"), make_teacher("door")
    first = drive(robot, teacher, seed=4)
    assert same(first, drive(robot, teacher, seed=4))  # the same person, the same run
    other = make_teacher("door", seed=5)
    assert other.style != teacher.style
    style = teacher.style
    drive(robot, teacher, seed=None)
    assert teacher.style == style and teacher.seed == 4  # None keeps the person
    fresh_a, fresh_b = make_teacher("door", seed=4), make_teacher("door", seed=4)
    assert same(drive(robot, fresh_a, seed=None), drive(robot, fresh_b, seed=None))


def test_unknown_task_names_the_choices():
    with pytest.raises(UnknownNameError, match="door, window, household"):
        make_teacher("laundry")


def test_the_widened_speed_range_draws_slower_and_faster_people_and_nothing_else():
    from dataclasses import replace

    from repertoire.demonstration.teachers.manipulation import (
        SPEED_RANGE,
        WIDE_SPEED_RANGE,
        ManipulationStyle,
    )

    speeds = []
    for seed in range(200):
        plain = ManipulationStyle.from_seed(seed)
        wide = ManipulationStyle.from_seed(seed, speed=WIDE_SPEED_RANGE)
        assert replace(wide, speed=plain.speed) == plain  # only the speed differs
        assert SPEED_RANGE[0] <= plain.speed <= SPEED_RANGE[1]
        speeds.append(wide.speed)
    assert min(speeds) < SPEED_RANGE[0] and max(speeds) > SPEED_RANGE[1]
    assert WIDE_SPEED_RANGE[0] <= min(speeds) and max(speeds) <= WIDE_SPEED_RANGE[1]
