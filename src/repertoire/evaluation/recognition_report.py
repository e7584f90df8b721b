"""The behavior-recognition experiment: train on door and window, test on held-out seeds, execute.

    $ repertoire experiment recognition --out runs/recognition
    >>> result = run_recognition(Path("runs/recognition"), seed=0)
    >>> result.rows[0]   # {"method": "svm rbf", "test": "household", "demos": 10, ...}

What it does, in the paper's order:

1. records training demonstrations of the door and window tasks (seeds ``seed``..``seed+n-1``;
   the seed draws both the scene layout and the teacher's style), and held-out test
   demonstrations (household, door, window) with seeds 100 and up, so the test people and rooms
   were never seen;
2. trains the recognizer once per SVM flag (rbf, linear, crammer-singer) and two baselines from
   the time-series field on the same features (a windowed random forest, and a supervised HMM
   decoded by Viterbi), and reports per test set: per-frame accuracy of the raw and the final
   labels (voted with the paper's window 15, hits 13, and with the wider 30 / 26), the
   exact-sequence rate, the segment edit distance and the boundary error [s] (each true
   boundary against the nearest recognised one between the same two behaviors; unmatched
   boundaries are counted apart);
3. draws the confusion matrix of each method on the household test set and the per-behavior
   feature importances (a one-against-rest decision tree per behavior on the selected features);
4. executes: the diagram recognised from one held-out door demonstration, with its learned
   switching conditions, on ``runs`` new door seeds (and a window and a household diagram on a
   few), and reports the door angle and wiped fraction reached.

Writes ``report.html``, ``summary.json``, the figures and the diagrams to ``out``.
"""

from __future__ import annotations

import json
import logging
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from repertoire.evaluation.progress import Ticker
from repertoire.files import atomic_path, provenance, write_text

log = logging.getLogger(__name__)

SVMS = ("rbf", "linear", "crammer-singer")  # the first one's diagrams are the ones executed
VOTE_WINDOW, VOTE_HITS = 15, 13  # the paper's Fig. 3, in samples
# The paper's 15 samples at our 50 Hz are 0.3 s; a force-following pause can last 0.9 s. This
# wider vote (0.6 s) was chosen on validation seeds (200-202) that the report does not test on.
WIDE_WINDOW, WIDE_HITS = 30, 26


@dataclass
class RecognitionResult:
    """The experiment's tables, figures and report path."""

    rows: list[dict[str, Any]]
    execution: list[dict[str, Any]]
    importances: list[dict[str, Any]]
    report: Path
    figures: list[Path] = field(default_factory=list)


# -- metrics ----------------------------------------------------------------------------------
def boundaries(t: np.ndarray, labels: np.ndarray) -> list[tuple[str, str, float]]:
    """(from, to, time) of every label change."""
    labels = np.asarray(labels).astype(str)
    change = np.flatnonzero(labels[1:] != labels[:-1]) + 1
    return [(labels[i - 1], labels[i], float(t[i])) for i in change]


def boundary_errors(t: np.ndarray, truth: np.ndarray, found: np.ndarray) -> tuple[list[float], int]:
    """|time error| of each true boundary to the nearest found one of the same pair; unmatched."""
    found_b = boundaries(t, found)
    errors, unmatched = [], 0
    for a, b, when in boundaries(t, truth):
        same = [w for fa, fb, w in found_b if fa == a and fb == b]
        if same:
            errors.append(min(abs(w - when) for w in same))
        else:
            unmatched += 1
    return errors, unmatched


def score(t: np.ndarray, truth: np.ndarray, raw: np.ndarray, final: np.ndarray) -> dict[str, Any]:
    """Frame accuracies, exact sequence, edit distance and boundary errors of one test.

    The first three are ``learning.recognition_scores.label_scores`` (what ``repertoire recognize``
    prints, unrounded), with the sequence read off the final labels, so the baselines, which
    have no diagram, are scored the same way as the recognizer.
    """
    from repertoire.learning.recognition_scores import label_scores

    truth, final = np.asarray(truth).astype(str), np.asarray(final).astype(str)
    labels = label_scores(truth, raw, final)
    errors, unmatched = boundary_errors(t, truth, final)
    return {
        "frame_accuracy_raw": labels["frame_accuracy_raw"],
        "frame_accuracy_final": labels["frame_accuracy_final"],
        "exact_sequence": labels["segment_edit_distance"] == 0,
        "edit_distance": labels["segment_edit_distance"],
        "boundary_errors": errors,
        "unmatched_boundaries": unmatched,
    }


