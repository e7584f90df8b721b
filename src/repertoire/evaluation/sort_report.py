"""The sorting experiment's report: what was taught, what the vision saw, how every run ended.

``write_sort_report(out, summary, trials, session)`` writes ``results.json`` (the summary, the
teaching requests and every trial) and ``report.html`` with, per object: the background and
scene the person showed, the segmentation against MuJoCo's own segmentation render (its IoU),
the automatic threshold's score curve, the hand-camera view the servo aims for, and the SIFT
match of the first test run; then the pictures of each step of one test run per placement
kind, and the tables of the runs.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np

from repertoire.evaluation.report import HtmlReport
from repertoire.files import provenance, write_text


def iou(a: np.ndarray, b: np.ndarray) -> float:
    """Intersection over union of two boolean masks (1.0 when both are empty)."""
    union = np.logical_or(a, b).sum()
    return 1.0 if union == 0 else float(np.logical_and(a, b).sum() / union)


def write_sort_report(
    out: Path, summary: dict[str, Any], trials: Sequence[Any], session: Any
) -> Path:
    """Write results.json and report.html into ``out``; returns the report's path."""
    from repertoire.evaluation.vision_figures import overlay_mask, plot_threshold_curve
    from repertoire.vision.image_files import write_png
    from repertoire.vision.segmentation import segment_object

    figures = out / "figures"
    figures.mkdir(parents=True, exist_ok=True)
    report = HtmlReport("Sorting by object type (programs paper, Fig. 2)")
    report.paragraph(
        f"Taught once with {summary['taught_pauses']} pauses for training, then run on "
        f"{summary['runs']} new placements of each object ({', '.join(summary['objects'])}) "
        "per placement kind with no more teaching. Precise: within 2 mm and 1 degree of the "
        "taught pose (the paper's condition); rough: within 5 cm and 20 degrees."
    )
    kinds = [k for k in ("precise", "rough") if k in summary]
    report.table(
        [{"placement": k, **summary[k]} for k in kinds], caption="runs with every object sorted"
    )
    report.heading("Teaching")
    report.table(session.teaching, caption="the program's training requests, in order")
    segmentation_rows = []
    for shown in session.person.shown:
        if shown.kind == "show-object":
            name = shown.values["object"]
            seg = segment_object(shown.images["background"], shown.images["scene"])
            score = iou(seg.mask, shown.images["truth"])
            segmentation_rows.append(
                {
                    "object": name,
                    "threshold": seg.theta,
                    "pixels": int(seg.mask.sum()),
                    "iou": score,
                }
            )
            stem = figures / f"learn-{name}"
            report.heading(f"LEARN: {name}", level=3)
            write_png(f"{stem}-background.png", shown.images["background"])
            report.figure(f"{stem}-background.png", "the background the robot captured")
            write_png(f"{stem}-scene.png", shown.images["scene"])
            report.figure(f"{stem}-scene.png", f"the person placed {name}")
            write_png(f"{stem}-mask.png", overlay_mask(shown.images["scene"], seg.mask))
            report.figure(
                f"{stem}-mask.png",
                f"segmented at theta {seg.theta} (erode, dilate, erode): IoU {score:.3f} "
                "against MuJoCo's segmentation render",
            )
            plot_threshold_curve(seg.thetas, seg.scores, seg.theta, f"{stem}-curve.png", name)
            report.figure(f"{stem}-curve.png", "the automatic threshold's score curve")
        elif shown.kind == "show-view":
            path = figures / f"{shown.node.replace('/', '-')}-hand.png"
            write_png(path, shown.images["image"])
            report.figure(path, f"{shown.node}: the hand camera's view VISUAL_SERVO aims for")
    if segmentation_rows:
        report.table(segmentation_rows, caption="segmentation of the taught objects")
    for kind, steps in session.steps.items():
        report.heading(f"One {kind} run, step by step", level=3)
        for node, image in steps:
            path = figures / f"{kind}-{node.replace('/', '-')}.png"
            write_png(path, image)
            report.figure(path, f"after {node}")
    for kind, (model_name, picture) in session.matches.items():
        path = figures / f"{kind}-match.png"
        write_png(path, picture)
        report.figure(path, f"{kind}: SIFT match of the {model_name} model, first test run")
    planned = summary.get("planned")
    if planned:
        report.heading("The planner in the loop")
        report.paragraph(
            f"Asked for {planned['goal']} from {planned['state']}, {planned['planner']} planned "
            f"{' -> '.join(planned['plan'])} (valid: {planned['valid']}); the plan ran, was "
            f"taught in {planned['taught_pauses']} pauses, then ran again untaught with the "
            f"object {planned['offset_mm']} mm and {planned['yaw_deg']} degrees off the work "
            f"spot: {planned['untaught_run']}, object in {planned['untaught_bin']}; "
            f"LOCATE_OBJECT was {planned['locate_error_mm']} mm off."
        )
    report.heading("Test runs")
    rows = trial_rows(trials)
    report.table(rows, caption="every test run (offset and yaw from the taught pose)")
    write_text(
        out / "results.json",
        json.dumps(
            {
                "summary": summary,
                "teaching": session.teaching,
                "segmentation": segmentation_rows,
                "trials": rows,
                "provenance": provenance(),
            },
            indent=1,
        ),
    )
    return report.write(out / "report.html")


def trial_rows(trials: Sequence[Any]) -> list[dict[str, Any]]:
    """The trials (``sort_task.SortTrial``) as table rows (results.json, the report)."""
    return [{**asdict(t), "sorted": t.sorted} for t in trials]
