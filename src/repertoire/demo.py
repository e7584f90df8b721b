"""The end-to-end demo: demonstrate two styles, learn them, drive them in unseen worlds.

    $ repertoire demo --out runs/first

1. Scripted ``keep-left`` and ``keep-right`` teachers drive through ``two-corridors`` to the
   green target while every primitive's precondition and vote is recorded.
2. The particle filter learns one fusion policy per demonstration over the primitives of the
   paper's scenario 2 (avoid, attract, wander, wall-attract-left/right, sonar-avoid).
3. Each learned policy drives, 10 times from jittered starts per test, in worlds it never saw:
   the T-junction of ``corridor-floor`` from both sides ("straight or right", "straight or
   left"), the ``t-junction`` world and, when a real ROS map is given or found at
   ../shared/data/maps, the Willow Garage office from random free starts.
4. ``report.html`` holds the table of results and the paper-style figures; ``summary.json``
   the same figures as data.
"""

from __future__ import annotations

import datetime as _dt
import json
import logging
from collections.abc import Callable
from pathlib import Path
from typing import Any

from repertoire.errors import MapError
from repertoire.evaluation.plots import plot_run
from repertoire.evaluation.report import HtmlReport
from repertoire.evaluation.scenarios import (
    FLOOR_T_APPROACH,
    FLOOR_T_APPROACH_WEST,
    FLOOR_T_NORTH,
    SCENARIOS,
    T_JUNCTION,
    DemoSpec,
    TestSpec,
    plot_test,
    record_demonstration,
    run_test,
    slug,
)
from repertoire.files import provenance, write_text
from repertoire.learning.fusion_pf import FusionEstimator
from repertoire.world.worlds import load_world

log = logging.getLogger(__name__)

REAL_MAP = Path("maps") / "willow_garage" / "willow-full-0.05.yaml"
PRIMITIVES = SCENARIOS["scenario2"].primitives
DEMOS = (DemoSpec("keep-left", "keep-left", "two-corridors", (2.0, 5.0, 0.0), (18.0, 5.0)),
         DemoSpec("keep-right", "keep-right", "two-corridors", (2.0, 5.0, 0.0), (18.0, 5.0)))


def find_shared_map() -> Path | None:
    """The shared Willow Garage map when ../shared/data sits beside the working folder or repo."""
    here = Path(__file__).resolve()
    for base in (Path.cwd().parent, here.parents[3] if len(here.parents) > 3 else None):
        if base is not None and (base / "shared" / "data" / REAL_MAP).is_file():
            return base / "shared" / "data" / REAL_MAP
    return None


def demo_tests(real_map: Path | None, runs: int) -> list[TestSpec]:
    """The drives every learned policy is put through."""
    tests = [
        TestSpec("floor T-junction (straight or right)", "corridor-floor", FLOOR_T_APPROACH,
                 300, runs=runs, junction=FLOOR_T_NORTH),
        TestSpec("floor T-junction (straight or left)", "corridor-floor", FLOOR_T_APPROACH_WEST,
                 300, runs=runs, junction=FLOOR_T_NORTH),
        TestSpec("t-junction (left or right)", "t-junction", (8.0, 1.5, 1.5708), 450, runs=runs,
                 junction=T_JUNCTION),
    ]
    if real_map is not None:
        tests.append(TestSpec("Willow Garage tour", str(real_map), None, 800, runs=runs))
    return tests


def run_demo(out: Path | None = None, seed: int = 0, steps: int = 2500,
             real_map: Path | None = None, runs: int = 10,
             progress: Callable[[int, int], None] | None = None) -> dict[str, Any]:
    """Run the demo pipeline into ``out`` and return its summary."""
    out = Path(out) if out else Path("runs") / _dt.datetime.now().strftime("%Y%m%d-%H%M%S")
    out.mkdir(parents=True, exist_ok=True)
    real = real_map if real_map is not None else find_shared_map()
    if real is not None:
        try:
            load_world(str(real))
        except MapError as err:
            log.warning("skipping the real map: %s", err)
            real = None
    tests = demo_tests(real, runs)
    total = len(DEMOS) * (1 + runs * len(tests))
    done = 0
    summary: dict[str, Any] = {"output": str(out), "seed": seed, "real_map": str(real) if real
                               else None, "demonstrations": {}, "tests": [], **provenance()}
    report = HtmlReport("repertoire demo: learning keep-left and keep-right by demonstration")
    report.paragraph(
        "Two scripted teachers drive through two-corridors; a particle filter learns one fusion "
        f"policy per demonstration over {', '.join(PRIMITIVES)}; the learned policies then "
        "drive in worlds they never saw." + (f" Real map: {real}." if real else
                                             " No real map was given or found."))

    def tick() -> None:
        nonlocal done
        done += 1
        if progress is not None:
            progress(done, total)

    policies = {}
    report.heading("Demonstrations")
    for k, spec in enumerate(DEMOS):
        spec = DemoSpec(spec.label, spec.teacher, spec.world, spec.start, spec.goal, steps)
        demo = record_demonstration(spec, PRIMITIVES, seed=seed + k)
        demo.write(out / f"demo-{spec.label}.parquet")
        estimator = FusionEstimator(primitives=list(PRIMITIVES), random_state=seed).fit([demo])
        policies[spec.label] = estimator.policy_
        estimator.policy_.save(out / f"policy-{spec.label}.json")
        figure = plot_run(demo, load_world(spec.world).grid, out / f"demo-{spec.label}.png",
                          targets=[spec.goal] if spec.goal else [],
                          title=f"demonstration: {spec.label} teacher in {spec.world}")
        report.figure(figure, f"{spec.label} demonstration ({len(demo)} steps)")
        summary["demonstrations"][spec.label] = {
            "rows": len(demo), "contexts": len(estimator.contexts_),
            "agreement": round(estimator.score(demo), 4)}
        tick()
    report.table([{"demonstration": k, **v} for k, v in summary["demonstrations"].items()],
                 caption="agreement: mean cosine of the learned fused direction and the "
                         "teacher's command on the demonstration")

    report.heading("The learned policies in unseen worlds")
    figures = []
    for label, policy in policies.items():
        for test in tests:
            result = run_test(policy, label, test, seed, on_run=tick)
            summary["tests"].append(result.row())
            name = f"run-{slug(label)}-{slug(test.name)}.png"
            figures.append((plot_test(result, test, out / name),
                            f"{label}: {test.name}"))
    report.table(summary["tests"], caption="counts over jittered runs")
    for figure, caption in figures:
        report.figure(figure, caption)
    summary["report"] = str(report.write(out / "report.html"))
    write_text(out / "summary.json", json.dumps(summary, indent=2) + "\n")
    return summary
