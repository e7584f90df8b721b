"""The paper's vote against diagram decoding (semi-Markov Viterbi) on held-out demonstrations.

    $ python benchmarks/check_decoding.py       # ~3 minutes (the first run records for ~5 more)
    $ python benchmarks/check_decoding.py --tune --out decoding.json

Prints one JSON line; ``--out FILE`` also writes it, with every table row and the provenance.

    door, window seeds 0-9 --rp.learn_recognizer--> model (RBF SVM, C and gamma by grouped CV)
        --out-of-fold scores (5 folds, demonstration i held out in fold i % 5)--> ScoreCalibrator
        labels, t --DiagramDecoder.fit--> starts, transitions, durations [s]
    held-out demonstrations --model.decision_function--> scores
        (a) model.recognize (vote 15/13, pauses < 1 s joined): what recognition does today
        (b) the wider vote 30/26 of the recognition experiment
        (c) DiagramDecoder.decode(calibrator.predict_log_proba(scores), t), and the same with
            stand-stills < 1 s inside one behavior joined, as ``recognize`` does after the vote

Seeds: training door/window 0-9; validation (tuning: the ``--tune`` grid over the decoder's
evidence_time, transition_floor and shortest_fraction, scored as (c) with pauses joined; the
defaults must be among its best) door, window and household 200-202; evaluation household
100-109 and door/window 100-104, never used for any choice. Metrics are
``evaluation.recognition_report.score`` and its table rows, so the numbers compare with
``repertoire experiment recognition``. Two more checks: the decoder's
speed against the vote's on the same scores (a 10-minute recording at 500 Hz, 300 000 frames,
and 8 behaviors), and rate independence (a held-out household's log-probabilities resampled
from 50 Hz to 400 Hz decode to the same segments).

Demonstrations are recorded once with the public API and cached as Parquet under ``--cache``
(default /tmp/decoding-cache/), with the trained model and its out-of-fold scores.
"""

from __future__ import annotations

import os

# ruff: noqa: E402 -- BLAS reads these when NumPy loads, so they are set before any import
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse
import itertools
import json
import logging
import time
from pathlib import Path
from typing import Any

import numpy as np

import repertoire as rp
from repertoire.evaluation.recognition_report import (
    VOTE_HITS,
    VOTE_WINDOW,
    WIDE_HITS,
    WIDE_WINDOW,
    _summarise,
    score,
)
from repertoire.files import provenance, write_text
from repertoire.learning.calibration import ScoreCalibrator, out_of_fold_scores
from repertoire.learning.decoding import DiagramDecoder
from repertoire.learning.diagram import BehaviorDiagram
from repertoire.learning.recognition import BehaviorRecognizer, labels_of, times_of
from repertoire.learning.vote import MAX_PAUSE, post_process

TRAIN = [(task, s) for task in ("door", "window") for s in range(10)]
VALIDATION = [(task, s) for task in ("door", "window", "household") for s in (200, 201, 202)]
TEST = [("household", s) for s in range(100, 110)] + [
    (task, s) for task in ("door", "window") for s in range(100, 105)
]
#: the tuning grid (validation seeds only)
GRID = {
    "evidence_time": (0.05, 0.1, 0.2, 0.4),
    "transition_floor": (1e-4, 1e-3, 1e-2),
    "shortest_fraction": (0.0, 0.5),
}
PAPER_VOTE = "vote 15/13 (model.recognize today)"
WIDE_VOTE = "vote 30/26 (the experiment's wide vote)"
DECODER = "diagram decoder"
FOLDS = 5


def demonstration(cache: Path, task: str, seed: int) -> rp.Demonstration:
    """The scripted demonstration of ``task`` with ``seed``, recorded once and cached."""
    path = cache / f"{task}-{seed}.parquet"
    if not path.exists():
        rp.record_manip(task, seed=seed).demonstration.write(path)
    return rp.Demonstration.read(path)


def trained(cache: Path, train: list[Any]) -> tuple[BehaviorRecognizer, ScoreCalibrator]:
    """The recognizer of the training seeds and its calibrator on out-of-fold scores (cached)."""
    model_path, oof_path = cache / "recognizer.model", cache / "oof-scores.npz"
    if model_path.exists():
        model = BehaviorRecognizer.load(model_path)
    else:
        model = rp.learn_recognizer(train).model
        model.save(model_path)
    if oof_path.exists():
        with np.load(oof_path) as data:
            scores, y = data["scores"], data["y"]
    else:
        scores, y, _ = out_of_fold_scores(model, train, folds=FOLDS)
        np.savez(oof_path, scores=scores, y=y)
    return model, ScoreCalibrator().fit(scores, y, model.labels_)


