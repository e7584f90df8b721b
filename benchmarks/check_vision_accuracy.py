"""Measure the vision in the room on several rooms: segmentation IoU and recognition.

    $ python benchmarks/check_vision_accuracy.py --out runs/vision-accuracy.json
    $ python benchmarks/check_vision_accuracy.py --rooms 0 --held-out 1,2,3,4,5

Room 0 (draw 0) is where the vision defaults were chosen (the SIFT contrast threshold, the
segmentation penalty was chosen on photographs before); the other rooms are held out, each
with its own draw of placements and views (draw = 100 + room). Per room: 20 placements for the
segmentation IoU against MuJoCo's segmentation render (``evaluation.vision_accuracy``), and
the same with camera noise (sigma 3 grey levels on each capture: the renders themselves are
noise-free, so the automatic threshold there is 1 or 2), and the recognition views
(position, yaw, turned, lighting, occlusion, mixed) matched with the
object's own model and with the other object's. Writes the rows and summaries as JSON
(``--out``; ``docs/readme_tables.py vision`` renders the README's table from it) and prints
one JSON line per room.
"""

from __future__ import annotations

import argparse
import json
import logging
import time
from pathlib import Path

import repertoire.world.manipulator  # noqa: F401  (the OpenGL backend before MuJoCo loads)
from repertoire.evaluation.vision_accuracy import (
    recognition_accuracy,
    recognition_summary,
    segmentation_iou,
    segmentation_summary,
)
from repertoire.files import provenance, write_text

NOISE = 3.0  # camera noise sigma [grey levels] of the second segmentation measurement


def _ints(text: str) -> list[int]:
    return [int(v) for v in text.split(",") if v.strip()]


def measure(room: int, draw: int, role: str) -> dict:
    """One room's rows and summaries."""
    started = time.perf_counter()
    iou_rows = segmentation_iou(robot_seed=room, placements=20, seed=draw)
    noisy_rows = segmentation_iou(robot_seed=room, placements=20, seed=draw, noise=NOISE)
    recognition_rows = recognition_accuracy(robot_seed=room, seed=draw)
    seg = segmentation_summary(iou_rows)
    noisy = segmentation_summary(noisy_rows)
    rec = recognition_summary(recognition_rows)
    return {
        "room": room,
        "draw": draw,
        "role": role,
        "segmentation": {k: v for k, v in seg.items() if k != "worst"},
        "segmentation_noisy": {k: v for k, v in noisy.items() if k != "worst"},
        "recognition": {k: v for k, v in rec.items() if k != "wrong"},
        "misses": [
            {k: r[k] for k in ("kind", "object", "model", "inliers", "yaw_deg", "occluded")}
            for r in rec["wrong"]
        ],
        "seconds": round(time.perf_counter() - started, 1),
        "rows": {
            "segmentation": iou_rows,
            "segmentation_noisy": noisy_rows,
            "recognition": recognition_rows,
        },
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rooms", type=_ints, default=[0], help="tuning rooms (default 0)")
    parser.add_argument("--held-out", type=_ints, default=[1, 2, 3, 4, 5], help="held-out rooms")
    parser.add_argument("--out", type=Path, help="JSON file of every room's rows and summaries")
    args = parser.parse_args()
    rooms = [(r, r, "tuning") for r in args.rooms]
    rooms += [(r, 100 + r, "held out") for r in args.held_out]
    results = []
    for room, draw, role in rooms:
        result = measure(room, draw, role)
        results.append(result)
        print(json.dumps({k: v for k, v in result.items() if k != "rows"}))
    if args.out is not None:
        found = {"rooms": results, "provenance": provenance()}
        write_text(args.out, json.dumps(found, indent=1))


if __name__ == "__main__":
    logging.basicConfig(level=logging.WARNING)
    main()