def _summarise(method: str, test: str, scores: list[dict[str, Any]]) -> dict[str, Any]:
    """One table row: means over the test demonstrations of one kind."""
    errors = [e for s in scores for e in s["boundary_errors"]]
    return {
        "method": method,
        "test": test,
        "demos": len(scores),
        "frame_accuracy_raw": float(np.mean([s["frame_accuracy_raw"] for s in scores])),
        "frame_accuracy_final": float(np.mean([s["frame_accuracy_final"] for s in scores])),
        "exact_sequence_rate": float(np.mean([s["exact_sequence"] for s in scores])),
        "mean_edit_distance": float(np.mean([s["edit_distance"] for s in scores])),
        "median_boundary_error_s": float(np.median(errors)) if errors else None,
        "unmatched_boundaries": int(sum(s["unmatched_boundaries"] for s in scores)),
    }


# -- figures ----------------------------------------------------------------------------------
def plot_confusions(matrices: dict[str, tuple[np.ndarray, list[str]]], out: Path) -> Path:
    """One confusion matrix (rows true, columns predicted, row-normalised) per method."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = len(matrices)
    fig, axes = plt.subplots(1, n, figsize=(4.2 * n, 4.4), squeeze=False)
    for ax, (name, (matrix, labels)) in zip(axes[0], matrices.items(), strict=True):
        norm = matrix / np.maximum(matrix.sum(axis=1, keepdims=True), 1)
        ax.imshow(norm, vmin=0, vmax=1, cmap="Blues")
        for i in range(len(labels)):
            for j in range(len(labels)):
                ax.text(
                    j,
                    i,
                    f"{norm[i, j]:.2f}",
                    ha="center",
                    va="center",
                    fontsize=7,
                    color="white" if norm[i, j] > 0.6 else "black",
                )
        ax.set_xticks(range(len(labels)), labels, rotation=45, ha="right", fontsize=7)
        ax.set_yticks(range(len(labels)), labels, fontsize=7)
        ax.set_title(name, fontsize=9)
        ax.set_xlabel("predicted (final)", fontsize=8)
    axes[0, 0].set_ylabel("demonstrated", fontsize=8)
    fig.suptitle("household test demonstrations: confusion of the final labels", fontsize=10)
    fig.tight_layout()
    with atomic_path(out) as tmp:
        fig.savefig(tmp, dpi=110)
    plt.close(fig)
    return out


def plot_importances(per_behavior: dict[str, list[tuple[str, float]]], out: Path) -> Path:
    """Top feature importances of each behavior (one-against-rest trees), one panel each."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = len(per_behavior)
    fig, axes = plt.subplots(1, n, figsize=(3.2 * n, 3.4), squeeze=False)
    for ax, (label, top) in zip(axes[0], per_behavior.items(), strict=True):
        names = [c for c, _ in top][::-1]
        ax.barh(names, [v for _, v in top][::-1], color="tab:blue")
        ax.set_title(label, fontsize=9)
        ax.tick_params(labelsize=7)
    fig.tight_layout()
    with atomic_path(out) as tmp:
        fig.savefig(tmp, dpi=110)
    plt.close(fig)
    return out


def per_behavior_importances(
    demos: Sequence[Any], columns: Sequence[str], window: int, top: int = 5, random_state: int = 0
) -> dict[str, list[tuple[str, float]]]:
    """For each behavior, the columns a one-against-rest decision tree splits on most."""
    from sklearn.tree import DecisionTreeClassifier

    from repertoire.learning.features import extract

    tables = [extract(d, window=window) for d in demos]
    X = np.vstack([t.select(list(columns)) for t in tables])
    y = np.concatenate([np.asarray(d.column("label")).astype(str) for d in demos])
    out = {}
    for label in dict.fromkeys(y.tolist()):
        tree = DecisionTreeClassifier(
            criterion="entropy",
            max_depth=6,
            min_samples_leaf=5,
            class_weight="balanced",
            random_state=random_state,
        )
        tree.fit(X, y == label)
        order = np.argsort(tree.feature_importances_)[::-1][:top]
        out[label] = [(str(columns[k]), float(tree.feature_importances_[k])) for k in order]
    return out


