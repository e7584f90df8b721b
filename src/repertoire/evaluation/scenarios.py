"""The fusion paper's three experiments, and the style-transfer tests they report.

    $ repertoire experiment scenario2 --out runs/scenario2

Each scenario fixes a primitive set (paper section V), records the demonstrations the paper
describes with scripted teachers, learns one fusion policy per demonstration with the particle
filter (the paper learns each from a single trial), then drives every learned policy through
the paper's tests in worlds it never saw:

- scenario1 (avoid, attract, wander, wall-attract, sonar-avoid): tours of the office floor kept
  right, centre, left and slalom; tests: no collisions, goal reached, pulling away from the wall
  toward a seen goal (each run driven again with the goal taken out, so the pull measured is the
  goal's doing), which side of the corridor it keeps.
- scenario2 (wall-attract split into left/right): the upper and the lower corridor of
  two-corridors, each kept left and kept right, with no goal; tests on the office floor and the
  T-junction:
  side of the corridor and the turn taken at T-junctions ("right or left", "right or straight"
  and "straight or left", as the paper lists them).
- scenario3 (wander also split into left/right): floor tours kept right, centre, left; tests: the
  branch chosen at a T-junction whose other branch is the more open one, driving in from the
  stem and starting in its middle (also facing slightly toward the other side).

Every run starts from a jittered pose, so a claim holds "in k of n runs", and every table row
says so. A single demonstration per policy makes those counts move with the seed;
``run_scenario_seeds`` (``--seed 0,1,2``) repeats a scenario per seed and pools the runs.
"""

from __future__ import annotations

import dataclasses
import json
import logging
import os
import re
import zlib
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from repertoire.behaviors.policy import FusionPolicy
from repertoire.demonstration.dataset import Demonstration
from repertoire.demonstration.record import NavLog, Recorder, navigation_repertoire
from repertoire.demonstration.teachers import make_teacher
from repertoire.errors import ParameterError, UnknownNameError
from repertoire.evaluation import metrics
from repertoire.evaluation.plots import plot_run
from repertoire.evaluation.progress import Ticker
from repertoire.evaluation.report import HtmlReport
from repertoire.files import provenance, write_text
from repertoire.learning.coverage import COVERAGE_MARGIN
from repertoire.learning.fusion_estimator import FusionEstimator
from repertoire.world.mobile import DiffDriveRobot
from repertoire.world.worlds import World, load_world

log = logging.getLogger(__name__)

T_JUNCTION = (8.0, 9.2)  # centre of the t-junction world's junction
T_JUNCTION_MIRRORED = (16.0, 9.2)  # and of its mirror image
FLOOR_T_NORTH = (20.0, 19.0)  # corridor-floor: the cross corridor leaves the north corridor
JITTER = (0.25, 0.25, 0.12)  # start jitter: x, y [m], theta [rad], uniform +-


@dataclass(frozen=True)
class DemoSpec:
    """One demonstration: which teacher drives where, from where, for how long."""

    label: str
    teacher: str
    world: str
    start: tuple[float, float, float]
    goal: tuple[float, float] | None = None
    steps: int = 2500


@dataclass(frozen=True)
class TestSpec:
    """One test drive of a learned policy, repeated from jittered starts."""

    name: str
    world: str
    start: tuple[float, float, float] | None  # None: a free pose drawn from each run's seed
    steps: int
    runs: int = 10
    junction: tuple[float, float] | None = None
    goal: tuple[float, float] | None = None
    keep_targets: bool = False
    control: bool = False  # also drive every run with the goal taken out, to see what it adds


@dataclass(frozen=True)
class Scenario:
    """A primitive set, its demonstrations, and the tests the paper reports for it."""

    name: str
    title: str
    primitives: tuple[str, ...]
    demos: tuple[DemoSpec, ...]
    tests: tuple[TestSpec, ...]
    claim: str


