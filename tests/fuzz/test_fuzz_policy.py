"""Fuzzing the policy loader: mutated policy files, one field replaced, random JSON.

Property: ``FusionPolicy.load`` returns a policy or raises a RepertoireError.
"""

import json

import pytest
from hypothesis import given
from hypothesis import strategies as st
from mutations import FUZZ, JSON_VALUES, mutated_bytes, replaced_field
from valid_files import write_policy

from repertoire.behaviors.policy import FusionPolicy
from repertoire.errors import RepertoireError


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    folder = tmp_path_factory.mktemp("policy")
    write_policy(folder)
    return folder


def _load(path):
    try:
        policy = FusionPolicy.load(path)
    except RepertoireError as error:
        assert "\n" not in str(error) and len(str(error)) < 1000
        return
    assert policy.names


@FUZZ
@given(data=st.data())
def test_mutated_policy_file(folder, data):
    good = (folder / "policy.json").read_bytes()
    (folder / "mutated.json").write_bytes(data.draw(mutated_bytes(good)))
    _load(folder / "mutated.json")


@FUZZ
@given(data=st.data())
def test_one_field_replaced(folder, data):
    good = json.loads((folder / "policy.json").read_text())
    doc = data.draw(replaced_field(good))
    (folder / "field.json").write_text(json.dumps(doc))
    _load(folder / "field.json")


@FUZZ
@given(doc=JSON_VALUES)
def test_random_json(folder, doc):
    (folder / "random.json").write_text(json.dumps(doc))
    _load(folder / "random.json")


@FUZZ
@given(depth=st.integers(1, 3000), digits=st.integers(1, 6000))
def test_deep_nesting_and_long_integers(folder, depth, digits):
    good = json.loads((folder / "policy.json").read_text())
    text = json.dumps({**good, "metadata": {"x": "HOLE"}})
    text = text.replace('"HOLE"', "[" * depth + "1" * digits + "]" * depth)
    (folder / "deep.json").write_text(text)
    _load(folder / "deep.json")
