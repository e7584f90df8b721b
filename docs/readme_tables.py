"""Render the result tables of README.md and docs/results.md from the committed results files.

No result table in the documentation is typed by hand. Each one sits between two markers that
name the table's kind and the results files it is made from (paths from the repository root):

    <!-- table: scenario2 results/scenario2.json -->
    | policy | test | ... |
    <!-- /table -->

and under each table a line names the command, the software and the commit that made those
files (their ``provenance``). After a new experiment run, copy its results file into
``results/`` (see results/README.md for the command behind each one) and run

    python docs/readme_tables.py --write      # rewrite every marked table in place
    python docs/readme_tables.py --check      # exit 1 if a table differs from its results

(``tests/test_results_tables.py`` runs the check, so a stale table fails the suite). A single
table can still be printed from any results files, e.g. a run that is not committed:

    python docs/readme_tables.py scenario2 runs/s2-seeds/results.json
    python docs/readme_tables.py sort runs/sort-s0/results.json runs/sort-s1/results.json

Cells are written as the experiments print them (``evaluation.report.cell``): floats to three
decimals, a missing value as ``-``. Scenario rows keep the order of the results' ``tests``.
"""

from __future__ import annotations

import json
import os
import re
import sys
import tempfile
from collections.abc import Callable, Sequence
from pathlib import Path

from repertoire.evaluation.report import cell  # the experiments' own cell format

ROOT = Path(__file__).resolve().parent.parent
DOCUMENTS = ("README.md", "docs/results.md")
MARKER = re.compile(
    r"^<!-- table: (?P<kind>[\w-]+) (?P<files>[^>]+?) -->\n(?P<body>.*?)^<!-- /table -->\n",
    re.S | re.M,
)

Rows = list[list[str]]

COMMON = ["policy", "test"]
TURNS = ["turn_left", "turn_right", "turn_straight"]
SCENARIO_COLUMNS = {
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


class TableError(Exception):
    """A marker names an unknown kind or a results file that is missing or lacks a field."""


def _scenario(name: str) -> Callable[[list[dict]], tuple[list[str], Rows]]:
    def render(files: list[dict]) -> tuple[list[str], Rows]:
        tests = []
        for f in files:  # several files (a seed each): a column says whose row it is
            seeds = ",".join(map(str, f.get("seeds") or [])) or None
            tests += [{**row, "seed": seeds} for row in f["tests"]]
        columns = list(SCENARIO_COLUMNS[name])
        if len(files) > 1:
            columns = [c for c in columns if c != "seeds"]
            columns.insert(2, "seed")
        if any("ablation" in row for row in tests):  # ablation rows: say which
            columns.insert(2, "ablation")
        return columns, [[cell(row.get(c)) for c in columns] for row in tests]

    return render


def _of(part: dict, key: str, total: str) -> str:
    return f"{part[key]}/{part[total]}"


def sort_rows(files: list[dict]) -> tuple[list[str], Rows]:
    rows = []
    for results in files:
        s = results["summary"]
        photos = ", ".join(f"{k}={v.removeprefix('skimage:')}" for k, v in s["photos"].items())
        planned = s.get("planned") or {}
        rows.append(
            [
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
        )
    header = [
        "seed",
        "photos",
        "taught pauses",
        "precise: runs sorted",
        "rough: runs sorted",
        "recognised",
        "planned request done",
        "LOCATE_OBJECT error [mm]",
    ]
    return header, rows


def status_rows(files: list[dict]) -> tuple[list[str], Rows]:
    rows = []
    for results in files:
        s = results["summary"]
        rows.append(
            [
                str(s["seed"]),
                s["fixture"],
                str(s["taught_pauses"]),
                _of(s, "correct", "runs"),
                _of(s["open"], "correct", "runs"),
                _of(s["closed"], "correct", "runs"),
                cell(s["stop_offset_m"]["max"]),
            ]
        )
    header = [
        "seed",
        "fixture",
        "taught pauses",
        "correct",
        "open correct",
        "closed correct",
        "MOVE_TO stop off [m]",
    ]
    return header, rows


def vision_rows(files: list[dict]) -> tuple[list[str], Rows]:
    rows = []
    for results in files:
        for room in results["rooms"]:
            seg, rec = room["segmentation"], room["recognition"]
            noisy = room.get("segmentation_noisy") or {}
            misses = ", ".join(
                f"{m['object']} {m['kind']} ({m['inliers']})" for m in room["misses"]
            )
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
                    misses or "-",
                ]
            )
    header = [
        "room",
        "role",
        "median IoU",
        "min IoU",
        "median IoU, noise 3",
        "min IoU, noise 3",
        "own object found",
        "other object accepted",
        "misses (inliers)",
    ]
    return header, rows


