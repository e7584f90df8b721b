"""Plan every shared PDDL problem: plan length, cost against the reference plan, and time.

    $ python benchmarks/bench_planning.py                      # ../shared/data/pddl, planner auto
    $ python benchmarks/bench_planning.py --planner pyperplan --data path/to/pddl

Prints one JSON line. For each problem (``domain/problem``) in the data folder, in sorted order:
the planner that ran, the plan's length and cost, the reference cost (the ``; cost = N`` line of
the ``.plan`` beside the problem, when there is one), the cost ratio (ours / reference: below 1
when the reference plan is not optimal) and the seconds of ``solve`` (building the
unified-planning problem, planning, validating). Reading the PDDL is timed apart. A problem the
planner cannot handle gets an ``error`` instead.

The reference timing, measured in the same process, is the median of ``--repeats`` solves of
``blocksworld/problem-1`` (two blocks: mostly the cost of starting Fast Downward), so
``seconds_ratio`` compares machines and runs.
"""

from __future__ import annotations

import argparse
import json
import platform
import re
import statistics
import sys
import time
from pathlib import Path

from repertoire.programs.pddl import read_problem
from repertoire.programs.planner import PLANNERS, solve
from repertoire.programs.strips import PlanningError

DEFAULT_DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "pddl"
REFERENCE = ("blocksworld", "problem-1")


def reference_cost(problem_file: Path) -> float | None:
    """The cost stated in the ``.plan`` beside a problem (``; cost = 102 (general cost)``)."""
    plan = problem_file.with_suffix(".plan")
    if not plan.is_file():
        return None
    found = re.search(r";\s*cost\s*=\s*([\d.]+)", plan.read_text())
    return float(found.group(1)) if found else None


def problems(data: Path) -> list[tuple[str, Path, Path]]:
    """``(domain/problem, problem file, domain file)`` for every problem in the data folder."""
    out = []
    for domain_file in sorted(data.glob("*/domain.pddl")):
        for problem_file in sorted(domain_file.parent.glob("*.pddl")):
            if problem_file.name != "domain.pddl":
                name = f"{domain_file.parent.name}/{problem_file.stem}"
                out.append((name, problem_file, domain_file))
    return out


def bench_one(problem_file: Path, domain_file: Path, planner: str, timeout: float) -> dict:
    """One problem: read it, plan it, compare with the reference cost."""
    began = time.perf_counter()
    problem = read_problem(problem_file, domain_file)
    read_s = time.perf_counter() - began
    try:
        result = solve(problem, planner=planner, timeout=timeout)
    except PlanningError as exc:
        return {"error": str(exc), "read_s": round(read_s, 3)}
    ref = reference_cost(problem_file)
    return {
        "planner": result.planner,
        "length": len(result.steps),
        "cost": result.cost,
        "reference_cost": ref,
        "cost_ratio": round(result.cost / ref, 3) if ref else None,
        "valid": result.valid,
        "seconds": round(result.seconds, 3),
        "read_s": round(read_s, 3),
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", type=Path, default=DEFAULT_DATA, help="folder of domain folders")
    parser.add_argument("--planner", choices=PLANNERS, default="auto")
    parser.add_argument("--timeout", type=float, default=10.0, help="seconds per problem")
    parser.add_argument("--repeats", type=int, default=3, help="solves of the reference problem")
    args = parser.parse_args(argv)
    found = problems(args.data) if args.data.is_dir() else []
    if not found:
        print(
            f"skipped: no PDDL problems under {args.data}; the shared data is expected at "
            "../shared/data/pddl beside the repository (or pass --data DIR)",
            file=sys.stderr,
        )
        return 2
    ref_dir = args.data / REFERENCE[0]
    ref_problem = read_problem(ref_dir / f"{REFERENCE[1]}.pddl", ref_dir / "domain.pddl")
    solve(ref_problem, planner=args.planner)  # warm-up: imports, first engine start
    ref_s = statistics.median(
        solve(ref_problem, planner=args.planner).seconds for _ in range(max(1, args.repeats))
    )
    results = {}
    for name, problem_file, domain_file in found:
        row = bench_one(problem_file, domain_file, args.planner, args.timeout)
        if "seconds" in row:
            row["seconds_ratio"] = round(row["seconds"] / ref_s, 2)
        results[name] = row
    import unified_planning

    solved = [r for r in results.values() if "seconds" in r]
    report = {
        "planner": args.planner,
        "problems": results,
        "solved": len(solved),
        "total": len(results),
        "all_valid": all(r["valid"] for r in solved),
        "max_seconds": max((r["seconds"] for r in solved), default=None),
        "reference": {"problem": "/".join(REFERENCE), "seconds": round(ref_s, 3)},
        "data": str(args.data),
        "unified_planning_version": unified_planning.__version__,
        "python_version": platform.python_version(),
    }
    print(json.dumps(report))
    return 0


if __name__ == "__main__":
    sys.exit(main())
