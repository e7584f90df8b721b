"""Executing a diagram: the door opens on seeds the demonstration never saw."""

import numpy as np
import pytest

pytest.importorskip("mujoco")

from repertoire.behaviors.guidance import guide_force
from repertoire.demonstration.record_manip import ManipLog, Recorder, steps_for
from repertoire.demonstration.teachers import make_teacher
from repertoire.errors import ParameterError, UnknownNameError
from repertoire.learning.diagram import BehaviorDiagram, DiagramSegment
from repertoire.learning.switching import GOAL_PANE, learn_conditions
from repertoire.programs.sequencer import DiagramExecutor, SkillStep, check_scene, make_skill
from repertoire.world.manipulator.robot import MobileManipulator


def _diagram(task, seed=0):
    robot = MobileManipulator(task)
    demo = (
        Recorder(robot, ManipLog())
        .record(make_teacher(task, seed=seed), seed=seed, steps=steps_for(robot, 240.0))
        .demonstration
    )
    truth = BehaviorDiagram.from_labels(demo.column("t"), demo.column("label"), task)
    return learn_conditions(truth, demo)


@pytest.fixture(scope="module")
def door_diagram():
    return _diagram("door")


@pytest.mark.parametrize("seed", [11, 14])
def test_door_opens_on_a_new_seed(door_diagram, seed):
    run = DiagramExecutor(door_diagram, MobileManipulator("door")).run(seed=seed)
    assert run.completed, run.segments
    assert run.door_angle > 1.0
    assert [s["label"] for s in run.segments] == door_diagram.sequence
    demo = run.demonstration
    assert len(demo) == run.steps and demo.meta["labels"] == door_diagram.sequence
    assert np.isfinite(demo.column("wrench.fz")).all()


def test_the_run_writes_as_a_demonstration(door_diagram, tmp_path):
    from repertoire.demonstration.dataset import Demonstration

    robot = MobileManipulator("door", seed=12)  # reset() keeps the layout of seed 12
    run = DiagramExecutor(door_diagram, robot).run()
    path = run.demonstration.write(tmp_path / "run.parquet")
    again = Demonstration.read(path)
    assert again.meta["kind"] == "manip" and again.meta["seed"] == 12
    assert again.meta["fixtures"] == MobileManipulator("door", seed=12).fixtures()
    assert run.summary()["sequence"] == door_diagram.sequence


def test_window_is_wiped_on_a_new_seed():
    diagram = _diagram("window")
    run = DiagramExecutor(diagram, MobileManipulator("window")).run(seed=12)
    assert run.completed and run.wiped > 0.8


def test_a_timeout_ends_a_segment_that_cannot_finish():
    diagram = BehaviorDiagram(
        [DiagramSegment("pulling", 0.0, 0.2, {"duration": 0.2, "door_angle": 1.2})], "door"
    )
    run = DiagramExecutor(
        diagram, MobileManipulator("door"), timeout_factor=1.0, timeout_margin=0.2
    ).run(seed=1)
    assert not run.completed and run.segments[0]["ended_by"] == "timeout"
    assert run.door_angle < 0.05  # nothing was grasped, the door stayed latched


def test_bad_diagrams_and_parameters():
    robot = MobileManipulator("door", seed=0)
    with pytest.raises(ParameterError):
        DiagramExecutor(BehaviorDiagram([], "door"), robot)
    with pytest.raises(ParameterError):
        DiagramExecutor(
            BehaviorDiagram([DiagramSegment("stand-still", 0, 1)]), robot, timeout_factor=0
        )
    with pytest.raises(UnknownNameError):
        make_skill("juggling", {}, {})


def test_a_skill_reads_the_room_from_the_observation():
    obs = MobileManipulator("door").reset(seed=3)
    skill = make_skill("force-following", {"goal": 1.0, "grasp_offset.x": 0.01}, {})
    skill.begin(obs)
    np.testing.assert_allclose(
        skill.grasp,
        np.asarray(obs.fixtures["handle"]["grasp_pos"])
        + 0.01 * np.asarray(obs.fixtures["handle"]["grasp_rot"])[:, 0],
    )
    step = skill.act(obs)
    assert isinstance(step, SkillStep) and step.gripper == 1.0 and np.linalg.norm(step.guide) > 0


def test_check_scene_names_the_missing_fixture():
    door = BehaviorDiagram([DiagramSegment("turning", 0.0, 1.0)], "door")
    wipe = BehaviorDiagram([DiagramSegment("force-following", 0.0, 1.0, {"goal": GOAL_PANE})])
    check_scene(door, "household")
    check_scene(wipe, "window")
    with pytest.raises(ParameterError, match=r"no door.*household"):
        check_scene(door, "window")
    with pytest.raises(ParameterError, match="no window"):
        check_scene(wipe, "door")
    with pytest.raises(UnknownNameError, match="door, window, household"):
        check_scene(door, "garage")


def test_guide_force_is_a_capped_spring():
    assert np.allclose(guide_force(np.zeros(3), np.zeros(3)), 0)
    far = guide_force(np.zeros(3), np.array([1.0, 0, 0]))
    assert far[0] == pytest.approx(40.0) and far[1] == 0
    near = guide_force(np.zeros(3), np.array([0.01, 0, 0]))
    assert 0 < near[0] < 10
