"""Render a scenario's table of the README's "Measured results" from its results.json.

The README's scenario tables are this script's output, not pasted by hand. After
`repertoire experiment NAME --out runs/NAME` (seeds as the README states), run

    python docs/readme_tables.py NAME runs/NAME/results.json

with NAME one of scenario1, scenario2, scenario3, and replace the table under `### NAME`
with what it prints. Rows keep the order of the results' `tests` (pooled over seeds for
scenario 2 and 3); cells are written as the experiments print them
(`evaluation.report.cell`): floats to 3 decimals, a missing value as `-`.
"""

import json
import sys
from pathlib import Path

from repertoire.evaluation.report import cell  # the experiments' own cell format

COMMON = ["policy", "test"]
TURNS = ["turn_left", "turn_right", "turn_straight"]
COLUMNS = {
    "scenario1": [
        *COMMON,
        "runs",
        "runs_with_collision",
        "median_offset_m",
        "reached_goal",
        "pulls_toward_goal",
        "goal_seen_runs",
        "pulls_off_wall_vs_no_goal",
        "median_pull_m",
        "median_clearance_at_detection_m",
    ],
    "scenario2": [*COMMON, "seeds", "runs", "runs_with_collision", *TURNS, "median_offset_m"],
    "scenario3": [
        *COMMON,
        "seeds",
        "runs",
        "runs_with_collision",
        *TURNS,
        "first_turn_left",
        "first_turn_right",
        "median_offset_m",
    ],
}


def table(name: str, results: dict) -> str:
    columns = COLUMNS[name]
    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    for row in results["tests"]:
        lines.append("| " + " | ".join(cell(row.get(c)) for c in columns) + " |")
    return "\n".join(lines)


def main(argv: list[str]) -> int:
    if len(argv) != 2 or argv[0] not in COLUMNS:
        print(
            f"usage: python docs/readme_tables.py {{{','.join(COLUMNS)}}} RESULTS_JSON",
            file=sys.stderr,
        )
        return 2
    print(table(argv[0], json.loads(Path(argv[1]).read_text())))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
