"""The programs paper's status check (section VI): taught once, then asked about new scenes.

    >>> result = run_status_check(Path("runs/status"), runs=10, seed=0, fixture="door")
    >>> result.summary["correct"], result.report

The program is one STATUS_CHECK node from the behavior library (``programs/library/
manipulation.xml``): MOVE_TO the place the fixture is seen from, MOVE_CAMERA to look at it,
CAPTURE_IMAGE, two IMAGE_SIMILARITY against the two views the person showed ("open" and
"closed"), MOST_SIMILAR picks the label of the more similar one. The paper: "checking if a
certain button is pressed, or if a door is open or closed".

Teaching is the paper's: the program runs from the start place and stops at each untrained
primitive; the scripted person (``RoomPerson``) drives the base to the door place (MOVE_TO
learns the place and a roadmap from that drive), presses the arrow keys until the head looks
at the wall between the door's middle and the status lamp (MOVE_CAMERA), then opens the door
(or lights the lamp) and lets the robot take the "open" view, and closes it (switches it off)
for the "closed" view. After that no more teaching: ``runs`` runs, each from a start drawn near
the start place, under lighting drawn from 0.8 to 1.2 of the scene's own, with the door open
by an angle drawn from 0.6 to 1.4 rad or closed (the lamp lit or not): half the runs open,
in shuffled order.

What the person shows is chosen on seed 0 (other seeds are held out): the "open" view is the
door *ajar* (``TAUGHT_OPEN``, near the small end of the test angles), since from the door place
a door opened 0.6 rad shows only a thin gap and a wide open door is still more like an ajar
one than a closed one; the head looks 90 % of the way from the door's middle to the lamp, so
the view holds the door's free edge (where an opening shows) and the lamp.

For the button fixture the label "open" stands for the lamp lit, "closed" for it off (the
behavior's own labels; the trials' ``state`` column says which).
"""

from __future__ import annotations

import logging
import math
import shutil
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from repertoire.demonstration.teachers.room_person import RoomPerson, TeachingError
from repertoire.errors import ParameterError
from repertoire.evaluation.table_lesson import library_path

log = logging.getLogger(__name__)

FIXTURES = ("door", "button")
PROGRAM_NODE = "check"
LIGHTING = (0.8, 1.2)  # test runs' lighting, a share of the scene's own
OPEN_ANGLES = (0.6, 1.4)  # [rad] a test run's open door
TAUGHT_OPEN = 0.7  # [rad] the door as the person shows it open: ajar
LOOK_HEIGHT = 1.1  # [m] the head looks at the wall this high
LOOK_TOWARD_LAMP = 0.9  # share of the way from the door's middle to the lamp
START_RADIUS = 0.5  # [m] a test start lies this close to the start place
START_YAW = 0.5  # [rad] and turned at most this much from its heading
TABLE_CLEARANCE = 0.45  # [m] a start's base centre keeps this far from the work table top
WALL_CLEARANCE = 0.45  # [m] and from the walls
MAX_SECONDS = 120.0  # one program run, simulated
FIGURE_SCALE = 2  # figures keep every second pixel of the 960 x 720 head images


@dataclass
class StatusTrial:
    """One test run: the scene it saw, what the program decided, and where the base stopped."""

    run: int
    state: str  # the scene as set: "open 0.83 rad", "closed", "lit", "off"
    truth: str  # the behavior's label for it: "open" or "closed"
    decided: str | None  # MOST_SIMILAR's label, None when the run did not get there
    correct: bool
    door_angle: float | None  # [rad], 0 closed; None for the button
    lighting: float
    start_x: float
    start_y: float
    start_yaw: float
    stop_offset_m: float | None  # where MOVE_TO stopped, from the taught place
    stop_heading_deg: float | None  # its heading there, against the taught one
    margin: float | None  # similarity to the "open" view minus to the "closed" view
    status: str
    failure: str = ""
    seconds: float = 0.0


@dataclass
class StatusResult:
    """The summary (the experiment's JSON line), every trial, and the report."""

    summary: dict[str, Any]
    trials: list[StatusTrial]
    report: Path
    teaching: list[dict[str, Any]] = field(default_factory=list)


