"""Scenario 1's floor tour to the goal with a long budget: who reaches it, where the time goes.

    $ python benchmarks/check_goal_tour.py                          # 4 policies x 10 runs, 600 s
    $ python benchmarks/check_goal_tour.py --policies center --runs 3 --seconds 300 --seed 1
    $ python benchmarks/check_goal_tour.py --out runs/goal-tour.json --figures runs/goal-tour

Prints one JSON line (per policy: reached goal, times to goal, collisions, where time went).
Learns scenario 1's policies exactly as ``run_scenario`` does (``record_demonstration`` with
seed + k, ``FusionEstimator`` with ``random_state=seed``, 1000 particles) and drives each with
``run_test`` on scenario 1's "floor tour to the goal" spec, only with ``--seconds`` of budget,
so the jittered starts and run seeds are scenario 1's. Per run it records:

- ``reached_goal``, ``time_to_goal_s`` (None when not reached), ``collisions``;
- ``time_in_region_s``: seconds in each part of corridor-floor (west/north/south/east corridor,
  cross corridor, rooms), the coarse picture of where a policy loops;
- ``cell_revisits``: how often the robot came back to a 2 m cell it had left at least 30 s
  before (a loop, or a shuttle), and ``stalled_s``: seconds it moved under 0.05 m/s;
- ``doors_entered``: how many times it drove into a room.

``--figures DIR`` draws the paths of the first ``--plot-runs`` runs of each policy on the map.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import time
from pathlib import Path
from typing import Any

import numpy as np

from repertoire.behaviors.policy import FusionPolicy
from repertoire.demonstration.dataset import Demonstration
from repertoire.evaluation.scenarios import record_demonstration, run_test, scenario, slug
from repertoire.learning.coverage import COVERAGE_MARGIN
from repertoire.learning.fusion_estimator import FusionEstimator

TEST = "floor tour to the goal"
CELL = 2.0  # [m] side of the revisit cells
AWAY = 30.0  # [s] away from a cell before coming back counts as a revisit
STALL_SPEED = 0.05  # [m/s]
# corridor-floor's corridors (worlds.corridor_floor), checked in this order; the rest is rooms
REGIONS = {
    "west corridor": (5.0, 5.0, 7.0, 20.0),
    "east corridor": (33.0, 5.0, 35.0, 20.0),
    "north corridor": (7.0, 18.0, 33.0, 20.0),
    "south corridor": (7.0, 5.0, 33.0, 7.0),
    "cross corridor": (19.0, 7.0, 21.0, 18.0),
}


def learn_policies(seed: int, labels: list[str] | None) -> dict[str, FusionPolicy]:
    """Scenario 1's policies, learned as ``run_scenario`` learns them (same seeds)."""
    spec = scenario("scenario1")
    policies = {}
    for k, demo_spec in enumerate(spec.demos):
        if labels and demo_spec.label not in labels:
            continue
        demo = record_demonstration(demo_spec, spec.primitives, seed=seed + k)
        estimator = FusionEstimator(
            primitives=list(spec.primitives),
            method="pf",
            n_particles=1000,
            coverage_margin=COVERAGE_MARGIN,
            random_state=seed,
        ).fit([demo])
        policies[demo_spec.label] = estimator.policy_
    return policies


def region_of(xy: np.ndarray) -> np.ndarray:
    """Name of the corridor-floor region of each position (T, 2)."""
    names = np.full(len(xy), "rooms", dtype=object)
    assigned = np.zeros(len(xy), dtype=bool)
    for name, (x0, y0, x1, y1) in REGIONS.items():
        inside = (xy[:, 0] >= x0) & (xy[:, 0] <= x1) & (xy[:, 1] >= y0) & (xy[:, 1] <= y1)
        names[inside & ~assigned] = name
        assigned |= inside
    return names


