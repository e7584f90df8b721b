"""Object model files: a learned ``ObjectModel`` saved to and loaded from one ``.npz`` archive.

LEARN_OBJECT runs once, while a person shows the object; OBJECT_RECOGNITION, LOCATE_OBJECT and
VISUAL_SERVO run later, often in another process, so the model has to live in a file.

Format (``np.savez_compressed``, read with ``allow_pickle=False``: no pickle, no code)
    ``header``       first member: UTF-8 JSON as a uint8 array, ``{"format":
                     "repertoire.object-model", "version": 1, "keypoints": N, "image_size":
                     [w, h], "bbox": [x0, y0, x1, y1], "threshold": t or null,
                     "histogram_radius": 2, "histogram_levels": 4, "software", "command"}``
    ``points``       (N, 2) float32 keypoint positions (x, y) in the learning image
    ``descriptors``  (N, 128) float32 SIFT descriptors
    ``crop``         (h, w, 3) uint8 RGB object image cut to ``bbox``        (optional)
    ``crop_mask``    (h, w) bool object mask within ``crop``                 (with ``crop``)
    ``histogram``    (K, K) float64 co-occurrence histogram, K = levels**3   (optional)
    ``thetas``, ``scores``  (T,) the segmentation's score curve              (optional)

``load_model`` refuses, with a one-line ``ModelError`` each, a missing file, a file that is not
a model, a truncated or corrupt one, another version, and members of the wrong shape or type.
"""

from __future__ import annotations

import io
import json
import logging
import os
from pathlib import Path
from typing import Any

import numpy as np

from repertoire.errors import ModelError
from repertoire.files import provenance, write_bytes
from repertoire.validation import MAX_UNPACKED_BYTES, load_npz, parse_json, read_bytes, shown
from repertoire.vision.features import ObjectModel, learn_model
from repertoire.vision.segmentation import DEFAULT_MAX_FRACTION, DEFAULT_PENALTY, segment_object

__all__ = ["FORMAT", "VERSION", "load_model", "model_from_segmentation", "save_model"]

log = logging.getLogger(__name__)

FORMAT = "repertoire.object-model"
VERSION = 1
#: Largest object model file read (256 MiB): a model with its crop is a few hundred KB.
MAX_MODEL_BYTES = 256 * 1024 * 1024
#: Largest JSON header (1 MiB): ours is a few hundred bytes.
MAX_HEADER_BYTES = 1024 * 1024


def model_from_segmentation(
    background: np.ndarray,
    image: np.ndarray,
    *,
    penalty: float = DEFAULT_PENALTY,
    max_fraction: float = DEFAULT_MAX_FRACTION,
    min_keypoints: int = 10,
) -> ObjectModel:
    """LEARN_OBJECT end to end: segment what was placed in ``image``, then model it with SIFT."""
    segmentation = segment_object(background, image, penalty=penalty, max_fraction=max_fraction)
    return learn_model(segmentation, min_keypoints=min_keypoints)


def save_model(model: ObjectModel, path: str | os.PathLike[str]) -> Path:
    """Write ``model`` to ``path`` atomically (any suffix; the CLI asks for ``.model``)."""
    target = Path(path)
    write_bytes(target, model_bytes(model))
    log.info("object model with %d keypoints written to %s", len(model), target)
    return target


def model_bytes(model: ObjectModel) -> bytes:
    """The model file's content (what ``save_model`` writes; a saved run keeps it inline)."""
    header: dict[str, Any] = {
        "format": FORMAT,
        "version": VERSION,
        "keypoints": len(model),
        "image_size": None if model.image_size is None else [int(v) for v in model.image_size],
        "bbox": None if model.bbox is None else [int(v) for v in model.bbox],
        "threshold": None if model.threshold is None else int(model.threshold),
        "histogram_radius": int(model.histogram_radius),
        "histogram_levels": int(model.histogram_levels),
        **provenance(),
    }
    arrays: dict[str, np.ndarray] = {
        "header": np.frombuffer(json.dumps(header).encode("utf-8"), dtype=np.uint8),
        "points": np.asarray(model.points, dtype=np.float32).reshape(-1, 2),
        "descriptors": np.asarray(model.descriptors, dtype=np.float32).reshape(-1, 128),
    }
    if model.crop is not None and model.crop_mask is not None:
        arrays["crop"] = np.asarray(model.crop, dtype=np.uint8)
        arrays["crop_mask"] = np.asarray(model.crop_mask, dtype=bool)
    if model.histogram is not None:
        arrays["histogram"] = np.asarray(model.histogram, dtype=np.float64)
    if model.thetas is not None and model.scores is not None:
        arrays["thetas"] = np.asarray(model.thetas, dtype=np.int64)
        arrays["scores"] = np.asarray(model.scores, dtype=np.float64)
    buffer = io.BytesIO()
    np.savez_compressed(buffer, **arrays)  # type: ignore[arg-type]
    return buffer.getvalue()


def _refuse(path: Path, problem: str) -> ModelError:
    """The one-line error for a model file: what is wrong with it, and how to make a good one."""
    suggested = str(path) if path.suffix == ".model" else "OBJECT.model"
    return ModelError(
        f"{problem}; learn one with `repertoire vision learn-object BACKGROUND.png SCENE.png "
        f"--out {suggested}`"
    )


