"""The end-to-end demo: a teacher demonstrates, a fusion policy drives elsewhere, a report.

    $ repertoire demo --out runs/first

1. A scripted ``keep-right`` teacher drives through ``two-corridors`` to the green target while
   every primitive's precondition and vote is recorded (the demonstration).
2. A hand-written fusion policy drives the robot in ``corridor-floor``, a world it has never
   seen, to its target; and, when a real ROS map is given or found at ../shared/data/maps, it
   drives there too.
3. Plots of every run and ``summary.json`` land in the output folder.

Learning the fusion weights from the demonstration replaces step 2's hand-written policy once the
particle-filter learner exists.
"""

from __future__ import annotations

import datetime as _dt
import json
import logging
from pathlib import Path
from typing import Any

from repertoire.behaviors.fusion import FusionPolicy, hand_tuned_policy
from repertoire.demonstration.record import Recorder, Run, navigation_repertoire
from repertoire.demonstration.teachers import make_teacher
from repertoire.errors import MapError
from repertoire.evaluation.plots import plot_run
from repertoire.files import provenance, write_text
from repertoire.world.mobile import DiffDriveRobot
from repertoire.world.worlds import World, load_world

log = logging.getLogger(__name__)

REAL_MAP = Path("maps") / "willow_garage" / "willow-full-0.05.yaml"


def find_shared_map() -> Path | None:
    """The shared Willow Garage map when ../shared/data sits beside the working folder or repo."""
    here = Path(__file__).resolve()
    for base in (Path.cwd().parent, here.parents[3] if len(here.parents) > 3 else None):
        if base is not None and (base / "shared" / "data" / REAL_MAP).is_file():
            return base / "shared" / "data" / REAL_MAP
    return None


def _drive(world: World, source: Any, *, label: str, seed: int, steps: int,
           repertoire: list | None = None) -> Run:
    robot = DiffDriveRobot(world, sensor_noise=0.01)
    recorder = Recorder(robot, repertoire or navigation_repertoire())
    return recorder.record(source, steps=steps, seed=seed,
                           start=world.start,
                           meta={"teacher": label})


def run_demo(out: Path | None = None, seed: int = 0, steps: int = 2500,
             real_map: Path | None = None) -> dict[str, Any]:
    """Run the demo pipeline into ``out`` and return its summary."""
    out = Path(out) if out else Path("runs") / _dt.datetime.now().strftime("%Y%m%d-%H%M%S")
    out.mkdir(parents=True, exist_ok=True)
    summary: dict[str, Any] = {"output": str(out), "seed": seed, "runs": {}, **provenance()}

    # 1. demonstration
    teaching = load_world("two-corridors")
    demo_run = _drive(teaching, make_teacher("keep-right"), label="keep-right", seed=seed,
                      steps=steps)
    demo_run.demonstration.write(out / "demonstration.parquet")
    plot_run(demo_run.demonstration, teaching.grid, out / "demonstration.png",
             targets=[(t.x, t.y) for t in teaching.targets],
             title="demonstration: keep-right teacher in two-corridors")
    summary["runs"]["demonstration"] = {"world": teaching.name, "teacher": "keep-right",
                                        **demo_run.summary()}

    # 2. a fusion policy in worlds it has never seen
    policy = hand_tuned_policy()
    policy.save(out / "policy.json")
    policy = FusionPolicy.load(out / "policy.json")
    # The goal sits in the cross corridor behind the north T-junction, where a policy that
    # keeps right turns; the floor's own target needs a tour of the whole loop.
    floor = load_world("corridor-floor").with_goal(20.0, 13.0)
    worlds: list[tuple[str, World]] = [("corridor-floor", floor)]
    real = real_map if real_map is not None else find_shared_map()
    if real is not None:
        try:
            worlds.append(("real-map", load_world(str(real))))
            summary["real_map"] = str(real)
        except MapError as err:
            log.warning("skipping the real map: %s", err)
    for key, world in worlds:  # a real map has no default start: one is drawn from the seed
        run = _drive(world, policy, label="hand-tuned fusion", seed=seed, steps=steps,
                     repertoire=list(policy.primitives))
        run.demonstration.write(out / f"policy-{key}.parquet")
        plot_run(run.demonstration, world.grid, out / f"policy-{key}.png",
                 targets=[(t.x, t.y) for t in world.targets],
                 title=f"hand-tuned fusion policy in {world.name}")
        summary["runs"][f"policy-{key}"] = {"world": world.name, "source": world.source,
                                            **run.summary()}
    write_text(out / "summary.json", json.dumps(summary, indent=2) + "\n")
    return summary