class _Tracked:
    """The robot as the program sees it, keeping the base's path while a run steps it."""

    kind = "manipulator"

    def __init__(self, robot: Any) -> None:
        self._robot = robot
        self.path: list[np.ndarray] = []

    def __getattr__(self, name: str) -> Any:
        return getattr(self._robot, name)

    def reset(self, seed: int | None = None) -> Any:
        obs = self._robot.reset(seed=seed)
        self.path = []
        return obs

    def step(self, action: Any) -> Any:
        obs = self._robot.step(action)
        self.path.append(np.asarray(obs.base[:2], dtype=float).copy())
        return obs


class StatusLesson:
    """What the person shows at each of the status check's training requests."""

    def __init__(self, robot: Any, person: RoomPerson, fixture: str) -> None:
        self.robot, self.person, self.fixture = robot, person, fixture

    def look_point(self) -> np.ndarray:
        """Where the head should look: between the door's middle and the lamp, on the wall."""
        lamp = np.asarray(self.robot.fixtures()["button"]["pos"], dtype=float)
        door = self.robot.scene.layout.door
        middle = np.array([door.x, door.y])
        xy = middle + LOOK_TOWARD_LAMP * (lamp[:2] - middle)
        return np.array([xy[0], xy[1], LOOK_HEIGHT])

    def set_state(self, robot: Any, open_: bool, angle: float = TAUGHT_OPEN) -> None:
        """Open the door by ``angle`` (light the lamp), or close it (switch it off)."""
        if self.fixture == "door":
            robot.set_door(angle if open_ else 0.0)
        else:
            robot.set_button(open_)

    def demonstrate(self, node: str, kind: str) -> Path:
        """The demonstration file for the node at path ``node``."""
        leaf = node.rsplit("/", 1)[-1]
        if leaf == "go":
            place = self.robot.fixtures()["places"]["door"]
            return self.person.drive_to(place, node=node)
        if leaf == "look":
            return self.person.point_camera_at([float(v) for v in self.look_point()], node=node)
        if leaf in ("first", "second"):
            open_ = leaf == "first"  # the behavior's label_a is "open"
            return self.person.show_view(lambda r: self.set_state(r, open_), node=node)
        raise TeachingError(f"the status lesson has nothing to show for node {node} ({kind})")


