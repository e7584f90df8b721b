"""The executor: pause for training, resume, separate training per instance, recovery, branches,
planning for unmet preconditions, trained behaviors stored under a new name, saved runs."""

import json
from pathlib import Path

import numpy as np
import pytest

import repertoire as rp
from repertoire.programs.checkpoint import restore_run, save_run
from repertoire.programs.database import Behavior, BehaviorDatabase, Program
from repertoire.programs.executor import ProgramRun
from repertoire.programs.graph import Edge, Graph, GraphError, Input, InterfacePort, Node
from repertoire.programs.instances import RunError
from repertoire.programs.strips import Signature
from repertoire.world.mobile import DiffDriveRobot

WORLD = "two-corridors"
EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "programs"


def robot():
    return DiffDriveRobot(rp.load_world(WORLD))


def program(tmp_path: Path, body: Graph, name: str = "p") -> Program:
    prog = Program(name, body)
    prog.write(tmp_path / f"{name}.xml")
    return prog


def final_place(drive: Path) -> np.ndarray:
    return rp.Demonstration.read(drive).poses()[-1, :2]


def visit_db() -> BehaviorDatabase:
    """A behavior VISIT: a MOVE_TO taught by driving, then a short wait."""
    body = Graph(
        "go",
        {
            "go": Node("go", primitive="MOVE_TO"),
            "rest": Node(
                "rest", primitive="WAIT", inputs={"seconds": Input("seconds", value="0.3")}
            ),
        },
        [Edge("go", "rest")],
        outputs=[InterfacePort("reached", "Place", source="go.reached")],
    )
    db = BehaviorDatabase()
    db.add(Behavior(Signature("VISIT"), body))
    return db


def test_an_untrained_primitive_pauses_is_trained_and_the_run_completes(tmp_path, drives):
    prog = program(tmp_path, Graph("a", {"a": Node("a", primitive="MOVE_TO")}))
    events = []
    run = ProgramRun(prog, robot(), seed=1, on_event=events.append, snapshots=False)
    assert run.start() == "paused"
    assert run.request.node == "a" and run.request.kind == "drive"
    assert events[-2]["event"] == "training_requested"
    run.train("a", drives["near"])
    assert run.resume() == "succeeded"
    assert np.hypot(*(run.obs.pose[:2] - final_place(drives["near"]))) < 0.4
    assert (tmp_path / prog.training["a"].source).is_file()


def test_two_instances_of_one_behavior_keep_separate_training(tmp_path, drives):
    db = visit_db()
    body = Graph(
        "first",
        {"first": Node("first", behavior="VISIT"), "second": Node("second", behavior="VISIT")},
        [Edge("first", "second")],
    )
    prog = program(tmp_path, body)
    ends = {}
    run = ProgramRun(
        prog,
        robot(),
        database=db,
        seed=1,
        snapshots=False,
        on_event=lambda e: (
            e["event"] == "node_finished"
            and e["node"].endswith("go")
            and ends.setdefault(e["node"], e["outputs"]["reached"])
        ),
    )
    assert run.start() == "paused" and run.request.node == "first/go"
    run.train("first/go", drives["near"])
    assert run.resume() == "paused" and run.request.node == "second/go"
    run.train("second/go", drives["far"])
    assert run.resume() == "succeeded"
    assert prog.training["first/go"].sha256 != prog.training["second/go"].sha256
    reached = {k: np.array([float(v) for v in p.split(",")[:2]]) for k, p in ends.items()}
    assert np.hypot(*(reached["first/go"] - final_place(drives["near"]))) < 0.4
    assert np.hypot(*(reached["second/go"] - final_place(drives["far"]))) < 0.4
    assert np.hypot(*(reached["first/go"] - reached["second/go"])) > 3.0
    assert not db.get("VISIT").training  # the behavior itself stays untrained


def test_a_trained_behavior_stored_under_a_new_name_runs_without_a_request(tmp_path, drives):
    db = visit_db()
    prog = program(tmp_path, Graph("v", {"v": Node("v", behavior="VISIT")}))
    run = ProgramRun(prog, robot(), database=db, seed=1, snapshots=False)
    run.start()
    run.train("v/go", drives["far"])
    run.resume()
    rp.store_behavior(prog, db, "VISIT.FAR", node="v")
    reuse = program(tmp_path, Graph("x", {"x": Node("x", behavior="VISIT.FAR")}), name="reuse")
    events = []
    again = ProgramRun(reuse, robot(), database=db, seed=4, snapshots=False, on_event=events.append)
    assert again.start() == "succeeded"
    assert not any(e["event"] == "training_requested" for e in events)
    assert np.hypot(*(again.obs.pose[:2] - final_place(drives["far"]))) < 0.4


