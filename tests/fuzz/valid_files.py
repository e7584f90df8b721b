"""Small valid input files of every kind a loader reads, for the fuzz tests and the corpus.

Each ``write_*`` writes one valid file into a folder and returns its path; each file is a few
KB and made without training or simulating anything long, so a test can make them quickly.
``tests/data/make_malformed.py`` mutates these into the committed corpus of malformed files.
"""

from __future__ import annotations

import io
import json
from pathlib import Path

import numpy as np
from PIL import Image

#: The pool feature columns the hand-made recognition model uses.
MODEL_FEATURES = ["velocity.x", "velocity.y", "velocity.z"]

MAP_YAML = (
    "image: map.pgm\nresolution: 0.05\norigin: [-1.0, -2.0, 0.0]\nnegate: 0\n"
    "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
)


def write_map(folder: Path) -> Path:
    """A ROS map_server map: map.yaml and a 40 x 30 map.pgm with a wall."""
    pixels = np.full((30, 40), 254, dtype=np.uint8)
    pixels[:, 20] = 0
    pixels[:5, :5] = 205
    Image.fromarray(pixels).save(folder / "map.pgm")
    (folder / "map.yaml").write_text(MAP_YAML)
    return folder / "map.yaml"


def write_policy(folder: Path) -> Path:
    """The hand-tuned fusion policy as a policy file."""
    from repertoire.behaviors.policy import hand_tuned_policy

    return hand_tuned_policy().save(folder / "policy.json")


def write_nav_demonstration(folder: Path, steps: int = 20) -> Path:
    """A short navigation demonstration (keep-right in t-junction)."""
    import repertoire as rp

    run = rp.record_nav("t-junction", "keep-right", steps=steps, seed=1)
    return run.demonstration.write(folder / "nav.parquet")


def write_object_model(folder: Path) -> Path:
    """An object model file of 12 random keypoints with a histogram and a crop."""
    from repertoire.vision.features import ObjectModel
    from repertoire.vision.model_file import save_model

    rng = np.random.default_rng(0)
    model = ObjectModel(
        rng.uniform(0, 40, (12, 2)).astype(np.float32),
        rng.uniform(0, 1, (12, 128)).astype(np.float32),
        crop=rng.integers(0, 255, (4, 5, 3), dtype=np.uint8),
        crop_mask=np.ones((4, 5), dtype=bool),
        bbox=(1, 2, 6, 6),
        image_size=(40, 30),
        histogram=np.full((64, 64), 1.0 / 4096),
        threshold=30,
    )
    return save_model(model, folder / "cup.model")


def recognizer_parts(svm: str = "linear") -> tuple[dict, dict[str, np.ndarray]]:
    """The header and arrays of a small valid recognition model (two labels, three features)."""
    from repertoire.learning.recognition import MODEL_FORMAT, BehaviorRecognizer
    from repertoire.version import __version__

    params = BehaviorRecognizer(svm=svm).get_params()
    header = {
        "format": MODEL_FORMAT,
        "software": f"robot-repertoire {__version__}",
        "command": "valid_files.py",
        "params": params,
        "labels": ["stand-still", "pulling"],
        "features": list(MODEL_FEATURES),
        "missing_features": {},
        "importances": dict.fromkeys(MODEL_FEATURES, 1.0 / 3),
        "cv_score": None,
        "svm_params": {"C": 1.0},
        "rate": 50.0,
        "gamma": 0.5 if svm == "rbf" else 0.0,
        "train_columns": list(MODEL_FEATURES),
    }
    rng = np.random.default_rng(0)
    arrays = {
        "mean": np.zeros(3),
        "scale": np.ones(3),
        "dual": rng.normal(size=(4, 2) if svm == "rbf" else (3, 2)),
        "bias": np.zeros(2),
        "train_X": rng.normal(size=(6, 3)),
        "train_y": np.array(["stand-still", "pulling"] * 3),
        "train_groups": np.zeros(6, dtype=np.int64),
    }
    if svm == "rbf":
        arrays["support"] = rng.normal(size=(4, 3))
    return header, arrays


def recognizer_bytes(header: dict, arrays: dict[str, np.ndarray]) -> bytes:
    """A recognition model file's bytes, laid out as ``BehaviorRecognizer.save`` does."""
    buffer = io.BytesIO()
    np.savez_compressed(buffer, header=np.array(json.dumps(header)), **arrays)
    return buffer.getvalue()


def write_recognizer(folder: Path, svm: str = "linear") -> Path:
    """A small valid recognition model file."""
    path = folder / f"{svm}.model"
    path.write_bytes(recognizer_bytes(*recognizer_parts(svm)))
    return path


def write_diagram(folder: Path) -> Path:
    """A two-segment behavior diagram with switching conditions and metadata."""
    from repertoire.learning.diagram import BehaviorDiagram, DiagramSegment

    diagram = BehaviorDiagram(
        [
            DiagramSegment("stand-still", 0.0, 0.5, {"duration": 0.5, "goal": 0.0}),
            DiagramSegment("force-following", 0.5, 2.0, {"duration": 1.5, "goal": 1.0}),
        ],
        "door",
        {"labels": ["stand-still", "force-following"], "svm": "linear"},
    )
    return diagram.to_xml(folder / "door.xml")