def run_status_check(
    out: Path,
    *,
    runs: int = 10,
    seed: int = 0,
    fixture: str = "door",
    progress: Callable[[int, int], None] | None = None,
) -> StatusResult:
    """Teach the status check once, test it on ``runs`` new scenes and starts, and write
    ``report.html`` and ``results.json`` to ``out``."""
    from repertoire.world.manipulator.robot import MobileManipulator

    if fixture not in FIXTURES:
        raise ParameterError(
            f"unknown fixture {fixture!r}; choose from {', '.join(FIXTURES)}", param="fixture"
        )
    if isinstance(runs, bool) or not isinstance(runs, int) or runs < 1:
        raise ParameterError(f"runs must be at least 1, got {runs!r}", param="runs")
    if isinstance(seed, bool) or not isinstance(seed, int):
        raise ParameterError(f"seed must be an integer, got {seed!r}", param="seed")
    robot = MobileManipulator("room", seed=seed)
    out = Path(out)
    workspace = out / "workspace"
    workspace.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()
    session = _Session(robot, workspace, seed, fixture)
    session.teach()
    if progress is not None:
        progress(1, runs + 1)
    rng = np.random.default_rng(np.random.SeedSequence([seed, 11]))
    opens = rng.permutation([i < (runs + 1) // 2 for i in range(runs)])  # half open, shuffled
    trials: list[StatusTrial] = []
    for run in range(runs):
        trials.append(session.trial(run, bool(opens[run]), rng))
        if progress is not None:
            progress(run + 2, runs + 1)
    summary = summarise(trials, session.pauses, fixture, seed, time.perf_counter() - started)
    report = write_status_report(out, summary, trials, session)
    return StatusResult(summary, trials, report, session.teaching)


def summarise(
    trials: Sequence[StatusTrial], pauses: int, fixture: str, seed: int, seconds: float
) -> dict[str, Any]:
    """The experiment's JSON line: runs decided correctly, overall and per true state, and
    how far MOVE_TO stopped from the taught place."""
    summary: dict[str, Any] = {
        "runs": len(trials),
        "correct": sum(t.correct for t in trials),
        "taught_pauses": pauses,
        "fixture": fixture,
        "seed": seed,
    }
    for truth in ("open", "closed"):
        mine = [t for t in trials if t.truth == truth]
        summary[truth] = {"runs": len(mine), "correct": sum(t.correct for t in mine)}
    summary["failed"] = sum(t.status != "succeeded" for t in trials)
    offsets = [t.stop_offset_m for t in trials if t.stop_offset_m is not None]
    headings = [abs(t.stop_heading_deg) for t in trials if t.stop_heading_deg is not None]
    summary["stop_offset_m"] = _spread(offsets, 3)
    summary["stop_heading_deg"] = _spread(headings, 1)
    summary["seconds_per_run"] = round(float(np.mean([t.seconds for t in trials])), 2)
    summary["seconds"] = round(seconds, 1)
    return summary


def _spread(values: Sequence[float], digits: int) -> dict[str, float | None]:
    if not values:
        return {"mean": None, "max": None}
    return {"mean": round(float(np.mean(values)), digits), "max": round(max(values), digits)}


class _Session:
    """The program, its database and the person, kept across the teaching and test runs."""

    def __init__(self, robot: Any, workspace: Path, seed: int, fixture: str) -> None:
        from repertoire.programs.database import BehaviorDatabase, Program
        from repertoire.programs.graph import Graph, Node

        self.robot, self.seed, self.fixture = robot, seed, fixture
        self.tracked = _Tracked(robot)
        db_path = workspace / "behaviors.xml"
        shutil.copyfile(library_path(), db_path)
        self.database = BehaviorDatabase.read(db_path)
        node = Node(PROGRAM_NODE, behavior="STATUS_CHECK")
        self.program = Program("status", Graph(PROGRAM_NODE, {PROGRAM_NODE: node}))
        self.program.path = workspace / "status.xml"
        self.program.write()
        self.person = RoomPerson(robot, workspace / "lessons", seed)
        self.lesson = StatusLesson(robot, self.person, fixture)
        self.pauses = 0
        self.teaching: list[dict[str, Any]] = []
        self.paths: list[np.ndarray] = []  # the base's path in every test run
        self.views: dict[str, np.ndarray] = {}  # one test picture per true state
        fixtures = robot.fixtures()
        self.start = np.asarray(fixtures["places"]["table"], dtype=float)
        self.room = fixtures["room"]

    def _run(self, prepare: Callable[[Any, Any], Any] | None, events: list[dict[str, Any]]) -> Any:
        from repertoire.programs.executor import ProgramRun

        return ProgramRun(
            self.program,
            self.tracked,
            database=self.database,
            seed=self.seed,
            max_seconds=MAX_SECONDS,
            snapshots=False,
            on_event=events.append,
            prepare=prepare,
        )

    def teach(self) -> None:
        """Run the program from the start place, teaching every request on the way."""
        run = self._run(None, [])
        try:
            answered = self.person.teach_through(run, self.lesson.demonstrate, "the status check")
        finally:
            self.program.write()
        self.pauses += len(answered)
        self.teaching += answered
        log.info("taught the %s status check in %d pauses", self.fixture, self.pauses)

    @property
    def taught_place(self) -> np.ndarray:
        """The place MOVE_TO learnt (x, y, heading)."""
        from repertoire.programs.ports import PORT_TYPES

        place = PORT_TYPES["Place"].parse(self._go_training().values["place"])
        return np.array([place.x, place.y, place.theta])

    def roadmap(self) -> np.ndarray:
        """The roadmap nodes MOVE_TO learnt from the teaching drive, (n, 2)."""
        text = self._go_training().values["roadmap"]
        return np.array([[float(v) for v in p.split(",")] for p in text.split(";") if p])

    def teaching_drive(self) -> np.ndarray:
        """The base poses of the person's drive, (n, 3)."""
        from repertoire.programs.mobile_actions import read_drive

        return read_drive(self.program.workspace / self._go_training().source)

    def _go_training(self) -> Any:
        return self.program.training[f"{PROGRAM_NODE}/go"]

    def draw_start(self, rng: Any) -> tuple[float, float, float]:
        """A base pose within ``START_RADIUS`` and ``START_YAW`` of the start place, on the
        free floor: clear of the work table and the walls."""
        for _ in range(1000):
            r = START_RADIUS * math.sqrt(rng.uniform())
            a = rng.uniform(0.0, 2.0 * math.pi)
            x, y = self.start[0] + r * math.cos(a), self.start[1] + r * math.sin(a)
            yaw = float(self.start[2] + rng.uniform(-START_YAW, START_YAW))
            if self._free(x, y):
                return float(x), float(y), yaw
        raise TeachingError("no start on the free floor near the start place; the room is full")

    def _free(self, x: float, y: float) -> bool:
        (x0, x1), (y0, y1) = self.room["x"], self.room["y"]
        if not (x0 + WALL_CLEARANCE <= x <= x1 - WALL_CLEARANCE):
            return False
        if not (y0 + WALL_CLEARANCE <= y <= y1 - WALL_CLEARANCE):
            return False
        return _distance_to_box(self.robot, "table_top", np.array([x, y])) >= TABLE_CLEARANCE

    def trial(self, index: int, open_: bool, rng: Any) -> StatusTrial:
        """One untaught run, the door open (lamp lit) or not, lighting and start drawn from
        ``rng``; the program runs end to end."""
        angle = float(rng.uniform(*OPEN_ANGLES)) if open_ else 0.0
        light = float(rng.uniform(*LIGHTING))
        start = self.draw_start(rng)

        def prepare(robot: Any, obs: Any) -> Any:
            robot.set_base(*start)
            robot.set_lighting(light)
            self.lesson.set_state(robot, open_, angle)
            return robot.observation()

        events: list[dict[str, Any]] = []
        run = self._run(prepare, events)
        began = time.perf_counter()
        status = run.start()
        seconds = time.perf_counter() - began
        self.paths.append(np.array([start[:2], *self.tracked.path]))
        truth = "open" if open_ else "closed"
        decided = _output(events, f"{PROGRAM_NODE}/decide", "label")
        margin = _output(events, f"{PROGRAM_NODE}/decide", "margin")
        offset, heading = self._stop(events)
        if status == "succeeded" and truth not in self.views:
            self.views[truth] = self.robot.render("head", *_head_size())
        if self.fixture == "door":
            state = f"open {angle:.2f} rad" if open_ else "closed"
        else:
            state = "lit" if open_ else "off"
        trial = StatusTrial(
            run=index,
            state=state,
            truth=truth,
            decided=decided,
            correct=decided == truth,
            door_angle=round(angle, 3) if self.fixture == "door" else None,
            lighting=round(light, 3),
            start_x=round(start[0], 3),
            start_y=round(start[1], 3),
            start_yaw=round(start[2], 3),
            stop_offset_m=offset,
            stop_heading_deg=heading,
            margin=None if margin is None else round(float(margin), 4),
            status=status,
            failure=run.failure if status == "failed" else "",
            seconds=round(seconds, 2),
        )
        log.info(
            "run %d: %s, decided %s (margin %s), %s", index, state, decided, trial.margin, status
        )
        return trial

    def _stop(self, events: Sequence[dict[str, Any]]) -> tuple[float | None, float | None]:
        """How far from the taught place MOVE_TO stopped [m], and its heading error [deg]."""
        from repertoire.world.geometry import wrap_angle

        reached = _output(events, f"{PROGRAM_NODE}/go", "reached")
        if reached is None:
            return None, None
        x, y, theta = (float(v) for v in reached.rsplit(":", 1)[-1].split(","))
        taught = self.taught_place
        offset = math.hypot(x - taught[0], y - taught[1])
        heading = math.degrees(wrap_angle(theta - taught[2]))
        return round(offset, 3), round(heading, 2)


def _head_size() -> tuple[int, int]:
    from repertoire.world.manipulator.room import HEAD_IMAGE

    return HEAD_IMAGE


def _distance_to_box(robot: Any, geom: str, point: np.ndarray) -> float:
    """The distance [m] in the floor plane from ``point`` to box geom ``geom``'s footprint."""
    centre = np.asarray(robot.data.geom(geom).xpos[:2], dtype=float)
    axes = np.asarray(robot.data.geom(geom).xmat, dtype=float).reshape(3, 3)[:2, :2]
    half = np.asarray(robot.model.geom(geom).size[:2], dtype=float)
    local = np.abs(axes.T @ (point - centre))
    return float(np.hypot(*np.maximum(local - half, 0.0)))


def _output(events: Sequence[dict[str, Any]], node: str, port: str) -> str | None:
    for event in events:
        if event.get("event") == "node_finished" and event.get("node") == node:
            value = event.get("outputs", {}).get(port)
            return None if value is None else str(value)
    return None


def trial_rows(trials: Sequence[StatusTrial]) -> list[dict[str, Any]]:
    """The trials as table rows (results.json, the report)."""
    return [asdict(t) for t in trials]


def _walls(robot: Any, room: dict[str, Any]) -> list[np.ndarray]:
    """The room's walls and the work table's outline as line strips, for the roadmap figure."""
    (x0, x1), (y0, y1) = room["x"], room["y"]
    walls = [np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1], [x0, y0]])]
    centre = np.asarray(robot.data.geom("table_top").xpos[:2], dtype=float)
    axes = np.asarray(robot.data.geom("table_top").xmat, dtype=float).reshape(3, 3)[:2, :2]
    hx, hy = (float(v) for v in robot.model.geom("table_top").size[:2])
    corners = np.array([[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy], [hx, hy]])
    walls.append(centre + corners @ axes.T)
    hinge = np.asarray(robot.fixtures()["door"]["hinge"][:2], dtype=float)
    door = robot.scene.layout.door
    free = hinge + 2.0 * (np.array([door.x, door.y]) - hinge)  # the closed door's free edge
    walls.append(np.array([hinge, free]))
    return walls