_BASE = ("avoid", "attract", "sonar-avoid")
_FLOOR_START = (6.0, 8.0, np.pi / 2)
_FLOOR_GOAL = (34.0, 12.5)
# North corridor of the floor heading east, past the last door before the T-junction.
FLOOR_T_APPROACH = (17.3, 19.0, 0.0)
# The same corridor heading west, east of the T-junction: the branch is then on the left.
FLOOR_T_APPROACH_WEST = (22.7, 19.0, np.pi)
_STEM = (8.0, 1.5, np.pi / 2)  # foot of the t-junction stem, heading north
_STEM_MIRRORED = (16.0, 1.5, np.pi / 2)  # and of t-junction-mirrored's
# Scenario 1 demonstration starts: each style's tour ends at the goal, as the paper's did (the
# teacher sees the goal and drives to it), so attract is active in the last ~150 rows. A wall
# follower enters every door on its side, so it starts where its wall leads to the east
# corridor: keep-right in the cross corridor heading north (right turn onto the north corridor,
# two rooms, right turn into the east corridor), keep-left on the south corridor east of the
# cross corridor (left turn into the east corridor); center and slalom tour from the floor start.
_S1_STARTS: dict[str, tuple[float, float, float]] = {
    "keep-right": (20.0, 10.5, np.pi / 2),
    "center": _FLOOR_START,
    "keep-left": (22.0, 6.0, 0.0),
    "slalom": _FLOOR_START,
}

# Scenario 2 demonstrations drive a corridor of two-corridors with no goal (the paper names
# none): 40 s, through the corridor (28 s) and on into the east hall, so every row shows the
# style, the corridor's exit included. With a goal in the east hall the teacher saw it after
# 4 m of the lower corridor; attract was then active in two thirds of the rows, and lower
# keep-right turned right given "straight or right" in 4 (seed 0) and 6 (seed 1) of 10 runs.
_S2_STEPS = 400

_SIDE_TESTS = (
    TestSpec(
        "floor T-junction (straight or right)",
        "corridor-floor",
        FLOOR_T_APPROACH,
        450,
        junction=FLOOR_T_NORTH,
    ),
    TestSpec(
        "floor T-junction (straight or left)",
        "corridor-floor",
        FLOOR_T_APPROACH_WEST,
        450,
        junction=FLOOR_T_NORTH,
    ),
    TestSpec("t-junction (left or right)", "t-junction", _STEM, 450, junction=T_JUNCTION),
    TestSpec("floor tour", "corridor-floor", None, 1200, runs=20),
)

