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

Tuning is kept apart from evaluation: ``TUNED_ON`` names, in this one place, the seeds and
worlds whose runs chose the defaults, and every results.json records it (``tuned_on``) with
what it was measured on (``evaluated_on``, with the held-out seeds and worlds among them).
``HELD_OUT_SEEDS`` (5-9) and, with ``held_out_maps``, tours of shared maps no default was
chosen in (``HELD_OUT_MAPS``) evaluate. ``ablations`` (``--ablation reflex-off,...``) learn
and test the same seeds once more per ablation, so a table shows what each part contributes.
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


# -- tuning and evaluation ----------------------------------------------------------------------
@dataclass(frozen=True)
class Tuning:
    """The seeds and worlds whose runs chose a scenario's defaults, and what they chose.

    A count measured on these seeds and worlds is a tuning result: the defaults were changed
    until it came out right. Only seeds and worlds outside them evaluate the method.
    """

    seeds: tuple[int, ...]
    worlds: tuple[str, ...]
    chose: str

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: the seeds, the worlds and what they chose."""
        return {"seeds": list(self.seeds), "worlds": list(self.worlds), "chose": self.chose}


#: The one place that says which seeds and worlds chose the defaults (README "Measured
#: results": scenario 1 on seed 0, scenario 2 on seeds 0-2, scenario 3 on seeds 0-1, and the
#: estimator's min_steps on scenario 3's seed 5; the demo's Willow Garage tours chose the
#: reflex's sonar cones). Every results.json records it.
TUNED_ON: dict[str, Tuning] = {
    "scenario1": Tuning(
        (0,),
        ("corridor-floor", "goal-corridor", "two-corridors"),
        "coverage_skip (attract), the reflex's straight-on rule, the goal tests' budgets",
    ),
    "scenario2": Tuning(
        (0, 1, 2),
        ("two-corridors", "corridor-floor", "t-junction", "willow_garage"),
        "min_samples 20, coverage_margin 20 deg, the reflex's sonar cones, no goal in the demos",
    ),
    "scenario3": Tuning(
        (0, 1, 5),
        ("corridor-floor", "t-junction", "t-junction-mirrored"),
        "holdout_margin 0.01 (seeds 0-1); min_steps 500 (seed 5's keep-right)",
    ),
}
#: Seeds no default was chosen on in any scenario: the evaluation seeds (``--seed 6,7,8,9``;
#: seed 5 is held out for scenarios 1 and 2 too, but its scenario 3 keep-right chose min_steps).
HELD_OUT_SEEDS = (6, 7, 8, 9)
#: Maps under ../shared/data/maps no default was chosen in, toured by scenarios 2 and 3 when
#: they are found beside the clone (skipped with a note otherwise, as the demo's Willow Garage).
HELD_OUT_MAPS = ("mit_stata_basement/stata_basement.yaml", "nav2_depot/depot.yaml")
_MAP_TOUR_STEPS = 1200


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
    map_tours: tuple[str, ...] = ()  # shared maps (under maps/) toured with held_out_maps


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
        map_tours=HELD_OUT_MAPS,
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
        map_tours=HELD_OUT_MAPS,
    ),
}


def scenario(name: str) -> Scenario:
    """The scenario called ``name``."""
    if name not in SCENARIOS:
        raise UnknownNameError(
            f"unknown experiment {name!r}; choose one of: {', '.join(SCENARIOS)}"
        )
    return SCENARIOS[name]


#: What each ablation takes away: estimator parameters, and "reflex-off" the Controller's
#: reflex during the tests (horizon 0). "none" is the full method; "min-steps-off" passes
#: over every context twice, as before ``min_steps``.
ABLATIONS: dict[str, dict[str, Any]] = {
    "none": {},
    "reflex-off": {},
    "coverage-off": {"coverage_margin": None},
    "holdout-off": {"holdout_margin": None},
    "least-squares": {"method": "lsq"},
    "min-steps-off": {"min_steps": 0},
}


def check_ablations(ablations: Sequence[str]) -> list[str]:
    """``ablations`` as a list without repeats, "none" first; ParameterError on an unknown one."""
    given = [str(a).strip() for a in ablations]
    unknown = [a for a in given if a not in ABLATIONS]
    if unknown:
        raise ParameterError(
            f"unknown ablation {unknown[0]!r}; choose from {', '.join(ABLATIONS)}",
            param="ablation",
        )
    return list(dict.fromkeys(["none", *given]))


def shared_maps() -> Path | None:
    """``../shared/data/maps`` beside the working folder or the clone, if it is there."""
    here = Path(__file__).resolve()  # src/repertoire/evaluation/scenarios.py in the clone
    for base in (Path.cwd().parent, here.parents[4] if len(here.parents) > 4 else None):
        if base is not None and (base / "shared" / "data" / "maps").is_dir():
            return base / "shared" / "data" / "maps"
    return None


def map_tour_tests(maps: Sequence[str], runs: int = 10) -> tuple[list[TestSpec], list[str]]:
    """A floor-tour-like test (random free starts) per shared map found, and a note per map
    that is not."""
    root = shared_maps()
    tests, notes = [], []
    for name in maps:
        path = root / name if root is not None else None
        if path is None or not path.is_file():
            notes.append(f"held-out map {name} not found beside the clone; its tour is skipped")
            continue
        label = f"{world_label(str(path))} tour (held-out map)"
        tests.append(TestSpec(label, str(path), None, _MAP_TOUR_STEPS, runs=runs))
    return tests, notes


def world_label(world: str) -> str:
    """A world's name as the tuning record writes it: built-in names as they are, a ROS map
    YAML as its folder under maps/ (``.../maps/nav2_depot/depot.yaml`` -> ``nav2_depot``)."""
    return Path(world).parent.name if world.endswith((".yaml", ".yml")) else world


def evaluated_on(spec: Scenario, seeds: Sequence[int], tests: Sequence[TestSpec]) -> dict:
    """What a results file was measured on, and which of it no default was chosen on."""
    tuning = TUNED_ON.get(spec.name)
    worlds = sorted(
        {world_label(t.world) for t in tests} | {world_label(d.world) for d in spec.demos}
    )
    tuned_seeds = set(tuning.seeds) if tuning else set()
    tuned_worlds = set(tuning.worlds) if tuning else set()
    return {
        "seeds": list(seeds),
        "worlds": worlds,
        "held_out_seeds": [s for s in seeds if s not in tuned_seeds],
        "held_out_worlds": [w for w in worlds if w not in tuned_worlds],
    }


def _tuned_on(spec: Scenario) -> dict[str, Any] | None:
    tuning = TUNED_ON.get(spec.name)
    return tuning.to_dict() if tuning else None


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
    ablation: str | None = None  # what the method lacked ("none": nothing); None: no column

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
        row: dict[str, Any] = {"ablation": self.ablation} if self.ablation is not None else {}
        row |= {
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
    ablation: str | None = None,
) -> TestResult:
    """Drive ``policy`` through ``spec.runs`` jittered runs and score each.

    The starts depend on ``seed`` and the test's name only, so every ablation of one seed
    drives from the same starts.
    """
    world = _test_world(spec)
    rng = np.random.default_rng([seed, zlib.crc32(spec.name.encode())])
    result = TestResult(label, spec.name, ablation=ablation)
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
    groups: dict[tuple[str | None, str, str], list[TestResult]] = {}
    for seed_results in results:
        for result in seed_results:
            key = (result.ablation, result.policy, result.test)
            groups.setdefault(key, []).append(result)
    rows = []
    for (ablation, policy, test), parts in groups.items():
        pooled = TestResult(policy, test, [s for r in parts for s in r.scores], ablation=ablation)
        row = pooled.row()
        head = {"ablation": ablation} if ablation is not None else {}
        rows.append({**head, "policy": policy, "test": test, "seeds": len(parts), **row})
    return rows


def _ablated_policy(policy: FusionPolicy, ablation: str) -> FusionPolicy:
    """``policy`` as the tests of ``ablation`` drive it: "reflex-off" without the reflex."""
    if ablation != "reflex-off":
        return policy
    controller = dataclasses.replace(policy.controller, horizon=0.0)
    return dataclasses.replace(policy, controller=controller)


def run_scenario(
    name: str | Scenario,
    out: str | os.PathLike[str],
    *,
    seed: int = 0,
    method: str = "pf",
    n_particles: int = 1000,
    runs: int | None = None,
    coverage_margin: float | None = COVERAGE_MARGIN,
    ablations: Sequence[str] = (),
    held_out_maps: bool = False,
    progress: Callable[[int, int], None] | None = None,
) -> ScenarioResult:
    """Record, learn and test one scenario; writes demos, policies, figures and report.html.

    ``runs`` overrides every test's number of runs (for quick looks); ``coverage_margin`` is
    the estimator's (None: off); ``progress(done, total)`` is called after each demonstration
    and each test run. ``name`` is one of ``SCENARIOS`` or a ``Scenario`` of one's own (the
    demo is one). With ``held_out_maps`` the scenario's ``map_tours`` (shared maps no default
    was tuned in) are added as tests when found beside the clone, and noted as skipped
    otherwise. ``ablations`` (names of
    ``ABLATIONS``) learn and test the same demonstrations once more per ablation, from the
    same starts; the rows then carry an ``ablation`` column ("none" for the full method).
    results.json records ``tuned_on`` (``TUNED_ON``) and ``evaluated_on``.
    """
    spec = name if isinstance(name, Scenario) else scenario(name)
    variants = check_ablations(ablations)
    column = len(variants) > 1
    out = Path(out)
    for sub in ("demos", "policies", "figures"):
        (out / sub).mkdir(parents=True, exist_ok=True)
    tours, notes = map_tour_tests(spec.map_tours) if held_out_maps else ([], [])
    tests = [dataclasses.replace(t, runs=runs) if runs else t for t in (*spec.tests, *tours)]
    total = len(spec.demos) * (1 + len(variants) * sum(t.runs for t in tests))
    tick = Ticker(total, progress)

    demos: dict[str, Demonstration] = {}
    learned: dict[str, dict[str, FusionPolicy]] = {v: {} for v in variants}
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
        demos[demo_spec.label] = demo
        for variant in variants:
            params: dict[str, Any] = {
                "method": method,
                "n_particles": n_particles,
                "coverage_margin": coverage_margin,
            }
            params |= ABLATIONS[variant]
            estimator = FusionEstimator(
                primitives=list(spec.primitives), random_state=seed, **params
            ).fit([demo])
            policy = estimator.policy_
            folder = out / "policies" / (variant if variant != "none" else "")
            folder.mkdir(parents=True, exist_ok=True)
            policy.save(folder / f"{name}.json")
            learned[variant][demo_spec.label] = policy
            training.append(
                {
                    **({"ablation": variant} if column else {}),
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
    for variant in variants:
        for label, policy in learned[variant].items():
            driven = _ablated_policy(policy, variant)
            for test in tests:
                result = run_test(
                    driven, label, test, seed, on_run=tick, ablation=variant if column else None
                )
                results.append(result)
                rows.append(result.row())
                if variant != "none":
                    continue
                figure = plot_test(
                    result, test, out / "figures" / f"test-{slug(label)}-{slug(test.name)}.png"
                )
                figures.append((figure, f"{label}: {test.name}"))
    policies = learned["none"]

    tuned, evaluated = _tuned_on(spec), evaluated_on(spec, [seed], tests)
    report = HtmlReport(spec.title)
    report.paragraph(f"Primitives: {', '.join(spec.primitives)}. The paper's claim: {spec.claim}.")
    report.paragraph(_tuning_sentence(tuned, evaluated, notes))
    if column:
        report.paragraph(_ABLATION_NOTE)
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
                "tuned_on": tuned,
                "evaluated_on": evaluated,
                "ablations": variants,
                "notes": notes,
                "training": training,
                "tests": rows,
                "provenance": provenance(),
            },
            indent=2,
        )
        + "\n",
    )
    return ScenarioResult(spec, demos, policies, rows, training, page, results)


_ABLATION_NOTE = (
    "Ablations (the ablation column) learn from the same demonstrations and drive from the "
    "same starts: reflex-off drives without the Controller's reflex layer (horizon 0); "
    "coverage-off learns with coverage_margin None, holdout-off with holdout_margin None, "
    "least-squares with method lsq, min-steps-off with min_steps 0; none is the full method."
)


def _tuning_sentence(
    tuned: dict[str, Any] | None, evaluated: dict[str, Any], notes: Sequence[str]
) -> str:
    """One paragraph for a report: which seeds and worlds tuned, which evaluate."""
    if tuned is None:
        head = "No defaults were tuned on this scenario."
    else:
        head = (
            f"The defaults ({tuned['chose']}) were chosen on seeds "
            f"{', '.join(map(str, tuned['seeds']))} in {', '.join(tuned['worlds'])}."
        )
    seeds = evaluated["held_out_seeds"]
    worlds = evaluated["held_out_worlds"]
    body = (
        f" Held out (never used for tuning) here: seeds {', '.join(map(str, seeds)) or 'none'}; "
        f"worlds {', '.join(worlds) or 'none'}."
    )
    return head + body + "".join(f" {note.capitalize()}." for note in notes)


def run_scenario_seeds(
    name: str | Scenario,
    out: str | os.PathLike[str],
    seeds: Sequence[int],
    *,
    method: str = "pf",
    n_particles: int = 1000,
    runs: int | None = None,
    coverage_margin: float | None = COVERAGE_MARGIN,
    ablations: Sequence[str] = (),
    held_out_maps: bool = False,
    progress: Callable[[int, int], None] | None = None,
) -> SeedsResult:
    """``run_scenario`` once per seed (new demonstrations, filter and starts), pooled.

    Each seed's output goes to ``out/seed-<s>/``; ``out`` gets report.html and results.json
    with the pooled rows, so a claim reads "in k of n runs" over several demonstrations, not
    over the runs of one. ``ablations`` and ``held_out_maps`` as in ``run_scenario`` (pooled
    per ablation). ``name``
    is one of ``SCENARIOS`` or a ``Scenario`` (a subset of a scenario's tests, say).
    """
    spec = name if isinstance(name, Scenario) else scenario(name)
    seeds = list(dict.fromkeys(int(s) for s in seeds))
    if not seeds:
        raise ParameterError("seeds is empty; pass at least one seed, such as [0]")
    variants = check_ablations(ablations)
    out = Path(out)
    per_seed: list[ScenarioResult] = []
    for k, seed in enumerate(seeds):

        def seed_progress(done: int, total: int, k: int = k) -> None:
            if progress is not None:
                progress(k * total + done, len(seeds) * total)

        per_seed.append(
            run_scenario(
                spec,
                out / f"seed-{seed}",
                seed=seed,
                method=method,
                n_particles=n_particles,
                runs=runs,
                coverage_margin=coverage_margin,
                ablations=ablations,
                held_out_maps=held_out_maps,
                progress=seed_progress,
            )
        )
    rows = pooled_rows([r.results for r in per_seed])
    tours, notes = map_tour_tests(spec.map_tours) if held_out_maps else ([], [])
    tuned, evaluated = _tuned_on(spec), evaluated_on(spec, seeds, [*spec.tests, *tours])
    report = HtmlReport(f"{spec.title}, seeds {', '.join(map(str, seeds))}")
    report.paragraph(
        f"Primitives: {', '.join(spec.primitives)}. The paper's claim: "
        f"{spec.claim}. Every seed records its own demonstrations, learns its own "
        "policies and draws its own starts; the table pools the runs of all seeds."
    )
    report.paragraph(_tuning_sentence(tuned, evaluated, notes))
    if len(variants) > 1:
        report.paragraph(_ABLATION_NOTE)
    report.table(rows, caption=f"counts over the jittered runs of {len(seeds)} seeds")
    for seed, result in zip(seeds, per_seed):
        report.link(result.report, f"seed {seed}: demonstrations, policies, figures and table")
    page = report.write(out / "report.html")
    write_text(
        out / "results.json",
        json.dumps(
            {
                "scenario": spec.name,
                "seeds": seeds,
                "tuned_on": tuned,
                "evaluated_on": evaluated,
                "ablations": variants,
                "notes": notes,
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