def _read(path: Path, data: bytes | None = None) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """The header and the arrays of a model file (or of its ``data``, read from ``path``
    when None), or a ModelError saying what is wrong."""
    if data is None:
        if not path.exists():
            raise _refuse(path, f"no object model at {path}")
        data = read_bytes(path, what="object model file", error=ModelError, limit=MAX_MODEL_BYTES)
    if not data.startswith(b"PK"):
        raise _refuse(path, f"{path} is not an object model file")
    try:
        arrays = load_npz(data, source=str(path), error=ModelError, limit=MAX_UNPACKED_BYTES)
    except ModelError as exc:
        raise _refuse(path, str(exc)) from None
    names = list(arrays)
    if not names or names[0] != "header":
        raise _refuse(path, f"{path} is an .npz archive but not an object model (no header)")
    raw = arrays["header"]
    if raw.dtype != np.uint8 or raw.ndim != 1 or raw.size > MAX_HEADER_BYTES:
        header = None
    else:
        try:
            header = parse_json(raw.tobytes(), source=str(path), error=ModelError)
        except ModelError:
            header = None
    if not isinstance(header, dict) or header.get("format") != FORMAT:
        raise _refuse(path, f"{path} is an .npz archive but not an object model (no {FORMAT})")
    if header.get("version") != VERSION:
        raise _refuse(
            path,
            f"{path} is object model version {shown(header.get('version'))}, this software reads "
            f"version {VERSION}",
        )
    return header, arrays


def _check(path: Path, arrays: dict[str, np.ndarray], name: str, shape: tuple, dtype: Any) -> None:
    """Refuse a member that is missing or whose shape (None: any) or dtype is not the format's."""
    if name not in arrays:
        raise _refuse(path, f"{path}: member {name!r} is missing")
    a = arrays[name]
    fits = a.ndim == len(shape) and all(s is None or s == n for s, n in zip(shape, a.shape))
    if not fits or a.dtype != np.dtype(dtype):
        want = "(" + ", ".join("n" if s is None else str(s) for s in shape) + ")"
        raise _refuse(
            path,
            f"{path}: member {name!r} is {a.dtype} {a.shape}, expected {np.dtype(dtype)} {want}",
        )


def _ints(header: dict[str, Any], key: str, length: int, path: Path) -> tuple[int, ...] | None:
    """A header entry of ``length`` integers (None when absent), or a ModelError."""
    value = header.get(key)
    if value is None:
        return None
    ints = isinstance(value, list) and all(type(v) is int for v in value)
    if not (ints and len(value) == length):
        raise _refuse(path, f"{path}: header {key!r} must be {length} integers, got {shown(value)}")
    return tuple(value)


def load_model(path: str | os.PathLike[str], data: bytes | None = None) -> ObjectModel:
    """Read an object model written by ``save_model``; ModelError (one line) when it is not one.

    ``data``: the file's content already in memory (``model_bytes``), ``path`` then only names
    it in messages.
    """
    source = Path(path)
    header, arrays = _read(source, data)
    _check(source, arrays, "points", (None, 2), np.float32)
    n = len(arrays["points"])
    _check(source, arrays, "descriptors", (n, 128), np.float32)
    for name in ("points", "descriptors"):
        if not np.all(np.isfinite(arrays[name])):
            raise _refuse(source, f"{source}: member {name!r} holds NaN or infinite values")
    if header.get("keypoints") != n:
        raise _refuse(
            source,
            f"{source}: header says {shown(header.get('keypoints'))} keypoints, the file has {n}",
        )
    bbox = _ints(header, "bbox", 4, source)
    image_size = _ints(header, "image_size", 2, source)
    crop = crop_mask = None
    if "crop" in arrays:
        _check(source, arrays, "crop", (None, None, 3), np.uint8)
        crop = arrays["crop"]
        _check(source, arrays, "crop_mask", crop.shape[:2], bool)
        crop_mask = arrays["crop_mask"]
        if bbox is None or (bbox[3] - bbox[1], bbox[2] - bbox[0]) != crop.shape[:2]:
            raise _refuse(source, f"{source}: header bbox {bbox} does not fit the crop")
    radius, levels = header.get("histogram_radius", 2), header.get("histogram_levels", 4)
    if type(radius) is not int or type(levels) is not int or radius < 1 or not 2 <= levels <= 16:
        raise _refuse(
            source,
            f"{source}: header histogram radius/levels {shown(radius)}/{shown(levels)} must be "
            "integers, radius >= 1 and levels in [2, 16]",
        )
    histogram = None
    if "histogram" in arrays:
        _check(source, arrays, "histogram", (levels**3, levels**3), np.float64)
        histogram = arrays["histogram"]
        if not np.all(np.isfinite(histogram)) or np.any(histogram < 0):
            raise _refuse(source, f"{source}: member 'histogram' must be finite and >= 0")
    thetas = scores = None
    if "thetas" in arrays:
        _check(source, arrays, "thetas", (None,), np.int64)
        thetas = arrays["thetas"]
        _check(source, arrays, "scores", (len(thetas),), np.float64)
        scores = arrays["scores"]
    threshold = header.get("threshold")
    if threshold is not None and type(threshold) is not int:
        raise _refuse(
            source, f"{source}: header threshold must be an integer, got {shown(threshold)}"
        )
    log.debug("object model with %d keypoints read from %s", n, source)
    return ObjectModel(
        arrays["points"],
        arrays["descriptors"],
        crop=crop,
        crop_mask=crop_mask,
        bbox=None if bbox is None else (bbox[0], bbox[1], bbox[2], bbox[3]),
        image_size=None if image_size is None else (image_size[0], image_size[1]),
        histogram=histogram,
        histogram_radius=radius,
        histogram_levels=levels,
        threshold=threshold,
        thetas=thetas,
        scores=scores,
    )