SCENARIOS: dict[str, Scenario] = {
    "scenario1": Scenario(
        "scenario1",
        "Scenario 1: one wall-attract, tours of the office floor",
        ("avoid", "attract", "wander", "wall-attract", "sonar-avoid"),
        tuple(
            DemoSpec(t, t, "corridor-floor", start, _FLOOR_GOAL, steps=3000)
            for t, start in _S1_STARTS.items()
        ),
        (
            TestSpec(
                "floor tour to the goal",
                "corridor-floor",
                _FLOOR_START,
                2500,
                runs=10,
                keep_targets=True,
            ),
            TestSpec(
                "goal in view down the corridor",
                "corridor-floor",
                (34.0, 6.5, np.pi / 2),
                300,
                runs=10,
                goal=(34.0, 12.5),
            ),
            TestSpec(
                "goal seen through a door",
                "goal-corridor",
                (1.5, 3.0, 0.0),
                600,
                runs=10,
                keep_targets=True,
            ),
            TestSpec(
                "goal ahead, wide corridor",
                "two-corridors",
                (3.0, 2.5, 0.0),
                500,
                runs=10,
                goal=(18.0, 2.5),
                control=True,
            ),
            TestSpec("floor tour", "corridor-floor", None, 1200, runs=20),
        ),
        "the robot navigates safely, reaches the goal when it sees it and pulls away from the "
        "wall toward it; with one wall-attract it stays near walls whatever the demonstration",
    ),
    "scenario2": Scenario(
        "scenario2",
        "Scenario 2: wall-attract split into left and right, two corridors",
        ("avoid", "attract", "wander", "wall-attract-left", "wall-attract-right", "sonar-avoid"),
        tuple(
            DemoSpec(
                f"{corridor} {style}", style, "two-corridors", (4.0, y, 0.0), None, steps=_S2_STEPS
            )
            for corridor, y in (("upper", 7.75), ("lower", 2.5))
            for style in ("keep-left", "keep-right")
        ),
        _SIDE_TESTS,
        "right-keeping weights keep to the right wall and turn right at T-junctions (from "
        "'right or straight' too) and go straight given 'straight or left'; left-keeping "
        "weights do the mirror image",
    ),
    "scenario3": Scenario(
        "scenario3",
        "Scenario 3: wander also split into left and right, office floor tours",
        (
            "avoid",
            "attract",
            "wander-left",
            "wander-right",
            "wall-attract-left",
            "wall-attract-right",
            "sonar-avoid",
        ),
        tuple(
            DemoSpec(t, t, "corridor-floor", _FLOOR_START, _FLOOR_GOAL)
            for t in ("keep-right", "center", "keep-left")
        ),
        (
            TestSpec(
                "middle of the T, more space right",
                "t-junction",
                (8.0, 8.6, np.pi / 2),
                250,
                junction=T_JUNCTION,
            ),
            TestSpec(
                "middle of the T, more space left",
                "t-junction-mirrored",
                (16.0, 8.6, np.pi / 2),
                250,
                junction=T_JUNCTION_MIRRORED,
            ),
            TestSpec(
                "middle of the T, facing right (stricter)",
                "t-junction",
                (8.0, 8.6, np.pi / 2 - 0.35),
                250,
                junction=T_JUNCTION,
            ),
            TestSpec(
                "middle of the T, facing left (stricter)",
                "t-junction",
                (8.0, 8.6, np.pi / 2 + 0.35),
                250,
                junction=T_JUNCTION,
            ),
            TestSpec(
                "middle of the mirrored T, facing left (stricter)",
                "t-junction-mirrored",
                (16.0, 8.6, np.pi / 2 + 0.35),
                250,
                junction=T_JUNCTION_MIRRORED,
            ),
            TestSpec(
                "mirrored t-junction (left or right)",
                "t-junction-mirrored",
                _STEM_MIRRORED,
                450,
                junction=T_JUNCTION_MIRRORED,
            ),
            *_SIDE_TESTS,
        ),
        "in the middle of a T-junction the learned wander-left/right preference picks the "
        "demonstrated side even when the other side has more open space, where equal weights "
        "would follow the larger space: driving into the T from its stem (t-junction's right "
        "branch is the more open one, its mirror image's left), and starting in the middle of "
        "the T (our stricter tests also turn the robot 20 deg toward the other side, as in the "
        "paper's Fig. 4: keep-left facing t-junction's more open right branch, keep-right its "
        "mirror image's more open left)",
    ),
}


def scenario(name: str) -> Scenario:
    """The scenario called ``name``."""
    if name not in SCENARIOS:
        raise UnknownNameError(
            f"unknown experiment {name!r}; choose one of: {', '.join(SCENARIOS)}"
        )
    return SCENARIOS[name]


def _test_world(spec: TestSpec) -> World:
    world = load_world(spec.world)
    if spec.goal is not None:
        return world.with_goal(*spec.goal)
    return world if spec.keep_targets else dataclasses.replace(world, targets=[])


def slug(text: str) -> str:
    """``text`` as a file-name stem: lower case, runs of other characters as one hyphen."""
    return re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-")


def jittered(start: Sequence[float], rng: np.random.Generator) -> np.ndarray:
    """A start pose moved by a uniform jitter of +-JITTER."""
    return np.asarray(start, dtype=float) + rng.uniform(-1.0, 1.0, 3) * np.asarray(JITTER)


def record_demonstration(
    spec: DemoSpec, primitives: Sequence[str], seed: int, sensor_noise: float = 0.01
) -> Demonstration:
    """Record one demonstration of ``spec`` with every primitive's votes logged."""
    world = load_world(spec.world)
    world = (
        world.with_goal(*spec.goal)
        if spec.goal is not None
        else dataclasses.replace(world, targets=[])
    )
    robot = DiffDriveRobot(world, sensor_noise=sensor_noise)
    names = list(dict.fromkeys([*primitives, *(p.name for p in navigation_repertoire())]))
    recorder = Recorder(robot, NavLog(navigation_repertoire(names)))
    run = recorder.record(
        make_teacher(spec.teacher),
        steps=spec.steps,
        seed=seed,
        start=np.asarray(spec.start),
        meta={"teacher": spec.teacher, "label": spec.label},
    )
    return run.demonstration


