"""Vision timings as one JSON line: segmentation of a 320x240 pair, the vectorised threshold
search against the naive per-theta loop (same process), co-occurrence histogram, SIFT.

Scene: an astronaut crop (skimage.data, bundled) pasted on the rocket photograph.
    $ python benchmarks/bench_vision.py
"""

import json
import logging
import time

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


def main() -> None:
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
    print(json.dumps(row))  # the benchmark's one output line


if __name__ == "__main__":
    logging.basicConfig(level=logging.WARNING)
    main()
