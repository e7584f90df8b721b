"""Record many seeds of each manipulator task and check that none misbehaves.

    $ python benchmarks/check_manip_seeds.py                   # 50 seeds of door, window, household
    $ python benchmarks/check_manip_seeds.py --tasks door --seeds 10 --first 100

Prints one line per recording (task, seed, door angle, wiped fraction, max |force| and |torque|
of the wrist wrench, simulated seconds, labels as recorded) and a final JSON line with the
worst values per task; ``--out FILE`` writes it with the provenance, for the results table.
Exits 1 when a recording breaks a check: a door (or household) that is not opened beyond 1 rad,
a window (or household) wiped 0.6 or less, a non-finite wrench, a force of 500 N or more, or a
label sequence other than the paper's.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

from repertoire.behaviors.constraints import SEQUENCES
from repertoire.demonstration.record_manip import ManipLog, Recorder, steps_for
from repertoire.demonstration.teachers import make_teacher
from repertoire.files import provenance, write_text
from repertoire.world.manipulator.robot import MobileManipulator


def failures(task: str, run: object) -> list[str]:
    """The checks this run breaks, as short phrases."""
    bad = []
    if run.labels != list(SEQUENCES[task]):
        bad.append(f"labels {run.labels}")
    if not run.finite:
        bad.append("non-finite wrench")
    if not run.max_force < 500.0:
        bad.append(f"force {run.max_force:.0f} N")
    if task in ("door", "household") and not run.door_angle > 1.0:
        bad.append(f"door {run.door_angle:.2f} rad")
    if task in ("window", "household") and not run.wiped > 0.6:
        bad.append(f"wiped {run.wiped:.2f}")
    return bad


def main(argv: list[str] | None = None) -> int:
    """Run the seeds, print the table and the summary, return the exit code."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tasks", default="door,window,household")
    parser.add_argument("--seeds", type=int, default=50)
    parser.add_argument("--first", type=int, default=0, help="first seed")
    parser.add_argument("--out", type=Path, help="results JSON file (the summary, provenance)")
    args = parser.parse_args(argv)
    summary: dict[str, dict[str, float]] = {}
    broken = 0
    print(
        f"{'task':10s} {'seed':>4s} {'door_rad':>8s} {'wiped':>6s} {'max_F_N':>8s} "
        f"{'max_T_Nm':>8s} {'sim_s':>6s}  status"
    )
    for task in args.tasks.split(","):
        robot = MobileManipulator(task, seed=args.first)
        recorder, steps = Recorder(robot, ManipLog()), steps_for(robot, 240.0)
        rows = []
        start = time.perf_counter()
        for seed in range(args.first, args.first + args.seeds):
            run = recorder.record(make_teacher(task, seed=seed), seed=seed, steps=steps)
            bad = failures(task, run)
            broken += bool(bad)
            rows.append(run)
            print(
                f"{task:10s} {seed:4d} {run.door_angle:8.3f} {run.wiped:6.3f} "
                f"{run.max_force:8.1f} {run.max_torque:8.2f} {run.seconds:6.1f}  "
                f"{'; '.join(bad) or 'ok'}",
                flush=True,
            )
        wall = time.perf_counter() - start
        summary[task] = {
            "runs": len(rows),
            "min_door_angle": round(min(r.door_angle for r in rows), 3),
            "max_door_angle": round(max(r.door_angle for r in rows), 3),
            "min_wiped": round(min(r.wiped for r in rows), 3),
            "max_force_N": round(max(r.max_force for r in rows), 1),
            "max_torque_Nm": round(max(r.max_torque for r in rows), 2),
            "all_finite": all(r.finite and math.isfinite(r.max_force) for r in rows),
            "real_time_factor": round(sum(r.seconds for r in rows) / wall, 1),
        }
    print(json.dumps({"broken": broken, "tasks": summary}))
    if args.out:
        seeds = {"first": args.first, "count": args.seeds}
        found = {"broken": broken, "seeds": seeds, "tasks": summary, "provenance": provenance()}
        write_text(args.out, json.dumps(found, indent=1) + "\n")
    return 1 if broken else 0


if __name__ == "__main__":
    sys.exit(main())