@dataclass
class TestResult:
    """Every run of one policy in one test, and the summary row."""

    policy: str
    test: str
    scores: list[dict[str, Any]] = field(default_factory=list)
    demos: list[Demonstration] = field(default_factory=list)

    def row(self) -> dict[str, Any]:
        """One table row: counts over runs."""
        n = len(self.scores)
        turns = [s.get("turn") for s in self.scores if "turn" in s]
        offsets = [
            s["median_lateral_offset_m"]
            for s in self.scores
            if s.get("median_lateral_offset_m") is not None
        ]
        reached = [s["reached_goal"] for s in self.scores if s.get("reached_goal") is not None]
        pulls = [
            s["goal_pull"].get("pulls_away")
            for s in self.scores
            if isinstance(s.get("goal_pull"), dict) and s["goal_pull"].get("pulls_away") is not None
        ]
        row: dict[str, Any] = {
            "policy": self.policy,
            "test": self.test,
            "runs": n,
            "collisions": sum(int(s.get("collisions") or 0) for s in self.scores),
            "runs_with_collision": sum(1 for s in self.scores if s.get("collisions")),
        }
        if turns:
            for side in ("left", "right", "straight"):
                row[f"turn_{side}"] = turns.count(side)
        firsts = [s["first_turn"] for s in self.scores if "first_turn" in s]
        if firsts:
            row["first_turn_left"] = firsts.count("left")
            row["first_turn_right"] = firsts.count("right")
        if offsets:
            row["median_offset_m"] = float(np.median(offsets))
            row["runs_in_corridors"] = len(offsets)
            row["right_of_centre"] = sum(1 for o in offsets if o < 0.0)
        if reached:
            row["reached_goal"] = sum(reached)
        if pulls:
            row["pulls_toward_goal"] = sum(bool(p) for p in pulls)
        paired = [
            s["goal_pull_over_control"]
            for s in self.scores
            if isinstance(s.get("goal_pull_over_control"), dict)
            and s["goal_pull_over_control"].get("pull_m") is not None
        ]
        if paired:
            row["goal_seen_runs"] = len(paired)
            row["pulls_off_wall_vs_no_goal"] = sum(bool(p["pulls_away"]) for p in paired)
            row["median_pull_m"] = float(np.median([p["pull_m"] for p in paired]))
            row["median_clearance_at_detection_m"] = float(
                np.median([p["clearance_at_detection_m"] for p in paired])
            )
        return row


def run_test(
    policy: FusionPolicy,
    label: str,
    spec: TestSpec,
    seed: int,
    on_run: Callable[[], None] | None = None,
) -> TestResult:
    """Drive ``policy`` through ``spec.runs`` jittered runs and score each."""
    world = _test_world(spec)
    rng = np.random.default_rng([seed, zlib.crc32(spec.name.encode())])
    result = TestResult(label, spec.name)
    for k in range(spec.runs):
        robot = DiffDriveRobot(world, sensor_noise=0.01)
        start = "random" if spec.start is None else jittered(spec.start, rng)
        recorder = Recorder(robot, NavLog(list(policy.primitives)))
        run = recorder.record(
            policy,
            steps=spec.steps,
            seed=seed * 1000 + k,
            start=start,
            meta={"teacher": f"policy:{label}"},
        )
        control = None
        if spec.control:  # the same run with the goal taken out of the world
            recorder = Recorder(
                DiffDriveRobot(dataclasses.replace(world, targets=[]), sensor_noise=0.01),
                NavLog(list(policy.primitives)),
            )
            control = recorder.record(
                policy,
                steps=spec.steps,
                seed=seed * 1000 + k,
                start=start,
                meta={"teacher": f"policy:{label}", "control": "no goal"},
            ).demonstration
        score = metrics.score_run(
            world, run.demonstration, junction=spec.junction, goal=spec.goal, control=control
        )
        result.scores.append(score)
        result.demos.append(run.demonstration)
        if on_run is not None:
            on_run()
    return result


