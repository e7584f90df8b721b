"""Scripted door, window and household demonstrations on the MuJoCo manipulator."""

from pathlib import Path

import numpy as np
import pytest

from repertoire.behaviors.constraints import SEQUENCES
from repertoire.demonstration.demonstrators import Style, make_demonstrator
from repertoire.demonstration.record_manip import (
    MANIP_COLUMNS,
    ManipRecorder,
    label_sequence,
    label_spans,
)
from repertoire.errors import UnknownNameError

pytest.importorskip("mujoco")
from repertoire.world.manipulator.robot import MobileManipulator

DOCS = Path(__file__).resolve().parents[2] / "docs" / "demonstration-format.md"
WRENCH = [f"wrench.{a}" for a in ("fx", "fy", "fz", "tx", "ty", "tz")]


def record(task, seed, max_seconds=200.0):
    robot = MobileManipulator(task, seed=seed)
    return ManipRecorder(robot, max_seconds=max_seconds).record(
        make_demonstrator(task, seed), seed=seed)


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


@pytest.mark.parametrize("task,seed", [("door", 11), ("door", 29), ("door", 46),
                                       ("window", 13), ("window", 38)])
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
    assert demo.columns == list(MANIP_COLUMNS)
    text = DOCS.read_text()
    missing = [name for name in MANIP_COLUMNS if f"`{name}`" not in text]
    assert not missing, f"undocumented columns: {missing}"
    meta = demo.meta
    for key in ("format", "kind", "rate", "physics_rate", "robot", "task", "seed",
                "demonstrator", "labels", "software", "sensors", "behaviors"):
        assert key in meta, key
    assert meta["rate"] == 50.0 and meta["physics_rate"] == 500.0 and meta["kind"] == "manip"
    assert meta["labels"] == list(SEQUENCES["door"])
    t = demo.column("t")
    assert np.allclose(np.diff(t), 0.02)


def test_written_file_reads_back(door, tmp_path):
    from repertoire.demonstration.dataset import Demonstration

    path = door.demonstration.write(tmp_path / "door.parquet")
    back = Demonstration.read(path)
    assert back.columns == list(MANIP_COLUMNS)
    assert list(back.column("label")) == list(door.demonstration.column("label"))
    grasped = back.column("grasped")
    assert grasped[0] is None and "handle" in set(grasped[grasped != None])


def test_labels_switch_late_after_the_physical_change(door):
    demo = door.demonstration
    spans = {label: (a, b) for label, a, b in label_spans(demo.column("label"))
             if label in ("turning", "pulling")}
    handle = demo.column("handle.angle")
    first_pull = spans["pulling"][0]
    turned = int(np.argmax(handle >= 0.5))  # the lever is down: the person may switch
    assert 0 < turned < first_pull  # ... and does so a reaction time later
    grasped = demo.column("grasped")
    first_turn = spans["turning"][0]
    assert grasped[first_turn] == "handle"


def test_style_varies_by_seed_and_is_reproducible():
    a, b = Style.from_seed(1), Style.from_seed(2)
    assert a == Style.from_seed(1) and a != b
    assert 0.7 < a.speed < 1.35 and a.door_target > 1.1


def test_unknown_task_names_the_choices():
    with pytest.raises(UnknownNameError, match="door, window, household"):
        make_demonstrator("laundry")
