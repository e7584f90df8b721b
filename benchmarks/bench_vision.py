"""Vision timings as one JSON line: segmentation of a 320x240 pair, the vectorised threshold
search against the naive per-theta loop (same process), co-occurrence histogram, SIFT.

Scene: an astronaut crop (skimage.data, bundled) pasted on the rocket photograph.
    $ python benchmarks/bench_vision.py
    $ python benchmarks/bench_vision.py --room     # adds the room's head camera at 960x720

``--room`` (needs an OpenGL backend for MuJoCo) adds, on the room task's head pictures, what
one step of the accuracy measurement (``evaluation.vision_accuracy``) costs: a head capture,
the ground-truth ``render_mask``, the segmentation, the SIFT model and one match.
"""

import argparse
import json
import logging
import time
from typing import Any

import cv2
import numpy as np
from skimage import data

from repertoire.vision.features import learn_model, match
from repertoire.vision.histograms import cooccurrence_histogram
from repertoire.vision.segmentation import (
    difference_image,
    segment_object,
    threshold_scores,
    threshold_scores_reference,
)

log = logging.getLogger(__name__)


def best_of(fn, repeat: int = 5) -> float:
    """Shortest wall time of ``repeat`` calls, in milliseconds."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return 1000 * min(times)


def pair(seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    back = cv2.resize(data.rocket(), (320, 240), interpolation=cv2.INTER_AREA).astype(float)
    obj = cv2.resize(data.astronaut()[0:260, 110:370], (110, 90), interpolation=cv2.INTER_AREA)
    shot = back * 1.04 + 3
    shot[70:160, 100:210] = obj * 1.04 + 3

    def camera(x: np.ndarray) -> np.ndarray:
        return np.clip(x + rng.normal(0, 3, x.shape), 0, 255).astype(np.uint8)

    return camera(back), camera(shot)


def room_timings() -> dict[str, Any]:
    """Room keys: the head camera at the programs' size, the object at the work spot."""
    from repertoire.world.manipulator import MobileManipulator  # before MuJoCo: GL backend
    from repertoire.world.manipulator.room import HEAD_IMAGE

    robot = MobileManipulator("room", seed=0)
    name = robot.objects[0].name
    back = robot.render("head", *HEAD_IMAGE)
    robot.place_object(name, robot.work_spot()[:2].tolist(), 0.0)
    shot = robot.render("head", *HEAD_IMAGE)
    robot.render_mask(name, "head", *HEAD_IMAGE)  # the segmentation renderer's first use
    seg = segment_object(back, shot)
    model = learn_model(seg)
    return {
        "room_image": "x".join(str(v) for v in HEAD_IMAGE),
        "room_render_ms": round(best_of(lambda: robot.render("head", *HEAD_IMAGE)), 1),
        "room_render_mask_ms": round(
            best_of(lambda: robot.render_mask(name, "head", *HEAD_IMAGE), repeat=3), 1
        ),
        "room_segmentation_ms": round(best_of(lambda: segment_object(back, shot)), 1),
        "room_sift_model_ms": round(best_of(lambda: learn_model(seg), repeat=3), 1),
        "room_sift_match_ms": round(best_of(lambda: match(model, shot), repeat=3), 1),
        "room_model_keypoints": len(model),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--room", action="store_true", help="add the room's head camera timings")
    args = parser.parse_args()
    back, shot = pair()
    diff = difference_image(back, shot)
    fast = best_of(lambda: threshold_scores(diff))
    naive = best_of(lambda: threshold_scores_reference(diff), repeat=3)
    seg = segment_object(back, shot)
    model = learn_model(seg)
    row = {
        "segmentation_ms": round(best_of(lambda: segment_object(back, shot)), 2),
        "threshold_search_ms": round(fast, 2),
        "threshold_search_naive_ms": round(naive, 2),
        "threshold_speedup": round(naive / fast, 1),
        "cooccurrence_ms": round(best_of(lambda: cooccurrence_histogram(shot)), 2),
        "cooccurrence_masked_ms": round(best_of(lambda: cooccurrence_histogram(shot, seg.mask)), 2),
        "sift_model_ms": round(best_of(lambda: learn_model(seg)), 2),
        "sift_match_ms": round(best_of(lambda: match(model, shot)), 2),
        "model_keypoints": len(model),
        "theta": seg.theta,
    }
    if args.room:
        row.update(room_timings())
    print(json.dumps(row))  # the benchmark's one output line


if __name__ == "__main__":
    logging.basicConfig(level=logging.WARNING)
    main()
