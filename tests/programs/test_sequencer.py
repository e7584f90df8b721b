"""Executing a diagram: the door opens on seeds the demonstration never saw."""

import numpy as np
import pytest

pytest.importorskip("mujoco")

from repertoire.programs.sequencer import DiagramExecutor, guide_force, make_skill
from repertoire.demonstration.demonstrators import make_demonstrator
from repertoire.demonstration.record_manip import ManipRecorder
from repertoire.errors import ParameterError, UnknownNameError
from repertoire.learning.diagram import BehaviorDiagram, DiagramSegment
from repertoire.learning.switching import learn_conditions
from repertoire.world.manipulator.robot import MobileManipulator


def _diagram(task, seed=0):
    robot = MobileManipulator(task, seed=seed)
    demo = ManipRecorder(robot).record(make_demonstrator(task, seed), seed=seed).demonstration
    truth = BehaviorDiagram.from_labels(demo.column("t"), demo.column("label"), task)
    return learn_conditions(truth, demo)


@pytest.fixture(scope="module")
def door_diagram():
    return _diagram("door")


@pytest.mark.parametrize("seed", [11, 14])
def test_door_opens_on_a_new_seed(door_diagram, seed):
    run = DiagramExecutor(door_diagram, MobileManipulator("door", seed=seed)).run()
    assert run.completed, run.segments
    assert run.door_angle > 1.0
    assert [s["label"] for s in run.segments] == door_diagram.sequence
    demo = run.demonstration
    assert len(demo) == run.steps and demo.meta["labels"] == door_diagram.sequence
    assert np.isfinite(demo.column("wrench.fz")).all()


def test_the_run_writes_as_a_demonstration(door_diagram, tmp_path):
    from repertoire.demonstration.dataset import Demonstration

    run = DiagramExecutor(door_diagram, MobileManipulator("door", seed=12)).run()
    path = run.demonstration.write(tmp_path / "run.parquet")
    again = Demonstration.read(path)
    assert again.meta["kind"] == "manip" and again.meta["seed"] == 12
    assert run.summary()["sequence"] == door_diagram.sequence


def test_window_is_wiped_on_a_new_seed():
    diagram = _diagram("window")
    run = DiagramExecutor(diagram, MobileManipulator("window", seed=12)).run()
    assert run.completed and run.wiped > 0.8


def test_a_timeout_ends_a_segment_that_cannot_finish():
    diagram = BehaviorDiagram([DiagramSegment("pulling", 0.0, 0.2, {
        "duration": 0.2, "door_angle": 1.2})], "door")
    run = DiagramExecutor(diagram, MobileManipulator("door", seed=1), timeout_factor=1.0,
                          timeout_margin=0.2).run()
    assert not run.completed and run.segments[0]["ended_by"] == "timeout"
    assert run.door_angle < 0.05  # nothing was grasped, the door stayed latched


def test_bad_diagrams_and_parameters():
    robot = MobileManipulator("door", seed=0)
    with pytest.raises(ParameterError):
        DiagramExecutor(BehaviorDiagram([], "door"), robot)
    with pytest.raises(ParameterError):
        DiagramExecutor(BehaviorDiagram([DiagramSegment("stand-still", 0, 1)]), robot,
                        timeout_factor=0)
    with pytest.raises(UnknownNameError):
        make_skill("juggling", {}, robot, {})


def test_guide_force_is_a_capped_spring():
    assert np.allclose(guide_force(np.zeros(3), np.zeros(3)), 0)
    far = guide_force(np.zeros(3), np.array([1.0, 0, 0]))
    assert far[0] == pytest.approx(40.0) and far[1] == 0
    near = guide_force(np.zeros(3), np.array([0.01, 0, 0]))
    assert 0 < near[0] < 10