# -- the experiment ---------------------------------------------------------------------------
def _record(task: str, seed: int) -> Any:
    """One scripted demonstration of ``task`` with the scene and style of ``seed``."""
    from repertoire.demonstration.record_manip import ManipLog, Recorder, steps_for
    from repertoire.demonstration.teachers import make_teacher
    from repertoire.world.manipulator.robot import MobileManipulator

    robot = MobileManipulator(task=task, seed=seed)
    run = Recorder(robot, ManipLog()).record(
        make_teacher(task, seed=seed), seed=seed, steps=steps_for(robot, 240.0)
    )
    return run.demonstration


def run_recognition(
    out: Path,
    seed: int = 0,
    train_per_task: int = 10,
    test_per_task: int = 3,
    household_tests: int = 10,
    runs: int = 5,
    svms: Sequence[str] = SVMS,
    progress: Callable[[int, int], None] | None = None,
) -> RecognitionResult:
    """Record, train, test, execute, and write the report to ``out``."""
    from repertoire.evaluation.report import HtmlReport
    from repertoire.learning.baselines import SupervisedHMM, WindowedForest
    from repertoire.learning.recognition import BehaviorRecognizer
    from repertoire.learning.switching import learn_conditions
    from repertoire.learning.vote import MAX_PAUSE, post_process
    from repertoire.programs.sequencer import DiagramExecutor
    from repertoire.world.manipulator.robot import MobileManipulator

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    train_spec = [(task, seed + k) for task in ("door", "window") for k in range(train_per_task)]
    test_spec = [("household", 100 + seed + k) for k in range(household_tests)] + [
        (task, 100 + seed + k) for task in ("door", "window") for k in range(test_per_task)
    ]
    exec_spec = (
        [("door", 11 + seed + k) for k in range(runs)]
        + [("window", 21 + seed + k) for k in range(max(1, runs // 2))]
        + [("household", 31 + seed + k) for k in range(max(1, runs // 3))]
    )
    methods = (
        [f"svm {s}" for s in svms]
        + [f"svm {svms[0]}, vote only"]
        + [f"svm {s}, vote {WIDE_WINDOW}/{WIDE_HITS}" for s in svms]
        + ["forest", "forest + vote", "hmm"]
    )
    total = len(train_spec) + len(test_spec) + len(methods) + len(exec_spec) + 1
    tick = Ticker(total, progress)

    train, test = [], []
    for task, s in train_spec:
        train.append(_record(task, s))
        tick()
    for task, s in test_spec:
        test.append((task, s, _record(task, s)))
        tick()

    predictors: dict[str, Any] = {}
    for svm in svms:
        predictors[f"svm {svm}"] = BehaviorRecognizer(svm=svm, random_state=seed).fit(train)
        tick()
    forest = WindowedForest(random_state=seed).fit(train)
    hmm = SupervisedHMM().fit(train)
    tick()
    tick()
    tick()

    rows: list[dict[str, Any]] = []
    confusions: dict[str, tuple[np.ndarray, list[str]]] = {}
    labels = list(predictors[f"svm {svms[0]}"].labels_)
    figures: list[Path] = []
    for method in methods:
        per_kind: dict[str, list[dict[str, Any]]] = {}
        matrix = np.zeros((len(labels), len(labels)), dtype=int)
        for task, s, demo in test:
            t = np.asarray(demo.column("t"), dtype=float)
            truth = np.asarray(demo.column("label")).astype(str)
            if method.startswith("svm"):
                name, _, variant = method.partition(", vote ")
                window, hits = (
                    (WIDE_WINDOW, WIDE_HITS)
                    if variant and variant != "only"
                    else (VOTE_WINDOW, VOTE_HITS)
                )
                rec = predictors[name].recognize(
                    demo,
                    window=window,
                    hits=hits,
                    max_pause=0.0 if variant == "only" else MAX_PAUSE,
                )
                raw, final = rec.raw, rec.final
                if task == "household" and s == test_spec[0][1] and method == f"svm {svms[0]}":
                    path = rec.diagram.plot(
                        out / "household_recognition.png",
                        t,
                        demonstrated=truth,
                        raw=raw,
                        final=final,
                    )
                    figures.append(Path(path))
            elif method == "hmm":
                raw = final = hmm.predict(demo)
            else:
                raw = forest.predict(demo)
                final = raw
                if "vote" in method:  # the same post-processing as the recognizer's
                    final, _ = post_process(raw, t, VOTE_WINDOW, VOTE_HITS, labels)
            per_kind.setdefault(task, []).append(score(t, truth, raw, final))
            if task == "household":
                index = {lab: k for k, lab in enumerate(labels)}
                for a, b in zip(truth, np.asarray(final).astype(str), strict=True):
                    if a in index and b in index:
                        matrix[index[a], index[b]] += 1
        for task, scores in per_kind.items():
            rows.append(_summarise(method, task, scores))
        confusions[method] = (matrix, labels)
    figures.insert(
        0,
        plot_confusions(
            {m: confusions[m] for m in (*[f"svm {s}" for s in svms], "forest + vote", "hmm")},
            out / "confusion.png",
        ),
    )

    best = predictors[f"svm {svms[0]}"]
    importances = per_behavior_importances(
        train, best.features_, int(best.window), random_state=seed
    )
    figures.append(plot_importances(importances, out / "importances.png"))
    importance_rows = [
        {"behavior": lab, **{f"top {k + 1}": f"{c} ({v:.2f})" for k, (c, v) in enumerate(top)}}
        for lab, top in importances.items()
    ]

    execution: list[dict[str, Any]] = []
    diagrams: dict[str, Any] = {}
    for task in ("door", "window", "household"):
        source = next(d for k, _, d in test if k == task)
        rec = best.recognize(source, window=WIDE_WINDOW, hits=WIDE_HITS)
        diagrams[task] = learn_conditions(rec.diagram, source)
        diagrams[task].to_xml(out / f"{task}.xml")
    for task, s in exec_spec:
        run = DiagramExecutor(diagrams[task], MobileManipulator(task=task, seed=s)).run()
        execution.append(
            {
                "diagram": (
                    f"{task} (recognised from seed {next(x for k, x, _ in test if k == task)})"
                ),
                "seed": s,
                "sequence": " > ".join(diagrams[task].sequence),
                "completed": run.completed,
                "door_angle": run.door_angle if task != "window" else None,
                "window_wiped": run.wiped if task != "door" else None,
                "seconds": run.seconds,
                "timeouts": ", ".join(
                    x["label"] for x in run.segments if x["ended_by"] != "condition"
                )
                or "-",
            }
        )
        tick()

    report = HtmlReport("Behavior recognition and execution (mobile manipulator)")
    report.paragraph(
        f"Training: {', '.join(f'{t} seed {s}' for t, s in train_spec)}. "
        f"Held-out tests: {', '.join(f'{t} seed {s}' for t, s in test_spec)} "
        "(new scene layouts and new teacher styles). Final labels: vote window "
        f"{VOTE_WINDOW}, hits {VOTE_HITS} (the paper's), then stand-stills shorter "
        "than 1 s inside one behavior joined with it (hesitations; 'vote only' "
        f"leaves them), or a vote of {WIDE_WINDOW} / "
        f"{WIDE_HITS} where the method says so (0.6 s at 50 Hz, chosen on validation "
        "seeds 200-202); the executed diagrams are recognised with the latter. "
        "The HMM's raw and final labels are both "
        "its Viterbi path. Boundary error: each true boundary to the nearest "
        "recognised boundary between the same two behaviors."
    )
    report.heading("Recognition on held-out demonstrations")
    report.table(rows)
    report.figure(figures[0], "confusion of the final labels on the household tests")
    for fig in figures[1:]:
        report.figure(fig, fig.stem.replace("_", " "))
    report.heading("Per-behavior feature importances (one-against-rest decision trees)")
    report.table(importance_rows)
    report.heading("Executing recognised diagrams on new seeds")
    door_runs = [r for r in execution if r["diagram"].startswith("door")]
    opened = sum(1 for r in door_runs if (r["door_angle"] or 0) >= 1.0)
    report.paragraph(
        f"Door diagram: opened beyond 1 rad on {opened} of {len(door_runs)} new seeds."
    )
    report.table(execution)
    path = report.write(out / "report.html")
    summary = {
        "recognition": rows,
        "execution": execution,
        "importances": importances,
        "door_opened": f"{opened}/{len(door_runs)}",
        "cv_scores": {m: p.cv_score_ for m, p in predictors.items()},
        "features": {m: p.features_ for m, p in predictors.items()},
        "provenance": provenance(),
    }
    write_text(out / "summary.json", json.dumps(summary, indent=1, default=str))
    tick()
    return RecognitionResult(
        rows=rows, execution=execution, importances=importance_rows, report=path, figures=figures
    )
