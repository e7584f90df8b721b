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

import dataclasses
import datetime as _dt
import json
import logging
from collections.abc import Callable
from pathlib import Path
from typing import Any

from repertoire.errors import MapError
from repertoire.evaluation.scenarios import (
    FLOOR_T_APPROACH,
    FLOOR_T_APPROACH_WEST,
    FLOOR_T_NORTH,
    SCENARIOS,
    T_JUNCTION,
    DemoSpec,
    Scenario,
    TestSpec,
    run_scenario,
)
from repertoire.files import Outputs, provenance, write_text
from repertoire.world.worlds import load_world

log = logging.getLogger(__name__)

REAL_MAP = Path("maps") / "willow_garage" / "willow-full-0.05.yaml"
PRIMITIVES = SCENARIOS["scenario2"].primitives
DEMOS = (
    DemoSpec("keep-left", "keep-left", "two-corridors", (2.0, 5.0, 0.0), (18.0, 5.0)),
    DemoSpec("keep-right", "keep-right", "two-corridors", (2.0, 5.0, 0.0), (18.0, 5.0)),
)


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
        TestSpec(
            "floor T-junction (straight or right)",
            "corridor-floor",
            FLOOR_T_APPROACH,
            300,
            runs=runs,
            junction=FLOOR_T_NORTH,
        ),
        TestSpec(
            "floor T-junction (straight or left)",
            "corridor-floor",
            FLOOR_T_APPROACH_WEST,
            300,
            runs=runs,
            junction=FLOOR_T_NORTH,
        ),
        TestSpec(
            "t-junction (left or right)",
            "t-junction",
            (8.0, 1.5, 1.5708),
            450,
            runs=runs,
            junction=T_JUNCTION,
        ),
    ]
    if real_map is not None:
        tests.append(TestSpec("Willow Garage tour", str(real_map), None, 800, runs=runs))
    return tests


def demo_scenario(real_map: Path | None, steps: int, runs: int) -> Scenario:
    """The demo as a scenario: two styles demonstrated in two-corridors, tested elsewhere."""
    where = f"; real map: {real_map}" if real_map else "; no real map was given or found"
    return Scenario(
        "demo",
        "repertoire demo: learning keep-left and keep-right by demonstration",
        PRIMITIVES,
        tuple(dataclasses.replace(d, steps=steps) for d in DEMOS),
        tuple(demo_tests(real_map, runs)),
        "a learned policy keeps its teacher's side and takes its side's way at junctions in "
        f"worlds it never saw{where}",
    )


def run_demo(
    out: Path | None = None,
    seed: int = 0,
    steps: int = 2500,
    real_map: Path | None = None,
    runs: int = 10,
    progress: Callable[[int, int], None] | None = None,
) -> dict[str, Any]:
    """Run the demo pipeline into ``out`` and return its summary (also ``summary.json``).

    ``out`` appears whole at the end (the run fills a staging folder beside it), or not at
    all when the run fails. A ``real_map`` given on purpose must load (a bad one raises
    ``MapError``); only the map found beside the clone is skipped, with a warning, when bad.
    """
    out = Path(out) if out else Path("runs") / _dt.datetime.now().strftime("%Y%m%d-%H%M%S")
    if real_map is not None:
        load_world(str(real_map))
        real: Path | None = real_map
    else:
        real = find_shared_map()
        if real is not None:
            try:
                load_world(str(real))
            except MapError as err:
                log.warning("skipping the shared map: %s", err)
                real = None
    with Outputs() as outputs:
        staged = outputs.folder(out)
        result = run_scenario(
            demo_scenario(real, steps, runs), staged, seed=seed, progress=progress
        )
        summary: dict[str, Any] = {
            "output": str(out),
            "seed": seed,
            "real_map": str(real) if real else None,
            "demonstrations": {
                row["demonstration"]: {
                    "rows": row["rows"],
                    "contexts": row["contexts"],
                    "agreement": round(float(row["agreement"]), 4),
                }
                for row in result.training
            },
            "tests": result.rows,
            **provenance(),
            "report": str(out / result.report.relative_to(staged)),
        }
        write_text(staged / "summary.json", json.dumps(summary, indent=2) + "\n")
    return summary
