"""The programs paper's sorting task (Fig. 2, section VI): taught once, then run on new placements.

    >>> result = run_sort(Path("runs/sort"), runs=10, seed=0)
    >>> result.summary["rough"]["sorted"], result.report

The program is one SORT node from the behavior library (``programs/library/manipulation.xml``):
open the gripper, move the arm out of the camera's way, point the head camera, capture,
OBJECT_RECOGNITION of the first object; recognised, the upper PICK_AND_PLACE puts it into the
left bin, else the lower one puts it into the right bin. PICK_AND_PLACE is MOVE_ARM to above the
object, VISUAL_SERVO on the hand camera, MOVE_ARM down (replayed from where the servo left the
hand), CLOSE_GRIPPER, MOVE_ARM to above the bin, RELEASE_OBJECT.

Teaching is the paper's: the program runs with the first object on the table and stops at each
untrained primitive; the scripted person (``RoomPerson``) teaches it (camera keys, background
then object, drags to the grasp and to the bin); then the program runs with the second object,
is not recognised, and stops in the lower branch, which is taught the same way. After that no
more teaching: ``runs`` new placements of every object, each ``precise`` (within 2 mm and 1
degree of the taught pose, as the paper needed) and ``rough`` (within 5 cm and 20 degrees, which
needs the visual servo), under lighting drawn from 0.8 to 1.2 of the scene's own.
"""

from __future__ import annotations

import logging
import math
import shutil
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from repertoire.demonstration.teachers.room_person import RoomPerson
from repertoire.errors import ParameterError
from repertoire.evaluation.table_lesson import TableLesson, library_path, sort_bin

log = logging.getLogger(__name__)

#: placement noise: (position radius [m], yaw [rad]) around the taught pose
PLACEMENTS: dict[str, tuple[float, float]] = {
    "precise": (0.002, math.radians(1.0)),
    "rough": (0.05, math.radians(20.0)),
}
LIGHTING = (0.8, 1.2)  # test runs' lighting, a share of the scene's own
MAX_SECONDS = 120.0  # one program run, simulated


@dataclass
class SortTrial:
    """One test run: which object, where it was put, where it ended, what the robot decided."""

    placement: str
    run: int
    object: str
    expected: str
    bin: str | None
    recognised: bool
    inliers: int
    offset_mm: float
    yaw_deg: float
    lighting: float
    status: str
    failure: str = ""
    seconds: float = 0.0

    @property
    def sorted(self) -> bool:
        return self.bin == self.expected


@dataclass
class SortResult:
    """The summary (the experiment's JSON line), every trial, and the report."""

    summary: dict[str, Any]
    trials: list[SortTrial]
    report: Path
    teaching: list[dict[str, Any]] = field(default_factory=list)


def run_sort(
    out: Path,
    *,
    objects: Sequence[Any] | None = None,
    runs: int = 10,
    seed: int = 0,
    placements: Sequence[str] = ("precise", "rough"),
    progress: Callable[[int, int], None] | None = None,
) -> SortResult:
    """Teach the sorting program once, test it on ``runs`` placements of each object per
    placement kind, and write ``report.html`` and ``results.json`` to ``out``."""
    from repertoire.world.manipulator.robot import MobileManipulator

    for kind in placements:
        if kind not in PLACEMENTS:
            raise ParameterError(
                f"unknown placement {kind!r}; choose from {', '.join(PLACEMENTS)}",
                param="placements",
            )
    if not isinstance(runs, int) or runs < 1:
        raise ParameterError(f"runs must be at least 1, got {runs!r}", param="runs")
    robot = MobileManipulator("room", seed=seed, objects=objects)
    names = [o.name for o in robot.objects]
    if len(names) < 2:
        raise ParameterError(
            f"sorting needs two objects or more, got {len(names)}; pass --object twice",
            param="objects",
        )
    out = Path(out)
    workspace = out / "workspace"
    workspace.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()
    session = _Session(robot, workspace, seed)
    total = 2 + runs * len(names) * len(placements) + 1  # teaching, trials, the planned request
    done = 0
    for name in names[:2]:
        session.teach(name)
        done += 1
        if progress is not None:
            progress(done, total)
    rng = np.random.default_rng(np.random.SeedSequence([seed, 7]))
    trials: list[SortTrial] = []
    for kind in placements:
        radius, max_yaw = PLACEMENTS[kind]
        for run in range(runs):
            for name in names:
                trials.append(session.trial(kind, run, name, radius, max_yaw, rng))
                done += 1
                if progress is not None:
                    progress(done, total)
    from repertoire.evaluation.planned_task import run_planned
    from repertoire.evaluation.sort_report import write_sort_report

    planned = run_planned(out / "planned", seed=seed, objects=objects).summary
    summary = summarise(trials, runs, session.pauses, names, time.perf_counter() - started)
    summary["seed"] = seed
    summary["photos"] = {o.name: o.source for o in robot.objects}
    summary["planned"] = planned
    if progress is not None:
        progress(total, total)

    report = write_sort_report(out, summary, trials, session)
    return SortResult(summary, trials, report, session.teaching)


