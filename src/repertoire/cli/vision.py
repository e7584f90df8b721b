"""The ``vision`` command: LEARN_OBJECT and OBJECT_RECOGNITION on any images a user has.

    $ repertoire vision segment BACKGROUND.png SCENE.png --out MASK.png --json
    {"threshold": 24, "pixels": 13976, "bbox": [76, 51, 225, 170], "score": 0.234}
    $ repertoire vision learn-object BACKGROUND.png SCENE.png --out OBJECT.model
    $ repertoire vision match OBJECT.model IMAGE.png --json
    {"match": true, "inliers": 69, "similarity": 0.969}

Images are read with OpenCV (PNG, JPEG, TIFF, ...; grey and 16-bit files are turned into
8-bit colour), masks are written as 8-bit PNG with 0 = background and 255 = object. ``match``
exits 0 whether or not the object is found: a non-match is an answer. Bad input (a file that
is not an image, pictures of different sizes, a file that is not an object model, an output
of the wrong kind or in a folder that does not exist) is one line on stderr and exit 2, and
nothing is written.
"""

from __future__ import annotations

import argparse
import inspect
import json
import logging
import math
from pathlib import Path
from typing import Any

import numpy as np

from repertoire.errors import ParameterError
from repertoire.files import Outputs, check_output, write_text
from repertoire.vision.features import DEFAULT_MIN_INLIERS, match, similarity_to
from repertoire.vision.image_files import read_image, write_mask
from repertoire.vision.segmentation import DEFAULT_PENALTY

__all__ = ["add_parsers", "cmd_vision"]

log = logging.getLogger(__name__)


def add_parsers(sub: Any, parser_class: type[argparse.ArgumentParser]) -> None:
    """Add the ``vision`` command and its actions to ``sub``."""
    vision = sub.add_parser("vision", help="segment, learn and recognise objects in images")
    actions = vision.add_subparsers(dest="action", required=True, parser_class=parser_class)

    def pair(p: argparse.ArgumentParser) -> None:
        p.add_argument(
            "background", type=Path, metavar="BACKGROUND", help="the picture without the object"
        )
        p.add_argument(
            "scene", type=Path, metavar="SCENE", help="the same view with the object placed"
        )
        p.add_argument(
            "--penalty",
            type=float,
            default=DEFAULT_PENALTY,
            help="weight of the few-pixels penalty in the threshold score (default: %(default)s)",
        )
        p.add_argument("--json", action="store_true", help="print one JSON line")

    segment = actions.add_parser(
        "segment", help="segment a placed object by differencing with the automatic threshold"
    )
    pair(segment)
    segment.add_argument(
        "--out",
        type=Path,
        required=True,
        metavar="MASK.png",
        help="binary mask PNG to write (255 = object)",
    )
    segment.add_argument(
        "--curve",
        type=Path,
        metavar="CURVE.csv",
        help="CSV of the threshold score curve theta,score",
    )

    learn = actions.add_parser("learn-object", help="segment a placed object and save its model")
    pair(learn)
    learn.add_argument(
        "--out",
        type=Path,
        required=True,
        metavar="OBJECT.model",
        help="object model file to write (.model)",
    )

    find = actions.add_parser("match", help="look for a learned object in an image")
    find.add_argument(
        "model",
        type=Path,
        metavar="OBJECT.model",
        help="object model from `repertoire vision learn-object`",
    )
    find.add_argument("image", type=Path, metavar="IMAGE", help="the image to search")
    find.add_argument("--json", action="store_true", help="print one JSON line")
    find.add_argument(
        "--ratio",
        type=float,
        default=inspect.signature(match).parameters["ratio"].default,
        help="Lowe's ratio test: keep a match when d1 < RATIO * d2 (default: %(default)s)",
    )
    find.add_argument(
        "--min-inliers",
        type=int,
        default=DEFAULT_MIN_INLIERS,
        help="RANSAC inliers the object needs to count as found (default: %(default)s)",
    )


def _output(path: Path, suffix: str, flag: str) -> None:
    """Refuse an output of the wrong kind or in a missing folder, before any work."""
    check_output(path, suffix, flag)