def plot_test(result: TestResult, spec: TestSpec, out: Path) -> Path:
    """Draw the first run of a test the way the paper's figures do."""
    world = _test_world(spec)
    return plot_run(
        result.demos[0],
        world.grid,
        out,
        targets=[(t.x, t.y) for t in world.targets],
        title=f"{result.policy}: {result.test} ({world.name})",
    )


@dataclass
class ScenarioResult:
    """What a scenario produced: demonstrations, learned policies, test rows, output files."""

    scenario: Scenario
    demos: dict[str, Demonstration]
    policies: dict[str, FusionPolicy]
    rows: list[dict[str, Any]]
    training: list[dict[str, Any]]
    report: Path
    results: list[TestResult] = field(default_factory=list)  # every run behind ``rows``


@dataclass
class SeedsResult:
    """A scenario repeated with several seeds: one ScenarioResult each, and the pooled rows."""

    scenario: Scenario
    seeds: list[int]
    per_seed: list[ScenarioResult]
    rows: list[dict[str, Any]]  # one per policy and test, over every seed's runs
    report: Path


def pooled_rows(results: Sequence[Sequence[TestResult]]) -> list[dict[str, Any]]:
    """One row per (policy, test) over the runs of every seed, with a ``seeds`` count.

    Counts add up; medians are taken over all the runs, not averaged over seeds.
    """
    groups: dict[tuple[str, str], list[TestResult]] = {}
    for seed_results in results:
        for result in seed_results:
            groups.setdefault((result.policy, result.test), []).append(result)
    rows = []
    for (policy, test), parts in groups.items():
        pooled = TestResult(policy, test, [s for r in parts for s in r.scores])
        rows.append({"policy": policy, "test": test, "seeds": len(parts), **pooled.row()})
    return rows


def run_scenario(
    name: str | Scenario,
    out: str | os.PathLike[str],
    *,
    seed: int = 0,
    method: str = "pf",
    n_particles: int = 1000,
    runs: int | None = None,
    coverage_margin: float | None = COVERAGE_MARGIN,
    progress: Callable[[int, int], None] | None = None,
) -> ScenarioResult:
    """Record, learn and test one scenario; writes demos, policies, figures and report.html.

    ``runs`` overrides every test's number of runs (for quick looks); ``coverage_margin`` is
    the estimator's (None: off); ``progress(done, total)`` is called after each demonstration
    and each test run. ``name`` is one of ``SCENARIOS`` or a ``Scenario`` of one's own (the
    demo is one).
    """
    spec = name if isinstance(name, Scenario) else scenario(name)
    out = Path(out)
    for sub in ("demos", "policies", "figures"):
        (out / sub).mkdir(parents=True, exist_ok=True)
    tests = [dataclasses.replace(t, runs=runs) if runs else t for t in spec.tests]
    total = len(spec.demos) * (1 + sum(t.runs for t in tests))
    tick = Ticker(total, progress)

    demos: dict[str, Demonstration] = {}
    policies: dict[str, FusionPolicy] = {}
    training: list[dict[str, Any]] = []
    for k, demo_spec in enumerate(spec.demos):
        demo = record_demonstration(demo_spec, spec.primitives, seed=seed + k)
        name = slug(demo_spec.label)
        demo.write(out / "demos" / f"{name}.parquet")
        world = load_world(demo_spec.world)
        plot_run(
            demo,
            world.grid,
            out / "figures" / f"demo-{name}.png",
            targets=[demo_spec.goal] if demo_spec.goal else [],
            title=f"demonstration: {demo_spec.label} ({demo_spec.world})",
        )
        estimator = FusionEstimator(
            primitives=list(spec.primitives),
            method=method,
            n_particles=n_particles,
            coverage_margin=coverage_margin,
            random_state=seed,
        ).fit([demo])
        policy = estimator.policy_
        policy.save(out / "policies" / f"{name}.json")
        demos[demo_spec.label], policies[demo_spec.label] = demo, policy
        training.append(
            {
                "demonstration": demo_spec.label,
                "world": demo_spec.world,
                "rows": len(demo),
                "contexts": len(estimator.contexts_),
                "agreement": estimator.score(demo),
            }
        )
        tick()

    rows: list[dict[str, Any]] = []
    results: list[TestResult] = []
    figures: list[tuple[Path, str]] = []
    for label, policy in policies.items():
        for test in tests:
            result = run_test(policy, label, test, seed, on_run=tick)
            results.append(result)
            rows.append(result.row())
            figure = plot_test(
                result, test, out / "figures" / f"test-{slug(label)}-{slug(test.name)}.png"
            )
            figures.append((figure, f"{label}: {test.name}"))

    report = HtmlReport(spec.title)
    report.paragraph(f"Primitives: {', '.join(spec.primitives)}. The paper's claim: {spec.claim}.")
    report.heading("Demonstrations and learning")
    report.table(training, caption=f"one policy per demonstration ({method})")
    for label in demos:
        report.figure(out / "figures" / f"demo-{slug(label)}.png", label)
    report.heading("Tests of the learned policies")
    report.table(rows, caption="counts over jittered runs")
    for figure, caption in figures:
        report.figure(figure, caption)
    page = report.write(out / "report.html")
    write_text(
        out / "results.json",
        json.dumps(
            {
                "scenario": spec.name,
                "training": training,
                "tests": rows,
                "provenance": provenance(),
            },
            indent=2,
        )
        + "\n",
    )
    return ScenarioResult(spec, demos, policies, rows, training, page, results)