def test_a_branch_takes_the_edge_of_its_condition(tmp_path):
    body = Graph(
        "at",
        {
            "at": Node("at", primitive="AT_PLACE", inputs={"place": Input("place", value="2,5,0")}),
            "if": Node("if", control="branch", inputs={"condition": Input("condition", "at.at")}),
            "yes": Node("yes", primitive="WAIT", inputs={"seconds": Input("seconds", value="0.2")}),
            "no": Node("no", primitive="WAIT", inputs={"seconds": Input("seconds", value="0.2")}),
        },
        [Edge("at", "if"), Edge("if", "yes", "true"), Edge("if", "no", "false")],
    )
    events = []
    run = ProgramRun(
        program(tmp_path, body), robot(), seed=0, snapshots=False, on_event=events.append
    )
    assert run.start() == "succeeded"
    finished = [e["node"] for e in events if e["event"] == "node_finished"]
    assert finished == ["at", "if", "yes"]


def test_a_failure_is_retried_then_recovered_by_its_failure_edge(tmp_path):
    # MOVE_TO into the wall of the west hall cannot succeed within its timeout
    body = Graph(
        "go",
        {
            "go": Node(
                "go",
                primitive="MOVE_TO",
                inputs={"place": Input("place", value="-5,5,0")},
                retries=1,
            ),
            "rescue": Node(
                "rescue", primitive="WAIT", inputs={"seconds": Input("seconds", value="0.1")}
            ),
        },
        [Edge("go", "rescue", "failure")],
    )
    events = []
    run = ProgramRun(
        program(tmp_path, body),
        robot(),
        seed=0,
        snapshots=False,
        on_event=events.append,
        max_seconds=400,
    )
    assert run.start() == "succeeded"
    kinds = [e["event"] for e in events]
    assert "retry" in kinds and "recovery" in kinds


def test_a_failure_without_recovery_stops_naming_the_node(tmp_path):
    body = Graph(
        "go",
        {"go": Node("go", primitive="MOVE_TO", inputs={"place": Input("place", value="-5,5,0")})},
    )
    run = ProgramRun(program(tmp_path, body), robot(), seed=0, snapshots=False)
    assert run.start() == "failed"
    assert run.failed_node == "go" and "did not finish" in run.failure


def test_snapshots_have_the_py_trees_js_shape(tmp_path, drives):
    db = visit_db()
    prog = program(tmp_path, Graph("v", {"v": Node("v", behavior="VISIT")}))
    snaps = []
    run = ProgramRun(
        prog,
        robot(),
        database=db,
        seed=1,
        on_event=lambda e: e["event"] == "snapshot" and snaps.append(e),
    )
    run.start()
    snap = snaps[-1]
    assert {"timestamp", "visited_path", "behaviours"} <= set(snap)
    node = snap["behaviours"]["v/go"]
    assert {"id", "status", "name", "children", "data"} <= set(node)
    assert node["status"] == "NEEDS_DEMONSTRATION"
    assert snap["behaviours"]["v"]["children"] == ["v/go", "v/rest"]


def test_a_saved_run_resumes_in_a_new_robot_at_the_same_state(tmp_path, drives):
    body = Graph(
        "a",
        {"a": Node("a", primitive="MOVE_TO"), "b": Node("b", primitive="MOVE_TO")},
        [Edge("a", "b")],
    )
    prog = program(tmp_path, body)
    run = ProgramRun(prog, robot(), seed=1, snapshots=False)
    run.start()
    run.train("a", drives["near"])
    assert run.resume() == "paused"
    saved = json.loads(json.dumps(save_run(run)))
    again = restore_run(saved, Program.read(prog.write()), robot(), snapshots=False)
    assert np.array_equal(again.obs.pose, run.obs.pose)
    assert again.request.node == "b"
    again.train("b", drives["far"])
    assert again.resume() == "succeeded"


def test_an_edited_program_does_not_resume_a_stale_run(tmp_path, drives):
    prog = program(tmp_path, Graph("a", {"a": Node("a", primitive="MOVE_TO")}))
    run = ProgramRun(prog, robot(), seed=1, snapshots=False)
    run.start()
    saved = save_run(run)
    prog.body.nodes["a"].retries = 2
    with pytest.raises(RunError, match="was edited"):
        restore_run(saved, prog, robot())


def test_a_program_for_the_arm_is_refused_on_the_mobile_robot(tmp_path):
    prog = program(tmp_path, Graph("a", {"a": Node("a", primitive="MOVE_ARM")}))
    with pytest.raises(RunError, match="needs the manipulator robot"):
        ProgramRun(prog, robot())


def test_an_invalid_program_is_refused_before_the_robot_moves(tmp_path):
    prog = program(tmp_path, Graph("a", {"a": Node("a", primitive="MOVE_TOO")}))
    with pytest.raises(GraphError, match="did you mean MOVE_TO"):
        ProgramRun(prog, robot())