def time_use(demo: Demonstration, dt: float) -> dict[str, Any]:
    """Where the run spent its time: regions, revisits of 2 m cells, stalls, rooms entered."""
    poses = demo.poses()
    regions = region_of(poses[:, :2])
    per_region = {name: round(float(np.sum(regions == name)) * dt, 1) for name in REGIONS}
    per_region["rooms"] = round(float(np.sum(regions == "rooms")) * dt, 1)
    cells = np.floor(poses[:, :2] / CELL).astype(int)
    last_seen: dict[tuple[int, int], int] = {}
    revisits = 0
    for k, cell in enumerate(map(tuple, cells)):
        before = last_seen.get(cell)
        if before is not None and (k - before) * dt > AWAY:
            revisits += 1
        last_seen[cell] = k
    speed = np.hypot(*np.diff(poses[:, :2], axis=0).T) / dt if len(poses) > 1 else np.zeros(0)
    rooms = regions == "rooms"
    return {
        "time_in_region_s": per_region,
        "cell_revisits": revisits,
        "stalled_s": round(float(np.sum(speed < STALL_SPEED)) * dt, 1),
        "doors_entered": int(np.sum(rooms[1:] & ~rooms[:-1])),
    }


def plot_paths(demos: list[Demonstration], label: str, out: Path) -> Path:
    """The paths of ``demos`` over corridor-floor, one colour each, goal and starts marked."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from repertoire.evaluation.plots import draw_map
    from repertoire.world.worlds import load_world

    world = load_world("corridor-floor")
    fig, ax = plt.subplots(figsize=(9, 6), dpi=110)
    draw_map(ax, world.grid)
    for k, demo in enumerate(demos):
        poses = demo.poses()
        ax.plot(poses[:, 0], poses[:, 1], lw=1.0, alpha=0.8, label=f"run {k}")
        ax.plot(*poses[-1, :2], marker="x", color="black", ms=6)
    for target in world.targets:
        ax.plot(target.x, target.y, marker="o", color="limegreen", ms=10, label="goal")
    ax.set_title(f"{label}: {TEST} (x: where each run ended)")
    ax.legend(loc="upper left", fontsize=7, ncol=2)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out)
    plt.close(fig)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--policies", default="keep-right,center,keep-left,slalom")
    parser.add_argument("--runs", type=int, default=10)
    parser.add_argument("--seconds", type=float, default=600.0, help="simulated budget per run")
    parser.add_argument("--seed", type=int, default=0, help="demonstrations, filter and starts")
    parser.add_argument("--out", type=Path, help="write the results JSON here")
    parser.add_argument("--figures", type=Path, help="draw the first runs' paths into this dir")
    parser.add_argument("--plot-runs", type=int, default=4)
    args = parser.parse_args()
    labels = [p.strip() for p in args.policies.split(",") if p.strip()]
    spec = next(t for t in scenario("scenario1").tests if t.name == TEST)
    dt = 0.1  # DiffDriveRobot's default control period (10 Hz), which run_test uses
    spec = dataclasses.replace(spec, steps=round(args.seconds / dt), runs=args.runs)

    started = time.perf_counter()
    policies = learn_policies(args.seed, labels)
    learned = time.perf_counter()
    results: dict[str, Any] = {}
    for label, policy in policies.items():
        result = run_test(policy, label, spec, args.seed)
        runs = []
        for score, demo in zip(result.scores, result.demos):
            reached = bool(score["reached_goal"])
            runs.append(
                {
                    "reached_goal": reached,
                    "time_to_goal_s": round(len(demo) * dt, 1) if reached else None,
                    "collisions": score["collisions"],
                    "final_goal_distance_m": score["final_goal_distance_m"],
                    **time_use(demo, dt),
                }
            )
        times = [r["time_to_goal_s"] for r in runs if r["time_to_goal_s"] is not None]
        results[label] = {
            "reached_goal": sum(r["reached_goal"] for r in runs),
            "runs": len(runs),
            "median_time_to_goal_s": float(np.median(times)) if times else None,
            "max_time_to_goal_s": max(times) if times else None,
            "runs_with_collision": sum(1 for r in runs if r["collisions"]),
            "per_run": runs,
        }
        if args.figures is not None:
            plot_paths(
                result.demos[: args.plot_runs],
                label,
                args.figures / f"goal-tour-{slug(label)}-seed{args.seed}.png",
            )
    summary = {
        "test": TEST,
        "seed": args.seed,
        "seconds": args.seconds,
        "learn_s": round(learned - started, 1),
        "drive_s": round(time.perf_counter() - learned, 1),
        "policies": {
            label: {k: v for k, v in r.items() if k != "per_run"} for label, r in results.items()
        },
    }
    if args.out is not None:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps({**summary, "results": results}, indent=2) + "\n")
    print(json.dumps(summary))


if __name__ == "__main__":
    main()
