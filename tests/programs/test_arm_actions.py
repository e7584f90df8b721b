"""Arm primitives on the mobile manipulator: MOVE_ARM replays the motion it was shown, and two
instances of one pick-and-place behavior keep their own motions (the paper's Fig. 2)."""

from pathlib import Path

import numpy as np
import pytest

from repertoire.demonstration.record_manip import ManipLog
from repertoire.demonstration.recorder import Recorder
from repertoire.programs.actions import TrainingError
from repertoire.programs.arm_actions import MoveArm
from repertoire.programs.database import Behavior, BehaviorDatabase, Program
from repertoire.programs.executor import ProgramRun
from repertoire.programs.graph import Edge, Graph, Node
from repertoire.programs.strips import Signature
from repertoire.world.manipulator import MobileManipulator
from repertoire.world.manipulator.observation import ManipAction


class Guide:
    """A person moving the tool at a constant velocity for a while, then letting go."""

    spec = "guide"

    def __init__(self, velocity):
        self.twist = np.array([*velocity, 0.0, 0.0, 0.0])

    def reset(self, seed=None):
        self.k = 0

    def __call__(self, obs):
        self.k += 1
        return ManipAction(twist=self.twist if self.k < 60 else np.zeros(6))


@pytest.fixture(scope="module")
def motions(tmp_path_factory):
    folder = tmp_path_factory.mktemp("motions")
    robot = MobileManipulator("table")
    out = {}
    for name, velocity in (("left", (0.0, 0.12, 0.04)), ("right", (0.0, -0.12, 0.04))):
        run = Recorder(robot, ManipLog()).record(Guide(velocity), steps=80, seed=0)
        out[name] = run.demonstration.write(folder / f"{name}.parquet")
    return out


def end_of(path: Path) -> np.ndarray:
    from repertoire.demonstration.dataset import Demonstration

    demo = Demonstration.read(path)
    return np.array([demo.column(c)[-1] for c in ("ee.x", "ee.y", "ee.z")])


def test_move_arm_learns_waypoints_from_a_manipulator_recording(motions):
    values = MoveArm().train(motions["left"])
    rows = values["waypoints"].split(";")
    assert 2 <= len(rows) <= MoveArm.limit
    assert np.allclose(
        [float(v) for v in rows[-1].split(",")[:3]], end_of(motions["left"]), atol=1e-4
    )


def test_move_arm_refuses_a_drive_of_the_mobile_robot(drives):
    with pytest.raises(TrainingError, match="not a recording of the manipulator"):
        MoveArm().train(drives["near"])


def test_two_pick_and_place_instances_keep_their_own_motions(tmp_path, motions):
    place = Graph(
        "open",
        {
            "open": Node("open", primitive="OPEN_GRIPPER"),
            "arm": Node("arm", primitive="MOVE_ARM"),
            "close": Node("close", primitive="CLOSE_GRIPPER"),
        },
        [Edge("open", "arm"), Edge("arm", "close")],
    )
    db = BehaviorDatabase()
    db.add(Behavior(Signature("PICK_AND_PLACE"), place))
    body = Graph(
        "left",
        {
            "left": Node("left", behavior="PICK_AND_PLACE"),
            "right": Node("right", behavior="PICK_AND_PLACE"),
        },
        [Edge("left", "right")],
    )
    prog = Program("sort", body)
    prog.write(tmp_path / "sort.xml")
    ends = {}

    def record(event):
        if event["event"] == "node_finished" and event["node"].endswith("/arm"):
            ends[event["node"]] = np.array(
                [float(v) for v in event["outputs"]["pose"].split(",")[:3]]
            )

    run = ProgramRun(
        prog, MobileManipulator("table"), database=db, seed=0, snapshots=False, on_event=record
    )
    assert run.start() == "paused" and run.request.node == "left/arm"
    assert run.request.kind == "drag-arm"
    run.train("left/arm", motions["left"])
    assert run.resume() == "paused" and run.request.node == "right/arm"
    run.train("right/arm", motions["right"])
    assert run.resume() == "succeeded"
    assert np.linalg.norm(ends["left/arm"] - end_of(motions["left"])) < 0.01
    assert np.linalg.norm(ends["right/arm"] - end_of(motions["right"])) < 0.01
    assert np.linalg.norm(ends["left/arm"] - ends["right/arm"]) > 0.2
