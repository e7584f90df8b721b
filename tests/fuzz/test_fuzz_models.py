"""Fuzzing the two model loaders: object models (vision) and recognition models.

Property: ``load_model`` and ``BehaviorRecognizer.load`` return a model or raise a
RepertoireError, for mutated archives, one header field replaced, and arrays of any shape,
rank and type in place of each member.
"""

import io
import json

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from mutations import FUZZ, mutated_bytes, replaced_field
from valid_files import recognizer_bytes, recognizer_parts, write_object_model

from repertoire.errors import RepertoireError
from repertoire.learning.recognition import BehaviorRecognizer
from repertoire.vision.model_file import load_model

ARRAYS = hnp.arrays(
    dtype=st.sampled_from([np.float64, np.float32, np.int64, np.uint8, np.bool_, "U3"]),
    shape=hnp.array_shapes(min_dims=0, max_dims=3, min_side=0, max_side=5),
)


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    folder = tmp_path_factory.mktemp("models")
    write_object_model(folder)
    return folder


def _object_model(path):
    try:
        model = load_model(path)
    except RepertoireError as error:
        assert "\n" not in str(error) and len(str(error)) < 1000
        return
    assert np.all(np.isfinite(model.points)) and model.points.shape[1] == 2


def _recognizer(path):
    try:
        model = BehaviorRecognizer.load(path)
    except RepertoireError as error:
        assert "\n" not in str(error) and len(str(error)) < 1000
        return
    scores = model.decision_from_features(np.zeros((3, len(model.features_))))
    assert scores.shape == (3, max(len(model.labels_), 2))


def _members(path):
    with np.load(path) as archive:
        return {name: archive[name] for name in archive.files}


def _npz(members):
    buffer = io.BytesIO()
    np.savez_compressed(buffer, **members)
    return buffer.getvalue()


@FUZZ
@given(data=st.data())
def test_mutated_object_model(folder, data):
    good = (folder / "cup.model").read_bytes()
    (folder / "mutated.model").write_bytes(data.draw(mutated_bytes(good, 3)))
    _object_model(folder / "mutated.model")


@FUZZ
@given(data=st.data())
def test_object_model_header_field_replaced(folder, data):
    members = _members(folder / "cup.model")
    header = json.loads(members["header"].tobytes())
    text = json.dumps(data.draw(replaced_field(header)))
    members["header"] = np.frombuffer(text.encode(), dtype=np.uint8)
    (folder / "header.model").write_bytes(_npz(members))
    _object_model(folder / "header.model")


@FUZZ
@given(data=st.data())
def test_object_model_member_replaced(folder, data):
    members = _members(folder / "cup.model")
    name = data.draw(st.sampled_from(sorted(members)))
    members[name] = data.draw(ARRAYS)
    (folder / "member.model").write_bytes(_npz(members))
    _object_model(folder / "member.model")


@FUZZ
@given(data=st.data(), svm=st.sampled_from(["linear", "rbf"]))
def test_recognizer_header_field_replaced(folder, data, svm):
    header, arrays = recognizer_parts(svm)
    (folder / "rec.model").write_bytes(recognizer_bytes(data.draw(replaced_field(header)), arrays))
    _recognizer(folder / "rec.model")


@FUZZ
@given(data=st.data(), svm=st.sampled_from(["linear", "rbf"]))
def test_recognizer_array_replaced(folder, data, svm):
    header, arrays = recognizer_parts(svm)
    name = data.draw(st.sampled_from(sorted(arrays)))
    if data.draw(st.booleans()):
        arrays[name] = data.draw(ARRAYS)
    else:
        del arrays[name]
    (folder / "rec.model").write_bytes(recognizer_bytes(header, arrays))
    _recognizer(folder / "rec.model")


@FUZZ
@given(data=st.data())
def test_mutated_recognizer(folder, data):
    good = recognizer_bytes(*recognizer_parts("rbf"))
    (folder / "mutated-rec.model").write_bytes(data.draw(mutated_bytes(good, 3)))
    _recognizer(folder / "mutated-rec.model")
