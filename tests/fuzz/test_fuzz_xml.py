"""Fuzzing the XML loaders: behavior diagrams, programs and behavior databases.

Property: ``BehaviorDiagram.from_xml``, ``load_program`` and ``load_database`` return an
object or raise a RepertoireError, for mutated valid files, random element trees, random
switching-condition values and random ``<META>`` JSON.
"""

import json
import math
from pathlib import Path
from xml.sax.saxutils import escape, quoteattr

import pytest
from hypothesis import given
from hypothesis import strategies as st
from mutations import EXTREME_NUMBERS, FUZZ, JSON_VALUES, mutated_bytes
from valid_files import write_diagram

from repertoire.errors import RepertoireError
from repertoire.learning.diagram import BehaviorDiagram
from repertoire.program_api import check_program, load_database, load_program

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "programs"
TAGS = st.sampled_from(
    ["BEHAVIORS", "BEHAVIOR", "SEQUENCE", "CONDITION", "META", "PROGRAM", "NODE", "EDGE", "X"]
)
ATTRS = st.dictionaries(
    st.sampled_from(["name", "start", "end", "value", "type", "id", "from", "to", "format"]),
    st.text(max_size=8) | EXTREME_NUMBERS.map(str),
    max_size=3,
)


@st.composite
def elements(draw, depth=0):
    """A random XML element as text: a known or unknown tag, attributes, text, children."""
    tag = draw(TAGS)
    attrs = "".join(f" {k}={quoteattr(v)}" for k, v in draw(ATTRS).items())
    children = draw(st.lists(elements(depth + 1), max_size=3)) if depth < 4 else []
    text = escape(draw(st.text(max_size=10)))
    return f"<{tag}{attrs}>{text}{''.join(children)}</{tag}>"


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    folder = tmp_path_factory.mktemp("xml")
    write_diagram(folder)
    return folder


def _diagram(path):
    try:
        diagram = BehaviorDiagram.from_xml(path)
    except RepertoireError as error:
        assert "\n" not in str(error) and len(str(error)) < 1000
        return
    assert isinstance(diagram.meta, dict)
    for segment in diagram.segments:
        assert all(math.isfinite(v) for v in segment.conditions.values())


def _program(path, database=None):
    try:
        program = load_program(path)
        check_program(program, database)
    except RepertoireError as error:
        assert "\n" not in str(error) and len(str(error)) < 1000


def _database(path):
    try:
        load_database(path)
    except RepertoireError as error:
        assert "\n" not in str(error) and len(str(error)) < 1000


@FUZZ
@given(data=st.data())
def test_mutated_diagram(folder, data):
    good = (folder / "door.xml").read_bytes()
    (folder / "mutated.xml").write_bytes(data.draw(mutated_bytes(good)))
    _diagram(folder / "mutated.xml")


@FUZZ
@given(value=EXTREME_NUMBERS | st.floats() | st.text(max_size=6), name=st.text(max_size=12))
def test_random_switching_conditions(folder, value, name):
    text = (folder / "door.xml").read_text()
    text = text.replace(
        '<CONDITION name="goal" value="1.0" />',
        f"<CONDITION name={quoteattr(name)} value={quoteattr(str(value))} />",
    )
    (folder / "cond.xml").write_text(text)
    _diagram(folder / "cond.xml")


@FUZZ
@given(meta=JSON_VALUES)
def test_random_meta(folder, meta):
    text = (folder / "door.xml").read_text()
    start, end = text.index("<META>") + len("<META>"), text.index("</META>")
    (folder / "meta.xml").write_text(text[:start] + escape(json.dumps(meta)) + text[end:])
    _diagram(folder / "meta.xml")


@FUZZ
@given(root=elements())
def test_random_trees_as_a_diagram_a_program_and_a_database(folder, root):
    (folder / "tree.xml").write_text(root)
    _diagram(folder / "tree.xml")
    _program(folder / "tree.xml")
    _database(folder / "tree.xml")


@FUZZ
@given(data=st.data())
def test_mutated_program_and_database(folder, data):
    for name in ("pour.xml", "kitchen.xml"):
        mutated = data.draw(mutated_bytes((EXAMPLES / name).read_bytes()))
        (folder / name).write_bytes(mutated)
    _program(folder / "pour.xml")
    _database(folder / "kitchen.xml")
