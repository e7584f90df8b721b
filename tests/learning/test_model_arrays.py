"""Recognition model files whose header or arrays are wrong: one ModelError each, at load.

Issue 17, classes 5 (a header nested too deep or holding a 5,000-digit integer), 10 (arrays
of the wrong rank, unknown feature names, non-numeric means) and 13 (NaN means or zero
scales, which labelled every frame "stand-still" and exited 0).
"""

import sys
from pathlib import Path

import numpy as np
import pytest

from repertoire.errors import ModelError
from repertoire.learning.recognition import BehaviorRecognizer
from repertoire.validation import MAX_INT_DIGITS, MAX_JSON_DEPTH

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "fuzz"))
from valid_files import recognizer_bytes, recognizer_parts


def _refused(tmp_path, data, *needles):
    path = tmp_path / "m.model"
    path.write_bytes(data)
    with pytest.raises(ModelError) as caught:
        BehaviorRecognizer.load(path)
    message = str(caught.value)
    assert "\n" not in message and len(message) < 500, message
    for needle in needles:
        assert needle in message, message
    return message


@pytest.mark.parametrize("svm", ["linear", "rbf"])
def test_the_valid_model_loads(tmp_path, svm):
    path = tmp_path / "m.model"
    path.write_bytes(recognizer_bytes(*recognizer_parts(svm)))
    model = BehaviorRecognizer.load(path)
    assert model.labels_ == ["stand-still", "pulling"]
    scores = model.decision_from_features(np.zeros((4, 3)))
    assert scores.shape == (4, 2) and np.all(np.isfinite(scores))


def test_support_vectors_of_the_wrong_rank(tmp_path):
    header, arrays = recognizer_parts("rbf")
    arrays["support"] = arrays["support"].ravel()
    _refused(tmp_path, recognizer_bytes(header, arrays), "support", "rank 2")


def test_support_vectors_of_the_wrong_width(tmp_path):
    header, arrays = recognizer_parts("rbf")
    arrays["support"] = np.zeros((4, 5))
    _refused(tmp_path, recognizer_bytes(header, arrays), "support", "shape")


def test_an_unknown_feature_name(tmp_path):
    header, arrays = recognizer_parts()
    header["features"][1] = "telepathy"
    _refused(tmp_path, recognizer_bytes(header, arrays), "telepathy", "no feature column")


def test_a_non_numeric_mean(tmp_path):
    header, arrays = recognizer_parts()
    arrays["mean"] = np.array(["a", "b", "c"])
    _refused(tmp_path, recognizer_bytes(header, arrays), "mean", "numbers")


def test_nan_means(tmp_path):
    header, arrays = recognizer_parts()
    arrays["mean"] = np.array([0.0, np.nan, 0.0])
    _refused(tmp_path, recognizer_bytes(header, arrays), "mean", "NaN")


def test_zero_scales(tmp_path):
    header, arrays = recognizer_parts()
    arrays["scale"] = np.array([1.0, 0.0, 1.0])
    _refused(tmp_path, recognizer_bytes(header, arrays), "scale", "zeros")


def test_means_of_another_length_than_the_features(tmp_path):
    header, arrays = recognizer_parts()
    arrays["mean"] = np.zeros(5)
    _refused(tmp_path, recognizer_bytes(header, arrays), "mean", "shape")


def test_a_dual_with_too_few_columns(tmp_path):
    header, arrays = recognizer_parts()
    header["labels"] = ["a", "b", "c"]
    _refused(tmp_path, recognizer_bytes(header, arrays), "dual", "3 labels")


@pytest.mark.parametrize(
    "key, value, needle",
    [
        ("labels", "stand-still", "labels must be a list"),
        ("labels", [], "labels must be distinct"),
        ("rate", 0, "rate must be a positive"),
        ("rate", float("nan"), "rate must be a positive"),
        ("gamma", "wide", "gamma must be"),
        ("params", {"svm": "quantum"}, "unknown svm"),
        ("params", {"window": "ten"}, "params"),
        ("params", {"teleport": 1}, "unknown parameter"),
        ("params", [1, 2], "params must be an object"),
    ],
)
def test_header_values_of_the_wrong_type(tmp_path, key, value, needle):
    header, arrays = recognizer_parts()
    header[key] = value
    _refused(tmp_path, recognizer_bytes(header, arrays), needle)


def test_a_missing_array(tmp_path):
    header, arrays = recognizer_parts()
    del arrays["scale"]
    _refused(tmp_path, recognizer_bytes(header, arrays), "incomplete", "scale")


def test_a_header_nested_too_deep(tmp_path):
    header, arrays = recognizer_parts()
    header["params"] = {"pool": 0}
    data = recognizer_bytes(header, arrays)
    import io
    import json

    deep = json.dumps(header).replace('"pool": 0', '"pool": ' + "[" * 5000 + "]" * 5000)
    buffer = io.BytesIO()
    np.savez_compressed(buffer, header=np.array(deep), **arrays)
    _refused(tmp_path, buffer.getvalue(), f"at most {MAX_JSON_DEPTH}")
    assert data


def test_a_header_with_a_5000_digit_integer(tmp_path):
    import io
    import json

    header, arrays = recognizer_parts()
    text = json.dumps(header).replace('"rate": 50.0', '"rate": ' + "7" * 5000)
    buffer = io.BytesIO()
    np.savez_compressed(buffer, header=np.array(text), **arrays)
    message = _refused(tmp_path, buffer.getvalue(), f"at most {MAX_INT_DIGITS}")
    assert "7777777777" not in message


def test_a_folder(tmp_path):
    with pytest.raises(ModelError, match="is a folder"):
        BehaviorRecognizer.load(tmp_path)


def test_dev_zero():
    with pytest.raises(ModelError, match="a device"):
        BehaviorRecognizer.load("/dev/zero")
