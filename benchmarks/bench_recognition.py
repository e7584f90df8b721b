"""Samples per second of behavior recognition inference: features, SVM and the vote.

    $ python benchmarks/bench_recognition.py                       # linear, ~200k samples
    $ python benchmarks/bench_recognition.py --svm rbf --repeat 3

Prints one JSON line. A recognizer is trained on door and window demonstrations recorded in
this run (``--train`` seeds), then recognises a household demonstration tiled to ``--samples``
rows, on one core (BLAS threads pinned to 1 before NumPy loads):

    household (T rows) --extract (0.2 s)--> X --standardize, SVM decision--> raw --vote--> final

Two references in the same run: scikit-learn's ``predict`` of the same fitted SVM (the last
step of the recognizer's ``pipeline_``) on the same standardized features (SVM step alone), and
a naive per-sample Python loop computing the paper's plane feature (eq. 2) with one
``np.linalg.svd`` per window (feature step alone).
"""

from __future__ import annotations

import os

# ruff: noqa: E402 -- BLAS reads these when NumPy loads, so they are set before any import
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse
import json
import logging
import platform
import time

import numpy as np
import pyarrow as pa

import repertoire
from repertoire.demonstration.dataset import Demonstration


def record(task: str, seed: int) -> Demonstration:
    """One scripted manipulator demonstration."""
    from repertoire.demonstration.record_manip import ManipLog, Recorder, steps_for
    from repertoire.demonstration.teachers import make_teacher
    from repertoire.world.manipulator.robot import MobileManipulator

    robot = MobileManipulator(task=task, seed=seed, physics_rate=500.0, control_rate=50.0)
    return (
        Recorder(robot, ManipLog())
        .record(make_teacher(task, seed=seed), seed=seed, steps=steps_for(robot, 240.0))
        .demonstration
    )


def tiled(demo: Demonstration, rows: int) -> Demonstration:
    """The demonstration repeated to ``rows`` rows, with a continuous time column."""
    reps = -(-rows // len(demo))
    table = pa.concat_tables([demo.table] * reps).slice(0, rows)
    t = np.arange(rows) / demo.rate
    table = table.set_column(table.column_names.index("t"), "t", pa.array(t))
    return Demonstration(table, dict(demo.meta))


def naive_plane(positions: np.ndarray, window: int) -> np.ndarray:
    """The plane feature with a Python loop and one SVD per sample: the textbook way."""
    out = np.ones(len(positions))
    previous = None
    for i in range(len(positions)):
        points = positions[max(0, i - window + 1) : i + 1]
        _, _, vt = np.linalg.svd(points - points.mean(axis=0))
        normal = vt[-1]
        if previous is not None:
            out[i] = abs(float(normal @ previous))
        previous = normal
    return out


def best_of(fn, repeat: int) -> float:
    """Fastest wall time of ``repeat`` calls [s]."""
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--svm", default="rbf", choices=("linear", "rbf", "crammer-singer"))
    parser.add_argument("--samples", type=int, default=200_000)
    parser.add_argument("--train", type=int, default=3, help="door and window seeds 0..N-1")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--naive-samples", type=int, default=5_000)
    args = parser.parse_args()
    logging.basicConfig(level=logging.ERROR)
    from repertoire.learning.features import (
        POSITION,
        channels_of,
        extract,
        time_step,
        window_samples,
    )
    from repertoire.learning.recognition import COLUMN_FEATURE, BehaviorRecognizer
    from repertoire.learning.vote import vote

    train = [record(task, s) for task in ("door", "window") for s in range(args.train)]
    model = BehaviorRecognizer(svm=args.svm, random_state=0).fit(train)
    demo = tiled(record("household", 100), args.samples)

    def pipeline() -> None:
        vote(model.predict(demo), 15, 13, model.labels_)

    total = best_of(pipeline, args.repeat)
    needed = list(dict.fromkeys(COLUMN_FEATURE[c] for c in model.features_))
    features = best_of(lambda: extract(demo, model.window_s, needed), args.repeat)
    Z, _ = model.standardized_features(demo)
    svm = best_of(lambda: model.decision_from_features(Z).argmax(axis=1), args.repeat)
    raw = model.predict(demo)
    voting = best_of(lambda: vote(raw, 15, 13, model.labels_), args.repeat)
    reference = model.pipeline_.named_steps["svm"]  # the same fitted SVM, scikit-learn's predict
    sk_rows = min(len(Z), 50_000)
    sklearn_svm = best_of(lambda: reference.predict(Z[:sk_rows]), 1) * len(Z) / sk_rows
    agree = float(
        np.mean(
            reference.predict(Z[:sk_rows])
            == model.decision_from_features(Z[:sk_rows]).argmax(axis=1)
        )
    )
    positions = np.column_stack([channels_of(demo)[c] for c in POSITION])[: args.naive_samples]
    naive = (
        best_of(lambda: naive_plane(positions, window_samples(model.window_s, time_step(demo))), 1)
        * len(demo)
        / len(positions)
    )
    plane = best_of(lambda: extract(demo, model.window_s, ["plane"]), args.repeat)
    n = len(demo)
    print(
        json.dumps(
            {
                "svm": args.svm,
                "samples": n,
                "features_selected": len(model.features_),
                "labels": len(model.labels_),
                "support_vectors": 0 if model._support is None else len(model._support),
                "samples_per_s": round(n / total),
                "features_samples_per_s": round(n / features),
                "svm_samples_per_s": round(n / svm),
                "vote_samples_per_s": round(n / voting),
                "sklearn_predict_samples_per_s": round(n / sklearn_svm),
                "svm_speedup_vs_sklearn_predict": round(sklearn_svm / svm, 1),
                "sklearn_agreement": round(agree, 4),
                "plane_samples_per_s": round(n / plane),
                "naive_plane_loop_samples_per_s": round(n / naive),
                "plane_speedup_vs_naive_loop": round(naive / plane, 1),
                "pipeline_vs_naive_plane_loop": round(naive / total, 1),
                "python": platform.python_version(),
                "numpy": np.__version__,
                "repertoire": repertoire.__version__,
            }
        )
    )


if __name__ == "__main__":
    main()