def method_name(method: str) -> str:
    """The recognition experiment's method label as prose: ``svm rbf`` -> ``SVM rbf (defaults)``."""
    if method == "svm rbf":
        return "SVM rbf (defaults)"
    words = {"svm": "SVM", "crammer-singer": "Crammer-Singer", "hmm": "supervised HMM (Viterbi)"}
    words["forest"] = "random forest"
    return " ".join(words.get(w, w) for w in method.replace(",", " ,").split()).replace(" ,", ",")


def recognition_rows(files: list[dict], test: str = "household") -> tuple[list[str], Rows]:
    """One row per method on ``test``: frame accuracy before and after the vote, exact sequences."""
    rows = []
    for results in files:
        for row in results["recognition"]:
            if row["test"] != test:
                continue
            exact = round(row["exact_sequence_rate"] * row["demos"])
            rows.append(
                [
                    method_name(row["method"]),
                    cell(row["frame_accuracy_raw"]),
                    cell(row["frame_accuracy_final"]),
                    f"{exact}/{row['demos']}",
                    f"{row['median_boundary_error_s']:.2f}",
                ]
            )
    demos = {row["demos"] for f in files for row in f["recognition"] if row["test"] == test}
    header = [
        f"method ({test}, {'/'.join(map(str, sorted(demos)))} demos)",
        "frame accuracy raw",
        "final",
        "exact sequence",
        "median boundary error [s]",
    ]
    return header, rows


def synthetic_rows(files: list[dict]) -> tuple[list[str], Rows]:
    """Weight cosine / held-out agreement per learner and setting (``check_synthetic_methods``)."""
    methods = ["pf-paper", "pf-von-mises", "lsq", "nnls"]
    cells: dict[tuple[int, float], dict[str, str]] = {}
    for results in files:
        for row in results["rows"]:
            pair = f"{row['weight_cosine']:.3f} / {row['agreement']:.3f}"
            cells.setdefault((row["n_primitives"], row["ambiguity"]), {})[row["method"]] = pair
    rows = [
        [f"N={n}, {ambiguity}", *(found.get(m, "-") for m in methods)]
        for (n, ambiguity), found in cells.items()
    ]
    header = ["primitives, ambiguity", "pf (paper kernel)", "pf (von Mises)", "lsq", "nnls"]
    return header, rows


def manip_seeds_rows(files: list[dict]) -> tuple[list[str], Rows]:
    """The ranges over every recorded seed per task (``benchmarks/check_manip_seeds.py``)."""
    rows = []
    for results in files:
        for task, s in results["tasks"].items():
            door = f"{s['min_door_angle']:.2f}-{s['max_door_angle']:.2f}"
            rows.append(
                [
                    task,
                    str(s["runs"]),
                    door if task != "window" else "-",
                    f"{s['min_wiped']:.3f}" if task != "door" else "-",
                    f"{s['max_force_N']:.1f}",
                    f"{s['max_torque_Nm']:.1f}",
                    "yes" if s["all_finite"] else "no",
                ]
            )
    header = [
        "task",
        "recordings",
        "door angle reached [rad]",
        "least wiped fraction",
        "max wrist force [N]",
        "max torque [N m]",
        "wrench finite",
    ]
    return header, rows


def recognition_rates_rows(files: list[dict]) -> tuple[list[str], Rows]:
    """The widened recognition experiment: per final-label method and rate, the household
    demonstrations' accuracies and exact sequences, and door and window's."""
    rows = []
    for results in files:
        per = {}
        for row in results["per_rate"]:
            per.setdefault((row.get("decoder", "vote"), row["rate_hz"]), {})[row["test"]] = row
        for (decoder, rate), tests in per.items():
            h = tests["household"]
            others = [
                f"{tests[t]['frame_accuracy_final']:.3f} ({tests[t]['exact_sequences']}/"
                f"{tests[t]['demos']})"
                for t in ("door", "window")
                if t in tests
            ]
            rows.append(
                [
                    "diagram decoder" if decoder == "diagram" else "vote (default)",
                    f"{rate:g} Hz",
                    cell(h["frame_accuracy_final"]),
                    cell(h["frame_accuracy_vs_person"]),
                    cell(h["min_frame_accuracy_final"]),
                    f"{h['exact_sequences']}/{h['demos']}",
                    *others,
                ]
            )
    header = [
        "final labels by",
        "rate",
        "household: final frame accuracy",
        "against the person's labels",
        "worst demonstration",
        "exact sequences",
        "door: accuracy (exact)",
        "window: accuracy (exact)",
    ]
    return header, rows


