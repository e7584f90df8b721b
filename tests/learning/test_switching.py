"""Switching conditions learned from a recorded door demonstration, and their XML round trip."""

import numpy as np
import pytest

pytest.importorskip("mujoco")

from repertoire.demonstration.record_manip import ManipLog, Recorder, steps_for
from repertoire.demonstration.teachers import make_teacher
from repertoire.errors import DemonstrationError
from repertoire.learning.diagram import BehaviorDiagram
from repertoire.learning.switching import GOAL_HANDLE, learn_conditions, reference_fixtures
from repertoire.world.manipulator.robot import MobileManipulator


@pytest.fixture(scope="module")
def door_demo():
    robot = MobileManipulator("door")
    return (
        Recorder(robot, ManipLog())
        .record(make_teacher("door", seed=0), seed=0, steps=steps_for(robot, 240.0))
        .demonstration
    )


def _without(demo, *keys):
    return type(demo)(demo.table, {k: v for k, v in demo.meta.items() if k not in keys})


def test_fixtures_come_from_the_metadata_or_a_rebuilt_scene(door_demo):
    stored = reference_fixtures(door_demo)
    assert stored == door_demo.meta["fixtures"] and "handle" in stored
    assert reference_fixtures(_without(door_demo, "fixtures")) == stored  # an older file
    assert reference_fixtures(_without(door_demo, "fixtures", "seed")) == {}
    odd = _without(door_demo, "fixtures")
    odd.meta["task"] = "garage"
    with pytest.raises(DemonstrationError, match="re-record"):
        reference_fixtures(odd)


def test_the_grasp_offset_is_the_style_s(door_demo):
    truth = BehaviorDiagram.from_labels(door_demo.column("t"), door_demo.column("label"), "door")
    reach = learn_conditions(truth, door_demo).segments[1].conditions
    style = make_teacher("door", seed=0).style.grasp_offset
    offset = [reach[f"grasp_offset.{a}"] for a in "xyz"]
    # the fingers close within 8 mm of where the teacher meant to grasp (the style's offset)
    assert np.linalg.norm(np.subtract(offset, style)) < 0.012


def test_each_behavior_gets_its_measurable_condition(door_demo, tmp_path):
    truth = BehaviorDiagram.from_labels(door_demo.column("t"), door_demo.column("label"), "door")
    learned = learn_conditions(truth, door_demo)
    assert learned.sequence == truth.sequence
    still, reach, turn, pull, hold = learned.segments
    assert still.conditions["duration"] == pytest.approx(still.end - still.start)
    assert reach.conditions["goal"] == GOAL_HANDLE and reach.conditions["grasped"] == 1.0
    assert abs(reach.conditions["grasp_offset.x"]) < 0.03  # the style's offset, not a position
    assert 0.4 < turn.conditions["handle_angle"] < 0.6
    assert turn.conditions["param.torque"] > 2.0  # magnitude; the sign is chosen at run time
    assert 1.1 < pull.conditions["door_angle"] < 1.45
    assert pull.conditions["param.force"] < 0  # pulls back along tool z
    assert hold.conditions["duration"] > 0.5
    path = learned.to_xml(tmp_path / "door.xml")
    again = BehaviorDiagram.from_xml(path)
    assert [s.conditions for s in again.segments] == [s.conditions for s in learned.segments]


def test_an_early_boundary_gives_a_smaller_door_angle(door_demo):
    truth = BehaviorDiagram.from_labels(door_demo.column("t"), door_demo.column("label"), "door")
    pull = truth.segments[3]
    early = BehaviorDiagram(
        [
            *truth.segments[:3],
            type(pull)(pull.label, pull.start, pull.start + 2.0),
            *truth.segments[4:],
        ],
        "door",
    )
    full = learn_conditions(truth, door_demo, fixtures={}).segments[3].conditions
    short = learn_conditions(early, door_demo, fixtures={}).segments[3].conditions
    assert short["door_angle"] < full["door_angle"]
    assert short["duration"] == pytest.approx(2.0)


def test_without_task_channels_defaults_are_used(door_demo):
    table = door_demo.table.drop_columns(["door.angle", "handle.angle", "window.wiped"])
    demo = type(door_demo)(table, {k: v for k, v in door_demo.meta.items() if k != "behaviors"})
    truth = BehaviorDiagram.from_labels(demo.column("t"), demo.column("label"), "door")
    learned = learn_conditions(truth, demo, fixtures={})
    turn = learned.segments[2].conditions
    assert turn["handle_angle"] == pytest.approx(0.45)  # 90 % of the default 0.5
    assert turn["param.torque"] > 0  # estimated from |t_z|
