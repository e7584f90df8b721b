"""Render a table of the README's "Measured results" from results files.

The README's result tables are this script's output, not pasted by hand. After
`repertoire experiment NAME --out runs/NAME` (seeds as the README states), run

    python docs/readme_tables.py NAME runs/NAME/results.json

with NAME one of scenario1, scenario2, scenario3, and replace the table under `### NAME`
with what it prints. The programs paper's tables take one results file per row (a seed, a
fixture, photos of one's own):

    python docs/readme_tables.py sort runs/sort-s0/results.json runs/sort-s1/results.json ...
    python docs/readme_tables.py status-check runs/status-door-s0/results.json ...
    python docs/readme_tables.py vision runs/vision-accuracy.json

(`vision` reads what `benchmarks/check_vision_accuracy.py --out` writes). Scenario rows keep
the order of the results' `tests` (pooled over seeds for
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


def _of(part: dict, key: str, total: str) -> str:
    return f"{part[key]}/{part[total]}"


def sort_row(results: dict) -> list[str]:
    s = results["summary"]
    photos = ", ".join(f"{k}={v.removeprefix('skimage:')}" for k, v in s["photos"].items())
    planned = s.get("planned") or {}
    return [
        str(s["seed"]),
        photos,
        str(s["taught_pauses"]),
        _of(s["precise"], "sorted", "runs"),
        _of(s["rough"], "sorted", "runs"),
        f"{s['precise']['recognised'] + s['rough']['recognised']}/"
        f"{s['precise']['trials'] + s['rough']['trials']}",
        "yes" if planned.get("done") else "no",
        cell(planned.get("locate_error_mm")),
    ]


def status_row(results: dict) -> list[str]:
    s = results["summary"]
    return [
        str(s["seed"]),
        s["fixture"],
        str(s["taught_pauses"]),
        _of(s, "correct", "runs"),
        _of(s["open"], "correct", "runs"),
        _of(s["closed"], "correct", "runs"),
        cell(s["stop_offset_m"]["max"]),
    ]


def vision_rows(results: dict) -> list[list[str]]:
    rows = []
    for room in results["rooms"]:
        seg, rec = room["segmentation"], room["recognition"]
        noisy = room.get("segmentation_noisy") or {}
        rows.append(
            [
                str(room["room"]),
                room["role"],
                cell(seg["median_iou"]),
                cell(seg["min_iou"]),
                cell(noisy.get("median_iou")),
                cell(noisy.get("min_iou")),
                f"{rec['found']}/{rec['own_views']}",
                f"{rec['false_accepts']}/{rec['other_checks']}",
                ", ".join(f"{m['object']} {m['kind']} ({m['inliers']})" for m in room["misses"])
                or "-",
            ]
        )
    return rows


HEADERS = {
    "sort": [
        "seed",
        "photos",
        "taught pauses",
        "precise: runs sorted",
        "rough: runs sorted",
        "recognised",
        "planned request done",
        "LOCATE_OBJECT error [mm]",
    ],
    "status-check": [
        "seed",
        "fixture",
        "taught pauses",
        "correct",
        "open correct",
        "closed correct",
        "MOVE_TO stop off [m]",
    ],
    "vision": [
        "room",
        "role",
        "median IoU",
        "min IoU",
        "median IoU, noise 3",
        "min IoU, noise 3",
        "own object found",
        "other object accepted",
        "misses (inliers)",
    ],
}


def many(name: str, paths: list[str]) -> str:
    files = [json.loads(Path(p).read_text()) for p in paths]
    if name == "vision":
        body = [row for f in files for row in vision_rows(f)]
    else:
        body = [(sort_row if name == "sort" else status_row)(f) for f in files]
    columns = HEADERS[name]
    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    lines += ["| " + " | ".join(row) + " |" for row in body]
    return "\n".join(lines)


def main(argv: list[str]) -> int:
    names = [*COLUMNS, *HEADERS]
    if len(argv) < 2 or argv[0] not in names or (argv[0] in COLUMNS and len(argv) != 2):
        print(
            f"usage: python docs/readme_tables.py {{{','.join(names)}}} RESULTS_JSON...",
            file=sys.stderr,
        )
        return 2
    if argv[0] in HEADERS:
        print(many(argv[0], argv[1:]))
    else:
        print(table(argv[0], json.loads(Path(argv[1]).read_text())))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
