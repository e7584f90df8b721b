"""Vision timings as one JSON line: segmentation of a 320x240 pair, the vectorised threshold
search against the naive per-theta loop (same process), co-occurrence histogram, SIFT; and the
issue's figures on a 640x480 pair: the threshold search (target under 0.2 s on one core)
against a plain per-threshold OpenCV loop (``cv2.threshold`` and ``cv2.moments`` for each of
the 150 thetas), and one SIFT match.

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


def threshold_scores_opencv(diff: np.ndarray) -> np.ndarray:
    """The scores the plain way with OpenCV: one binary image and its moments per theta."""
    from repertoire.vision.segmentation import DEFAULT_MAX_FRACTION, DEFAULT_PENALTY, THETAS

    h, w = diff.shape
    d = diff.astype(np.float32)
    scores = []
    for theta in THETAS:
        _, binary = cv2.threshold(d, float(theta), 1.0, cv2.THRESH_BINARY)
        m = cv2.moments(binary, binaryImage=True)
        n = m["m00"]
        if n == 0 or n > DEFAULT_MAX_FRACTION * h * w:
            scores.append(np.inf)
            continue
        var_x = (m["m20"] / n - (m["m10"] / n) ** 2) / w**2
        var_y = (m["m02"] / n - (m["m01"] / n) ** 2) / h**2
        scores.append(var_x + var_y + DEFAULT_PENALTY * (1.0 - n / (h * w)))
    return np.array(scores)


def vga_timings() -> dict[str, Any]:
    """The issue's figures on a 640x480 pair (the 320x240 scene scaled up)."""
    back, shot = (cv2.resize(a, (640, 480), interpolation=cv2.INTER_LINEAR) for a in pair(1))
    diff = difference_image(back, shot)
    fast = best_of(lambda: threshold_scores(diff))
    plain = best_of(lambda: threshold_scores_opencv(diff), repeat=3)
    assert np.allclose(threshold_scores(diff), threshold_scores_opencv(diff), rtol=1e-4)
    model = learn_model(segment_object(back, shot))
    return {
        "vga_threshold_search_ms": round(fast, 2),
        "vga_threshold_opencv_loop_ms": round(plain, 2),
        "vga_threshold_speedup": round(plain / fast, 1),
        "vga_segmentation_ms": round(best_of(lambda: segment_object(back, shot)), 2),
        "vga_sift_match_ms": round(best_of(lambda: match(model, shot)), 2),
    }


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
    row.update(vga_timings())
    if args.room:
        row.update(room_timings())
    print(json.dumps(row))  # the benchmark's one output line


if __name__ == "__main__":
    logging.basicConfig(level=logging.WARNING)
    main()