def write_status_report(
    out: Path, summary: dict[str, Any], trials: Sequence[StatusTrial], session: _Session
) -> Path:
    """``results.json`` and ``report.html`` (tables, the taught and test views, the roadmap)."""
    import json

    from repertoire.evaluation.report import HtmlReport
    from repertoire.evaluation.vision_figures import plot_roadmap
    from repertoire.files import provenance, write_text
    from repertoire.vision.image_files import read_image, write_png

    rows = trial_rows(trials)
    payload = {
        "summary": summary,
        "trials": rows,
        "teaching": session.teaching,
        "provenance": provenance(),
    }
    write_text(out / "results.json", json.dumps(payload, indent=2) + "\n")
    figures = out / "figures"
    figures.mkdir(parents=True, exist_ok=True)
    report = HtmlReport(f"Status check ({summary['fixture']}), seed {summary['seed']}")
    report.paragraph(
        f"Taught once in {summary['taught_pauses']} pauses, then {summary['runs']} runs without "
        f"teaching: {summary['correct']} decided correctly. Lighting {LIGHTING[0]}-{LIGHTING[1]} "
        f"of the scene's own; starts within {START_RADIUS} m and {START_YAW} rad of the start "
        "place."
    )
    door = summary["fixture"] == "door"
    shown = f"the door open by {TAUGHT_OPEN} rad" if door else "the lamp lit"
    report.paragraph(
        f"The person drove to the door place, looked {LOOK_TOWARD_LAMP:.0%} of the way from the "
        f"door's middle to the lamp at {LOOK_HEIGHT} m, and showed {shown}, then closed (off)."
    )
    flat = {k: v for k, v in summary.items() if not isinstance(v, dict)}
    for key in ("open", "closed"):
        flat[f"{key}_correct"] = f"{summary[key]['correct']}/{summary[key]['runs']}"
    for key in ("stop_offset_m", "stop_heading_deg"):
        flat[f"{key}_mean"] = summary[key]["mean"]
        flat[f"{key}_max"] = summary[key]["max"]
    report.heading("Summary")
    report.table([flat])
    report.heading("Teaching")
    report.table(session.teaching)
    report.heading("Views")
    names = {"first": "taught view 'open'", "second": "taught view 'closed'"}
    if summary["fixture"] == "button":
        names = {"first": "taught view 'open' (lamp lit)", "second": "taught view 'closed' (off)"}
    for leaf, caption in names.items():
        training = session.program.training.get(f"{PROGRAM_NODE}/{leaf}")
        if training is None:
            continue
        image = read_image(session.program.workspace / training.source)
        path = write_png(figures / f"taught-{leaf}.png", image[::FIGURE_SCALE, ::FIGURE_SCALE])
        report.figure(path, caption)
    for truth, image in session.views.items():
        path = write_png(figures / f"test-{truth}.png", image[::FIGURE_SCALE, ::FIGURE_SCALE])
        report.figure(path, f"a test run's view, truly {truth}")
    report.heading("MOVE_TO")
    roadmap = plot_roadmap(
        session.roadmap(),
        session.teaching_drive()[:, :2],
        session.paths,
        figures / "roadmap.png",
        walls=_walls(session.robot, session.room),
        title="taught roadmap and the test runs' base paths",
    )
    report.figure(roadmap, "roadmap (blue), teaching drive (grey), the runs' base paths")
    report.heading("Trials")
    report.table(rows)
    return report.write(out / "report.html")
