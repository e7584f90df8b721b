"""How well a recognition matches the demonstrated labels: frame accuracies, edit distance.

    >>> result = model.recognize("household5.parquet")
    >>> recognition_scores(result, "household5.parquet")
    {'frame_accuracy_raw': 0.9856, 'frame_accuracy_final': 0.9896, 'true_sequence': [...], ...}

These are the figures ``repertoire recognize`` prints for a labelled demonstration and the
recognition experiment tabulates.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from repertoire.errors import DemonstrationError, ParameterError
from repertoire.learning.diagram import segment_edit_distance
from repertoire.learning.recognition import Recognition, as_demonstration


def label_scores(
    truth: Sequence[str] | np.ndarray,
    raw: Sequence[str] | np.ndarray,
    final: Sequence[str] | np.ndarray,
    sequence: Sequence[str] | None = None,
) -> dict[str, Any]:
    """Frame accuracies of raw and final labels, the true sequence, and the edit distance.

    ``sequence`` is the recognised behavior sequence (a diagram's); by default the final
    labels with repeats collapsed. Values are unrounded; ``recognition_scores`` rounds them.
    """
    from repertoire.demonstration.record_manip import label_sequence

    truth, raw, final = (np.asarray(v).astype(str) for v in (truth, raw, final))
    if not len(truth) == len(raw) == len(final):
        raise ParameterError(
            f"{len(truth)} true labels but {len(raw)} raw and {len(final)} "
            "final ones; score labels of one demonstration"
        )
    true_sequence = label_sequence(truth)
    found = label_sequence(final) if sequence is None else list(sequence)
    return {
        "frame_accuracy_raw": float(np.mean(raw == truth)),
        "frame_accuracy_final": float(np.mean(final == truth)),
        "true_sequence": true_sequence,
        "segment_edit_distance": int(segment_edit_distance(found, true_sequence)),
    }


def recognition_scores(result: Recognition, demo: Any) -> dict[str, Any]:
    """How well ``result`` matches the labels of the demonstration it was recognised in.

    ``frame_accuracy_raw`` and ``frame_accuracy_final`` (fraction of rows whose raw / final
    label is the demonstrated one, rounded to 4 digits), ``true_sequence`` (the demonstrated
    behaviors with repeats collapsed) and ``segment_edit_distance`` (Levenshtein distance of
    the diagram's sequence to it): the figures ``repertoire recognize`` prints.
    """
    demo = as_demonstration(demo)
    if not demo.has("label"):
        raise DemonstrationError(
            f"{demo.name} has no 'label' column, so there is nothing to "
            "score the recognition against; score a labelled recording"
        )
    truth = np.asarray(demo.column("label")).astype(str)
    scores = label_scores(truth, result.raw, result.final, result.diagram.sequence)
    for key in ("frame_accuracy_raw", "frame_accuracy_final"):
        scores[key] = round(scores[key], 4)
    return scores