def run_scenario_seeds(
    name: str,
    out: str | os.PathLike[str],
    seeds: Sequence[int],
    *,
    method: str = "pf",
    n_particles: int = 1000,
    runs: int | None = None,
    coverage_margin: float | None = COVERAGE_MARGIN,
    progress: Callable[[int, int], None] | None = None,
) -> SeedsResult:
    """``run_scenario`` once per seed (new demonstrations, filter and starts), pooled.

    Each seed's output goes to ``out/seed-<s>/``; ``out`` gets report.html and results.json
    with the pooled rows, so a claim reads "in k of n runs" over several demonstrations, not
    over the runs of one.
    """
    spec = scenario(name)
    seeds = list(dict.fromkeys(int(s) for s in seeds))
    if not seeds:
        raise ParameterError("seeds is empty; pass at least one seed, such as [0]")
    out = Path(out)
    per_seed: list[ScenarioResult] = []
    for k, seed in enumerate(seeds):

        def seed_progress(done: int, total: int, k: int = k) -> None:
            if progress is not None:
                progress(k * total + done, len(seeds) * total)

        per_seed.append(
            run_scenario(
                name,
                out / f"seed-{seed}",
                seed=seed,
                method=method,
                n_particles=n_particles,
                runs=runs,
                coverage_margin=coverage_margin,
                progress=seed_progress,
            )
        )
    rows = pooled_rows([r.results for r in per_seed])
    report = HtmlReport(f"{spec.title}, seeds {', '.join(map(str, seeds))}")
    report.paragraph(
        f"Primitives: {', '.join(spec.primitives)}. The paper's claim: "
        f"{spec.claim}. Every seed records its own demonstrations, learns its own "
        "policies and draws its own starts; the table pools the runs of all seeds."
    )
    report.table(rows, caption=f"counts over the jittered runs of {len(seeds)} seeds")
    for seed, result in zip(seeds, per_seed):
        report.link(result.report, f"seed {seed}: demonstrations, policies, figures and table")
    page = report.write(out / "report.html")
    write_text(
        out / "results.json",
        json.dumps(
            {
                "scenario": name,
                "seeds": seeds,
                "tests": rows,
                "per_seed": {
                    str(seed): {"training": r.training, "tests": r.rows}
                    for seed, r in zip(seeds, per_seed)
                },
                "provenance": provenance(),
            },
            indent=2,
        )
        + "\n",
    )
    return SeedsResult(spec, seeds, per_seed, rows, page)