def _check_numbers(args: argparse.Namespace) -> None:
    """The numeric options of every action, checked before any picture is read."""
    penalty = getattr(args, "penalty", 0.0)
    if not (math.isfinite(penalty) and penalty >= 0):
        raise ParameterError(f"--penalty must be a finite number >= 0, got {penalty}")
    ratio = getattr(args, "ratio", 0.5)
    if not 0 < ratio < 1:
        raise ParameterError(f"--ratio must be a number between 0 and 1, such as 0.75, got {ratio}")
    inliers = getattr(args, "min_inliers", 4)
    if inliers < 4:
        raise ParameterError(
            f"--min-inliers must be at least 4 (a homography needs 4 matches), got {inliers}"
        )


def _pair(args: argparse.Namespace) -> tuple[np.ndarray, np.ndarray]:
    background, scene = read_image(args.background), read_image(args.scene)
    if background.shape != scene.shape:
        (h0, w0), (h1, w1) = background.shape[:2], scene.shape[:2]
        raise ParameterError(
            f"{args.background} is {w0}x{h0} but {args.scene} is {w1}x{h1}; take both "
            "pictures with the same camera at the same size"
        )
    return background, scene


def _segment(args: argparse.Namespace) -> int:
    from repertoire.vision.segmentation import segment_object

    _output(args.out, ".png", "--out")
    if args.curve is not None:
        _output(args.curve, ".csv", "--curve")
    background, scene = _pair(args)
    seg = segment_object(background, scene, penalty=args.penalty)
    summary = {
        "threshold": seg.theta,
        "pixels": int(seg.mask.sum()),
        "bbox": list(seg.bbox),
        "score": float(np.min(seg.scores)),  # the chosen threshold's
    }
    with Outputs() as outputs:  # the mask and the curve are written together, or neither
        write_mask(outputs.file(args.out), seg.mask)
        if args.curve is not None:
            rows = "".join(f"{int(t)},{float(s):.10g}\n" for t, s in zip(seg.thetas, seg.scores))
            write_text(outputs.file(args.curve), "theta,score\n" + rows)
    if args.json:
        print(json.dumps(summary))
    else:
        x0, y0, x1, y1 = seg.bbox
        print(
            f"threshold {seg.theta}, {summary['pixels']} pixels in {x0},{y0}..{x1},{y1}, "
            f"score {summary['score']:.4g}: {args.out}"
        )
    return 0


def _learn(args: argparse.Namespace) -> int:
    from repertoire.vision.model_file import model_from_segmentation, save_model

    _output(args.out, ".model", "--out")
    background, scene = _pair(args)
    model = model_from_segmentation(background, scene, penalty=args.penalty)
    path = save_model(model, args.out)
    summary = {
        "model": str(path),
        "threshold": model.threshold,
        "pixels": model.pixels,
        "keypoints": len(model),
        "bbox": None if model.bbox is None else list(model.bbox),
    }
    if args.json:
        print(json.dumps(summary))
    else:
        print(f"threshold {model.threshold}, {model.pixels} pixels, {len(model)} keypoints: {path}")
    return 0


def _match(args: argparse.Namespace) -> int:
    from repertoire.vision.model_file import load_model

    model = load_model(args.model)
    image = read_image(args.image)
    found = match(model, image, ratio=args.ratio, min_inliers=args.min_inliers)
    s = None  # a model of bare keypoints (made in code) keeps no object image to compare
    if model.histogram is not None or model.crop is not None:
        s = similarity_to(model, image, found.homography if found.found else None)
    summary = {"match": found.found, "inliers": found.inliers, "similarity": s}
    if args.json:
        print(json.dumps(summary))
    else:
        verdict = "match" if found.found else "no match"
        sign = ">=" if found.found else "<"
        shown = "n/a" if s is None else f"{s:.3f}"
        print(f"{verdict}: {found.inliers} inliers ({sign} {args.min_inliers}), similarity {shown}")
    return 0


def cmd_vision(args: argparse.Namespace) -> int:
    """Dispatch ``repertoire vision ACTION``."""
    actions = {"segment": _segment, "learn-object": _learn, "match": _match}
    if args.action not in actions:
        raise ParameterError(f"unknown vision action {args.action}; choose one of {list(actions)}")
    _check_numbers(args)
    return actions[args.action](args)
