"""Fuzzing the validation layer itself: any text through the JSON and YAML parsers, any value
through ``shown``, any stored run through the saved-run reader.

Property: a RepertoireError (one short line) or a value; ``shown`` is always short.
"""

import json

import pytest
from hypothesis import given
from hypothesis import strategies as st
from mutations import FUZZ, JSON_VALUES, mutated_bytes

from repertoire import program_api
from repertoire.errors import RepertoireError
from repertoire.validation import MAX_SHOWN_CHARS, parse_json, parse_yaml, shown


def _one_line(call):
    try:
        return call()
    except RepertoireError as error:
        assert "\n" not in str(error) and len(str(error)) < 1000
        return None


@FUZZ
@given(data=st.binary(max_size=300) | st.text(max_size=300).map(str.encode))
def test_any_bytes_as_json(data):
    _one_line(lambda: parse_json(data, source="f.json"))


@FUZZ
@given(doc=JSON_VALUES, data=st.data())
def test_mutated_json(doc, data):
    text = data.draw(mutated_bytes(json.dumps(doc).encode()))
    _one_line(lambda: parse_json(text, source="f.json"))


@FUZZ
@given(text=st.text(max_size=300))
def test_any_text_as_yaml(text):
    _one_line(lambda: parse_yaml(text, source="f.yaml"))


@FUZZ
@given(value=JSON_VALUES | st.integers() | st.binary())
def test_shown_is_short_and_never_fails(value):
    assert len(shown(value)) <= MAX_SHOWN_CHARS


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    return tmp_path_factory.mktemp("saved")


@FUZZ
@given(doc=JSON_VALUES)
def test_any_json_as_a_saved_run(folder, doc):
    saved = folder / "p.run.json"
    saved.write_text(json.dumps(doc))
    _one_line(lambda: program_api._saved(saved))
