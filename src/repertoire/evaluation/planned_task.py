"""The planner in the loop: "the object in the right bin", asked of the behavior database.

    >>> result = run_planned(Path("runs/planned"), seed=0)
    >>> result.summary["plan"]          # ['GO_TO_TABLE(door)', 'FIND_OBJECT(rice)', ...]

The programs paper (section IV): behaviors are stored with STRIPS preconditions and effects,
so "the robot can search the behavior database and automatically plan a sequence of behaviors
that eventually fulfills the end conditions". Here the request is the goal
``(in_bin OBJECT right_bin)`` from the state ``(at door) (on_table OBJECT)``; the database is
the behavior library, which holds GO_TO_TABLE (a MOVE_TO), FIND_OBJECT (MOVE_CAMERA,
CAPTURE_IMAGE, LOCATE_OBJECT), PUT_IN_RIGHT_BIN / PUT_IN_LEFT_BIN (a PICK_AND_PLACE) with their
preconditions and effects, and SORT, PICK_AND_PLACE and STATUS_CHECK with none (they cannot
serve a plan). The plan becomes a program (one behavior node per step) that runs on the robot,
standing at the door place with the object on the work table: the first run stops at every
untrained primitive and the scripted person teaches it (``TableLesson``); then a second run,
with the object put elsewhere near the work spot, must put it into the right bin by itself.
"""

from __future__ import annotations

import json
import logging
import math
import shutil
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from repertoire.demonstration.teachers.room_person import RoomPerson
from repertoire.evaluation.table_lesson import TableLesson, library_path
from repertoire.files import write_text

log = logging.getLogger(__name__)

ROUGH = (0.04, math.radians(15.0))  # the second run's placement: within 4 cm and 15 degrees


@dataclass
class PlannedResult:
    """The plan, what teaching it took, and where the object ended on the untaught run."""

    summary: dict[str, Any]
    teaching: list[dict[str, Any]] = field(default_factory=list)
    events: list[dict[str, Any]] = field(default_factory=list)


def run_planned(
    out: Path, *, seed: int = 0, objects: Sequence[Any] | None = None, planner: str = "auto"
) -> PlannedResult:
    """Plan "the first object in the right bin", teach the plan's behaviors, run it again."""
    from repertoire.programs.database import BehaviorDatabase, Program
    from repertoire.programs.executor import ProgramRun
    from repertoire.programs.frames import plan_graph
    from repertoire.programs.planner import problem_from_facts, solve
    from repertoire.programs.strips import parse_atoms
    from repertoire.world.manipulator.robot import MobileManipulator

    robot = MobileManipulator("room", seed=seed, objects=objects)
    name = robot.objects[0].name
    out = Path(out)
    workspace = out / "workspace"
    workspace.mkdir(parents=True, exist_ok=True)
    db_path = workspace / "behaviors.xml"
    shutil.copyfile(library_path(), db_path)
    database = BehaviorDatabase.read(db_path)
    state = parse_atoms(f"(at door) (on_table {name})", what="state")
    goal = parse_atoms(f"(in_bin {name} right_bin)", what="goal")
    started = time.perf_counter()
    planned = solve(problem_from_facts(database.domain(), state, goal), planner=planner)
    steps = [(step[0], tuple(step[1:])) for step in planned.steps]  # (behavior, its objects)
    program = Program("request", plan_graph(steps), state=tuple(state))
    program.path = workspace / "request.xml"
    program.write()
    person = RoomPerson(robot, workspace / "lessons", seed)
    lesson = TableLesson(robot, person, lambda node: "bin_right")
    door = robot.fixtures()["places"]["door"]
    spot = robot.work_spot()

    def at_door(xy: np.ndarray, yaw: float) -> Any:
        def prepare(robot: Any, obs: Any) -> Any:
            robot.set_base(*door)
            robot.place_object(name, xy, yaw)
            return robot.observation()

        return prepare

    events: list[dict[str, Any]] = []
    run = ProgramRun(
        program, robot, database=database, seed=seed, snapshots=False,
        on_event=events.append, prepare=at_door(spot[:2], 0.0),
    )  # fmt: skip
    try:
        teaching = person.teach_through(
            run, lambda node, kind: lesson.demonstrate(node, kind, name), "the plan"
        )
    finally:
        program.write()
    taught_bin = robot.in_bin(name)
    rng = np.random.default_rng(np.random.SeedSequence([seed, 11]))
    r, a = ROUGH[0] * math.sqrt(rng.uniform()), rng.uniform(0, 2 * math.pi)
    xy = spot[:2] + np.array([r * math.cos(a), r * math.sin(a)])
    yaw = float(rng.uniform(-ROUGH[1], ROUGH[1]))
    events = []
    again = ProgramRun(
        program, robot, database=database, seed=seed, snapshots=False,
        on_event=events.append, prepare=at_door(xy, yaw),
    )  # fmt: skip
    second = again.start()
    located = next(
        (
            e["outputs"]["position"]
            for e in events
            if e.get("event") == "node_finished" and str(e.get("node", "")).endswith("/locate")
        ),
        None,
    )
    error = None
    if located is not None:  # LOCATE_OBJECT's estimate against where the object was put
        x, y = (float(v) for v in str(located).split(",")[:2])
        error = round(1000 * float(np.hypot(x - xy[0], y - xy[1])), 1)
    summary = {
        "goal": f"(in_bin {name} right_bin)",
        "state": f"(at door) (on_table {name})",
        "plan": [f"{step}({', '.join(args)})" for step, args in steps],
        "planner": planned.planner,
        "valid": planned.valid,
        "taught_pauses": len(teaching),
        "taught_run_bin": taught_bin,
        "untaught_run": second,
        "failure": f"{again.failed_node}: {again.failure}" if second == "failed" else "",
        "untaught_bin": robot.in_bin(name),
        "offset_mm": round(1000 * r, 1),
        "yaw_deg": round(math.degrees(yaw), 1),
        "locate_error_mm": error,
        "done": second == "succeeded" and robot.in_bin(name) == "bin_right",
        "seconds": round(time.perf_counter() - started, 1),
    }
    write_text(
        out / "planned.json", json.dumps({"summary": summary, "teaching": teaching}, indent=1)
    )
    log.info("planned %s: %s", summary["goal"], summary["plan"])
    return PlannedResult(summary, teaching, events)