def methods(
    model: BehaviorRecognizer,
    calibrator: ScoreCalibrator,
    decoders: dict[str, DiagramDecoder],
    demos: list[tuple[str, int, Any]],
) -> list[dict[str, Any]]:
    """Table rows (per method and test kind) of the votes and the decoders on ``demos``."""
    per: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for task, _seed, demo in demos:
        t, truth = times_of(demo), labels_of(demo)
        scores = model.decision_function(demo)
        raw = np.asarray(model.labels_)[np.argmax(scores, axis=1)]
        today = model.recognize(demo)  # the paper's vote, pauses < MAX_PAUSE joined
        finals = {PAPER_VOTE: today.final}
        finals[WIDE_VOTE] = post_process(
            raw, t, WIDE_WINDOW, WIDE_HITS, model.labels_, True, MAX_PAUSE
        )[0]
        log_p = calibrator.predict_log_proba(scores)
        for name, decoder in decoders.items():
            finals[name] = decoder.decode(log_p, t)
            finals[f"{name}, pauses < 1 s joined"] = joined(finals[name], t)
        for name, final in finals.items():
            per.setdefault((name, task), []).append(score(t, truth, raw, final))
    return [_summarise(name, task, rows) for (name, task), rows in per.items()]


def joined(final: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Labels with stand-stills shorter than MAX_PAUSE inside one behavior joined, as
    ``recognize`` does after the vote (``BehaviorDiagram.without_pauses``)."""
    diagram = BehaviorDiagram.from_labels(t, final).without_pauses(MAX_PAUSE)
    return diagram.labels_at(t).astype(final.dtype)


def tune(
    model: BehaviorRecognizer,
    calibrator: ScoreCalibrator,
    labels: list[np.ndarray],
    times: list[np.ndarray],
    validation: list[tuple[str, int, Any]],
) -> list[dict[str, Any]]:
    """Every grid point on the validation seeds, best first: edit distance, frame accuracy.

    Scored as ``recognize`` would give it (pauses < 1 s joined)."""
    cached = []
    for _task, _seed, demo in validation:
        scores = model.decision_function(demo)
        cached.append((times_of(demo), labels_of(demo), calibrator.predict_log_proba(scores)))
    rows = []
    for values in itertools.product(*GRID.values()):
        params = dict(zip(GRID, values, strict=True))
        decoder = DiagramDecoder(**params).fit(labels, times, model.labels_)
        found = [score(t, y, y, joined(decoder.decode(lp, t), t)) for t, y, lp in cached]
        rows.append(
            {
                **params,
                "mean_edit_distance": float(np.mean([f["edit_distance"] for f in found])),
                "exact_sequence_rate": float(np.mean([f["exact_sequence"] for f in found])),
                "frame_accuracy_final": float(np.mean([f["frame_accuracy_final"] for f in found])),
            }
        )
    rows.sort(key=rank)
    return rows


def rank(row: dict[str, Any]) -> tuple[float, float]:
    """The tuning order: edit distance, then frame accuracy to 4 decimals (1e-4 is about ten
    of the ~100 000 validation frames; closer points tie, and a tie keeps the defaults)."""
    return (row["mean_edit_distance"], -round(row["frame_accuracy_final"], 4))


def speed(decoder: DiagramDecoder, labels: list[str], frames: int, rate: float) -> dict[str, Any]:
    """Frames per second of the decoder and of the vote on the same synthetic scores."""
    rng = np.random.default_rng(0)
    k = len(labels)
    codes = np.repeat(rng.integers(0, k, frames // int(5 * rate) + 1), int(5 * rate))[:frames]
    log_p = np.log(rng.dirichlet(np.ones(k), frames))
    log_p[np.arange(frames), codes] += 1.0
    t = np.arange(frames) / rate
    raw = np.asarray(labels)[np.argmax(log_p, axis=1)]
    start = time.perf_counter()
    post_process(raw, t, VOTE_WINDOW, VOTE_HITS, labels)
    vote_s = time.perf_counter() - start
    start = time.perf_counter()
    decoder.decode(log_p, t)
    decode_s = time.perf_counter() - start
    return {
        "frames": frames,
        "rate_hz": rate,
        "behaviors": k,
        "longest_piece_s": float(decoder.max_bins_.max() * decoder.resolution),
        "decoder_s": round(decode_s, 3),
        "decoder_frames_per_s": round(frames / decode_s),
        "vote_s": round(vote_s, 3),
        "vote_frames_per_s": round(frames / vote_s),
    }


def eight_behaviors(decoder: DiagramDecoder) -> DiagramDecoder:
    """A decoder of 8 behaviors with the trained one's duration spread (for the speed line)."""
    rng = np.random.default_rng(1)
    names = [f"b{k}" for k in range(8)]
    longest = float(decoder.max_bins_.max() * decoder.resolution) / 2.0
    labels, times = [], []
    for _ in range(20):
        seconds = rng.uniform(1.0, longest, 9)
        y = np.concatenate([[names[k % 8]] * int(d * 50) for k, d in enumerate(seconds)])
        labels.append(y)
        times.append(np.arange(len(y)) / 50.0)
    return DiagramDecoder(**decoder.get_params()).fit(labels, times, names)


def rate_independence(
    decoder: DiagramDecoder, log_p: np.ndarray, t: np.ndarray, factor: int = 8
) -> dict[str, Any]:
    """Segments of 50 Hz log-probabilities and of the same resampled (linearly) to 400 Hz."""
    fine = np.arange(t[0], t[-1] + (t[1] - t[0]) * (1 - 0.5 / factor), (t[1] - t[0]) / factor)
    fine_p = np.stack([np.interp(fine, t, log_p[:, c]) for c in range(log_p.shape[1])], axis=1)
    coarse, dense = decoder.decode(log_p, t), decoder.decode(fine_p, fine)

    def segments(labels: np.ndarray, times: np.ndarray) -> list[tuple[str, float]]:
        change = np.concatenate([[0], np.flatnonzero(labels[1:] != labels[:-1]) + 1])
        return [(str(labels[i]), float(times[i])) for i in change]

    a, b = segments(coarse, t), segments(dense, fine)
    same = [x[0] for x in a] == [x[0] for x in b]
    shift = max(abs(x[1] - y[1]) for x, y in zip(a, b, strict=True)) if same else None
    return {"same_sequence": same, "max_boundary_shift_s": shift, "segments": len(a)}


def main(argv: list[str] | None = None) -> int:
    """Record (cached), train, calibrate, compare; print the JSON line."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cache", type=Path, default=Path("/tmp/decoding-cache"))
    parser.add_argument("--tune", action="store_true", help="run the grid on validation seeds")
    parser.add_argument("--out", type=Path, help="results JSON file (rows, provenance)")
    parser.add_argument("--frames", type=int, default=300_000, help="speed test frames")
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.WARNING)
    args.cache.mkdir(parents=True, exist_ok=True)

    train = [demonstration(args.cache, task, s) for task, s in TRAIN]
    validation = [(task, s, demonstration(args.cache, task, s)) for task, s in VALIDATION]
    test = [(task, s, demonstration(args.cache, task, s)) for task, s in TEST]
    model, calibrator = trained(args.cache, train)
    labels, times = [labels_of(d) for d in train], [times_of(d) for d in train]
    decoder = DiagramDecoder().fit(labels, times, model.labels_)

    result: dict[str, Any] = {
        "seeds": {
            "train": TRAIN,
            "validation (tuning)": VALIDATION,
            "evaluation": TEST,
        },
        "calibration": {"folds": FOLDS, "log_loss": round(calibrator.log_loss_, 4)},
        "decoder": decoder.get_params(),
    }
    if args.tune:
        grid = tune(model, calibrator, labels, times, validation)
        tied = [row for row in grid if rank(row) == rank(grid[0])]
        defaults = decoder.get_params()
        result["tuning"] = {
            "tied_with_best": len(tied),
            "defaults_among_best": any(all(r[k] == defaults[k] for k in GRID) for r in tied),
            "grid": grid,
        }
    decoders = {DECODER: decoder}
    result["validation"] = methods(model, calibrator, decoders, validation)
    result["evaluation"] = methods(model, calibrator, decoders, test)
    household = next(d for task, _s, d in test if task == "household")
    result["rate_independence"] = rate_independence(
        decoder,
        calibrator.predict_log_proba(model.decision_function(household)),
        times_of(household),
    )
    result["speed"] = [
        speed(decoder, list(model.labels_), args.frames, 500.0),
        speed(eight_behaviors(decoder), [f"b{k}" for k in range(8)], args.frames, 500.0),
    ]
    print(json.dumps(result, default=str))
    if args.out:
        write_text(args.out, json.dumps({**result, "provenance": provenance()}, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