KINDS: dict[str, Callable[[list[dict]], tuple[list[str], Rows]]] = {
    **{name: _scenario(name) for name in SCENARIO_COLUMNS},
    "sort": sort_rows,
    "status-check": status_rows,
    "vision": vision_rows,
    "recognition": recognition_rows,
    "recognition-rates": recognition_rates_rows,
    "synthetic-methods": synthetic_rows,
    "manip-seeds": manip_seeds_rows,
}


def markdown(header: Sequence[str], rows: Rows) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines)


def made_by(files: list[dict], names: Sequence[str]) -> str:
    """The line under a table: which files, command, software and commit made it."""
    parts = []
    for name, results in zip(names, files):
        made = results.get("provenance")
        if not made:
            raise TableError(f"{name} has no provenance; re-run the experiment that makes it")
        commit = made.get("commit", "none: an installed wheel")
        if re.fullmatch(r"[0-9a-f]{40}(-dirty)?", commit):
            commit = commit[:12] + commit[40:]
        later = "; provenance added afterwards" if made.get("note") else ""
        parts.append(f"`{name}` (`{made['command']}`, {made['software']}, commit {commit}{later})")
    return "From " + "; ".join(parts) + "."


def load(names: Sequence[str], root: Path = ROOT) -> list[dict]:
    files = []
    for name in names:
        path = root / name
        try:
            files.append(json.loads(path.read_text()))
        except FileNotFoundError:
            raise TableError(f"results file {name} is missing; see results/README.md") from None
        except json.JSONDecodeError as e:
            raise TableError(f"{name} is not JSON ({e.msg}, line {e.lineno})") from None
    return files


def render(kind: str, names: Sequence[str], root: Path = ROOT, provenance: bool = True) -> str:
    """The table of ``kind`` from the results files ``names``, with its provenance line."""
    if kind not in KINDS:
        raise TableError(f"unknown table kind {kind!r}; known: {', '.join(KINDS)}")
    files = load(names, root)
    try:
        table = markdown(*KINDS[kind](files))
    except (KeyError, TypeError) as e:
        raise TableError(f"{', '.join(names)} lacks the field {e} a {kind} table needs") from None
    return table + ("\n\n" + made_by(files, names) if provenance else "")


def rendered(text: str, root: Path = ROOT) -> str:
    """``text`` with every marked table replaced by its rendering from the results files."""

    def one(match: re.Match[str]) -> str:
        names = match["files"].split()
        table = render(match["kind"], names, root)
        return f"<!-- table: {match['kind']} {' '.join(names)} -->\n{table}\n<!-- /table -->\n"

    return MARKER.sub(one, text)


def stale(root: Path = ROOT) -> list[str]:
    """The documents whose marked tables differ from what their results files give."""
    return [
        doc
        for doc in DOCUMENTS
        if (root / doc).exists() and rendered(text := (root / doc).read_text(), root) != text
    ]


def write(root: Path = ROOT) -> list[str]:
    """Rewrite the marked tables of every document in place (atomically); the changed ones."""
    changed = []
    for doc in DOCUMENTS:
        path = root / doc
        if not path.exists():
            continue
        text = path.read_text()
        new = rendered(text, root)
        if new != text:
            fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.")
            with os.fdopen(fd, "w") as f:
                f.write(new)
            os.chmod(tmp, path.stat().st_mode & 0o777)
            os.replace(tmp, path)
            changed.append(doc)
    return changed


def main(argv: list[str]) -> int:
    usage = (
        "usage: python docs/readme_tables.py --write | --check | "
        f"{{{','.join(KINDS)}}} RESULTS_JSON..."
    )
    try:
        if argv == ["--write"]:
            for doc in write():
                print(f"rewrote the tables of {doc}")
            return 0
        if argv == ["--check"]:
            docs = stale()
            for doc in docs:
                print(
                    f"{doc}: a table differs from its results; "
                    "run python docs/readme_tables.py --write",
                    file=sys.stderr,
                )
            return 1 if docs else 0
        if len(argv) < 2 or argv[0] not in KINDS:
            print(usage, file=sys.stderr)
            return 2
        print(render(argv[0], argv[1:], root=Path.cwd(), provenance=False))
        return 0
    except TableError as e:
        print(f"readme_tables: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