def summarise(
    trials: Sequence[SortTrial], runs: int, pauses: int, names: Sequence[str], seconds: float
) -> dict[str, Any]:
    """The experiment's JSON line: per placement kind, runs with every object sorted, objects
    sorted and recognised; the top-level figures are those of the rough placement when it ran."""
    summary: dict[str, Any] = {"runs": runs, "objects": list(names), "taught_pauses": pauses}
    for kind in dict.fromkeys(t.placement for t in trials):
        mine = [t for t in trials if t.placement == kind]
        by_run: dict[int, list[SortTrial]] = {}
        for t in mine:
            by_run.setdefault(t.run, []).append(t)
        summary[kind] = {
            "runs": len(by_run),
            "sorted": sum(all(t.sorted for t in ts) for ts in by_run.values()),
            "objects_sorted": sum(t.sorted for t in mine),
            "recognised": sum(t.recognised for t in mine),
            "trials": len(mine),
            "paused": sum(t.status == "paused" for t in mine),
        }
    headline = summary.get("rough") or summary.get("precise") or {}
    summary["sorted"] = headline.get("sorted", 0)
    summary["recognised"] = headline.get("recognised", 0)
    summary["seconds"] = round(seconds, 1)
    return summary


class _Session:
    """The program, its database and the person, kept across the teaching and test runs."""

    def __init__(self, robot: Any, workspace: Path, seed: int) -> None:
        from repertoire.programs.database import BehaviorDatabase, Program
        from repertoire.programs.graph import Graph, Node

        self.robot, self.seed = robot, seed
        db_path = workspace / "behaviors.xml"
        shutil.copyfile(library_path(), db_path)
        self.database = BehaviorDatabase.read(db_path)
        self.program = Program("sort", Graph("sort", {"sort": Node("sort", behavior="SORT")}))
        self.program.path = workspace / "sort.xml"
        self.program.write()
        self.person = RoomPerson(robot, workspace / "lessons", seed)
        self.lesson = TableLesson(robot, self.person, sort_bin)
        self.pauses = 0
        self.teaching: list[dict[str, Any]] = []
        self.steps: dict[str, list[tuple[str, np.ndarray]]] = {}  # kind -> (node, head image)
        self.matches: dict[str, tuple[str, np.ndarray]] = {}  # kind -> (object, match picture)

    def _run(self, prepare: Callable[[Any, Any], Any], on_event: Callable[..., None]) -> Any:
        from repertoire.programs.executor import ProgramRun

        return ProgramRun(
            self.program,
            self.robot,
            database=self.database,
            seed=self.seed,
            max_seconds=MAX_SECONDS,
            snapshots=False,
            on_event=on_event,
            prepare=prepare,
        )

    def teach(self, name: str) -> None:
        """Run the program with ``name`` at the work spot, teaching every request on the way."""
        spot = self.robot.work_spot()

        def prepare(robot: Any, obs: Any) -> Any:
            robot.place_object(name, spot[:2], 0.0)
            return robot.observation()

        run = self._run(prepare, lambda event: None)
        try:
            answered = self.person.teach_through(
                run,
                lambda node, kind: self.lesson.demonstrate(node, kind, name),
                f"the sort with {name}",
            )
        finally:
            self.program.write()
        self.pauses += len(answered)
        self.teaching += [{"object": name, **step} for step in answered]
        log.info("taught the sort with %s: %s", name, self.robot.in_bin(name))

    def trial(
        self, kind: str, run_index: int, name: str, radius: float, max_yaw: float, rng: Any
    ) -> SortTrial:
        """One untaught run with ``name`` put near the taught pose."""
        spot = self.robot.work_spot()
        r, a = radius * math.sqrt(rng.uniform()), rng.uniform(0, 2 * math.pi)
        offset = np.array([r * math.cos(a), r * math.sin(a)])
        yaw = float(rng.uniform(-max_yaw, max_yaw))
        light = float(rng.uniform(*LIGHTING))

        def prepare(robot: Any, obs: Any) -> Any:
            robot.set_lighting(light)
            robot.place_object(name, spot[:2] + offset, yaw)
            return robot.observation()

        events: list[dict[str, Any]] = []
        watched = kind not in self.steps and name == self.robot.objects[0].name
        run = self._run(prepare, _Watcher(self, kind, events) if watched else events.append)
        started = time.perf_counter()
        status = run.start()
        found = _output(events, "sort/recognise", "found")
        inliers = _output(events, "sort/recognise", "inliers")
        expected = "bin_left" if name == self.robot.objects[0].name else "bin_right"
        return SortTrial(
            placement=kind,
            run=run_index,
            object=name,
            expected=expected,
            bin=self.robot.in_bin(name),
            recognised=(str(found).lower() == "true") == (expected == "bin_left"),
            inliers=int(float(inliers)) if inliers is not None else 0,
            offset_mm=round(1000 * float(np.hypot(*offset)), 1),
            yaw_deg=round(math.degrees(yaw), 1),
            lighting=round(light, 3),
            status=status,
            failure=run.failure if status == "failed" else "",
            seconds=round(time.perf_counter() - started, 2),
        )


