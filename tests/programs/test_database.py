"""The XML behavior database and program files: the paper's form, safe parsing, line numbers,
a byte-stable round trip, and the RELAX NG schema."""

from pathlib import Path

import pytest
from lxml import etree

from repertoire.programs.database import SCHEMA, BehaviorDatabase, DatabaseError, Program
from repertoire.programs.strips import Atom
from repertoire.programs.xml_io import XmlError

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "programs"


def schema():
    return etree.RelaxNG(etree.parse(str(SCHEMA)))


def test_the_example_database_reads_in_the_papers_form():
    db = BehaviorDatabase.read(EXAMPLES / "kitchen.xml")
    go = db.get("GO_TO_KITCHEN").signature
    assert [v.name for v in go.variables] == ["?from"]
    assert go.precond == (Atom("at", ("?from",)),)
    assert Atom("at", ("?from",), positive=False) in go.effect
    assert Atom("at", ("kitchen",)) in go.effect
    assert db.get("GO_TO_KITCHEN").body.nodes["drive"].primitive == "MOVE_TO"


@pytest.mark.parametrize("name", ["kitchen.xml", "pour.xml"])
def test_example_files_are_byte_stable_and_valid_against_the_schema(name, tmp_path):
    source = EXAMPLES / name
    kind = BehaviorDatabase if name == "kitchen.xml" else Program
    loaded = kind.read(source)
    assert loaded.to_xml().encode() == source.read_bytes()
    out = tmp_path / name
    loaded.write(out)
    assert kind.read(out).to_xml().encode() == out.read_bytes()
    assert schema().validate(etree.parse(str(out))), schema().error_log


def test_the_schema_refuses_what_the_format_does_not_allow(tmp_path):
    bad = tmp_path / "bad.xml"
    bad.write_text('<PROGRAM><BODY><NODE id="a" primitive="X" behavior="Y"/></BODY></PROGRAM>')
    assert not schema().validate(etree.parse(str(bad)))


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "db.xml"
    path.write_text(text)
    return path


def test_malformed_xml_names_the_line(tmp_path):
    path = write(tmp_path, "<BEHAVIORS>\n  <BEHAVIOR name='a'>\n</BEHAVIORS>\n")
    with pytest.raises(XmlError, match=r"line 3: malformed XML"):
        BehaviorDatabase.read(path)


def test_entity_expansion_is_refused_before_anything_expands(tmp_path):
    laughs = (
        '<?xml version="1.0"?>\n<!DOCTYPE lolz [\n <!ENTITY lol "lol">\n'
        ' <!ENTITY lol2 "&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;">\n]>\n'
        "<BEHAVIORS>&lol2;</BEHAVIORS>\n"
    )
    with pytest.raises(XmlError, match=r"line 2: refused DTDForbidden"):
        BehaviorDatabase.read(write(tmp_path, laughs))


def test_external_entities_never_open_the_file(tmp_path):
    secret = tmp_path / "secret.txt"
    secret.write_text("TOP-SECRET")
    xxe = f'<?xml version="1.0"?>\n<!DOCTYPE x [<!ENTITY e SYSTEM "file://{secret}">]>\n<PROGRAM>&e;</PROGRAM>\n'
    with pytest.raises(XmlError) as info:
        Program.read(write(tmp_path, xxe))
    assert "TOP-SECRET" not in str(info.value)


@pytest.mark.parametrize(
    "body, message",
    [
        ('<BEHAVIOR name="a" cost="-1"/>', r"line 2: cost='-1' must be a number >= 0"),
        (
            '<BEHAVIOR name="a"><EFFECT></EFFECT></BEHAVIOR>',
            r"line 2: <EFFECT> needs a predicate name",
        ),
        ('<BEHAVIOR name="a"><PRECOND>on a</PRECOND></BEHAVIOR>', r"put arguments in <VARIABLES>"),
        ('<BEHAVIOR name="a"/>\n<BEHAVIOR name="a"/>', r"line 3: behavior a is defined twice"),
        ("<BEHAVIOR/>", r"line 2: <BEHAVIOR> needs a name attribute"),
        (
            '<BEHAVIOR name="a"><VARIABLES>x - thing</VARIABLES></BEHAVIOR>',
            r"undeclared type thing",
        ),
        ("<THING/>", r"line 2: unexpected <THING>"),
    ],
)
def test_database_errors_name_the_line(tmp_path, body, message):
    with pytest.raises(DatabaseError, match=message):
        BehaviorDatabase.read(write(tmp_path, f"<BEHAVIORS>\n{body}\n</BEHAVIORS>\n"))


def test_undeclared_predicates_are_refused_when_predicates_are_declared(tmp_path):
    text = (
        '<BEHAVIORS>\n<PREDICATES><PREDICATE name="at"/></PREDICATES>\n'
        '<BEHAVIOR name="a"><EFFECT>hold</EFFECT></BEHAVIOR>\n</BEHAVIORS>\n'
    )
    with pytest.raises(
        DatabaseError, match="line 3: behavior a uses the undeclared predicate hold"
    ):
        BehaviorDatabase.read(write(tmp_path, text))


@pytest.mark.parametrize(
    "text, message",
    [
        ("<BEHAVIORS/>", r"not <PROGRAM>; is this a program file"),
        ("<PROGRAM>\n</PROGRAM>", r"line 1: <PROGRAM> needs a <BODY>"),
        (
            '<PROGRAM><BODY>\n<NODE id="a"/></BODY></PROGRAM>',
            r"line 2: node a needs exactly one of",
        ),
        ('<PROGRAM><BODY>\n<NODE id="a b" primitive="WAIT"/></BODY></PROGRAM>', r"may hold only"),
        (
            '<PROGRAM><BODY><NODE id="a" primitive="WAIT" retries="x"/></BODY></PROGRAM>',
            "whole number",
        ),
        (
            '<PROGRAM><STATE>(at</STATE><BODY><NODE id="a" primitive="WAIT"/></BODY></PROGRAM>',
            "STATE",
        ),
        (
            '<PROGRAM><BODY><NODE id="a" primitive="WAIT"/></BODY><TRAINING>'
            '<TRAINED node="a" source="/etc/passwd" sha256="0"/></TRAINING></PROGRAM>',
            "inside the workspace",
        ),
    ],
)
def test_program_errors_name_the_line(tmp_path, text, message):
    with pytest.raises(DatabaseError, match=message):
        Program.read(write(tmp_path, text))


def test_a_missing_file_is_one_line(tmp_path):
    with pytest.raises(XmlError, match="does not exist"):
        Program.read(tmp_path / "nope.xml")


def test_added_behaviors_and_costs_survive_a_round_trip(tmp_path):
    from repertoire.programs.database import Behavior
    from repertoire.programs.strips import Signature

    db = BehaviorDatabase.read(EXAMPLES / "kitchen.xml")
    db.add(Behavior(Signature("DROP_OBJECT", effect=(Atom("holding", ("milk",), False),))))
    db.set_cost("GO_TO_STORE", 4.0)
    db.write(tmp_path / "db.xml")
    again = BehaviorDatabase.read(tmp_path / "db.xml")
    assert again.get("GO_TO_STORE").signature.cost == 4.0
    assert "DROP_OBJECT" in again.behaviors
    with pytest.raises(DatabaseError, match="exists already"):
        again.add(Behavior(Signature("DROP_OBJECT")))