class _Watcher:
    """Keeps a test run's events, and a head picture after each step for the report; after
    the capture, the SIFT match the recognition made, drawn."""

    STEPS = ("capture", "approach", "servo", "descend", "grasp", "carry", "release")

    def __init__(self, session: _Session, kind: str, events: list[dict[str, Any]]) -> None:
        self.session, self.kind, self.events = session, kind, events
        session.steps[kind] = []

    def __call__(self, event: dict[str, Any]) -> None:
        self.events.append(event)
        node = str(event.get("node", ""))
        if event.get("event") != "node_finished" or node.rsplit("/", 1)[-1] not in self.STEPS:
            return
        from repertoire.world.manipulator.room import HEAD_IMAGE

        robot = self.session.robot
        image = robot.render("head", *HEAD_IMAGE)
        self.session.steps[self.kind].append((node, image[::2, ::2].copy()))
        if node == "sort/capture":
            self.session.matches[self.kind] = self._match(image)

    def _match(self, image: np.ndarray) -> tuple[str, np.ndarray]:
        from repertoire.evaluation.vision_figures import draw_match
        from repertoire.programs.instances import find_primitive
        from repertoire.vision.features import match
        from repertoire.vision.model_file import load_model

        session = self.session
        instance = find_primitive(session.program, session.database, "sort/recognise")
        assert instance.training is not None
        model = load_model(session.program.workspace / instance.training.source)
        found = match(model, image)
        assert model.crop is not None and model.bbox is not None
        picture = draw_match(model.crop, model.bbox, image, found.homography, found.found)
        return session.robot.objects[0].name, picture


def _output(events: Sequence[dict[str, Any]], node: str, port: str) -> str | None:
    for event in events:
        if event.get("event") == "node_finished" and event.get("node") == node:
            value = event.get("outputs", {}).get(port)
            return None if value is None else str(value)
    return None
