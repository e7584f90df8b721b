"""Behavior diagram files with contents an executor cannot run: refused when read.

Issue 17, class 9 (NaN or negative switching parameters, an unknown XML encoding
declaration, metadata of the wrong type found only after the whole simulation ran) and 13
(infinite switching conditions ran).
"""

import os
import threading

import pytest

from repertoire.errors import DiagramError
from repertoire.learning.diagram import BehaviorDiagram, DiagramSegment
from repertoire.validation import MAX_JSON_DEPTH

SEGMENT = '<BEHAVIOR name="stand-still" index="0" start="0.0" end="1.0">{conditions}</BEHAVIOR>'


def _xml(conditions="", meta=None, declaration='<?xml version="1.0" encoding="UTF-8"?>'):
    meta_xml = f"<META>{meta}</META>" if meta is not None else ""
    return (
        f'{declaration}<BEHAVIORS format="repertoire.diagram/1"><BEHAVIOR name="door" '
        f'type="sequence"><VARIABLES />{meta_xml}<SEQUENCE>'
        f"{SEGMENT.format(conditions=conditions)}</SEQUENCE></BEHAVIOR></BEHAVIORS>"
    )


def _condition(name, value):
    return f'<CONDITION name="{name}" value="{value}" />'


def _refused(tmp_path, text, *needles):
    path = tmp_path / "d.xml"
    path.write_bytes(text.encode() if isinstance(text, str) else text)
    with pytest.raises(DiagramError) as caught:
        BehaviorDiagram.from_xml(path)
    message = str(caught.value)
    assert "\n" not in message and len(message) < 500, message
    for needle in needles:
        assert needle in message, message
    return message


def test_a_good_diagram_reads(tmp_path):
    path = tmp_path / "d.xml"
    path.write_text(_xml(_condition("duration", 1.0) + _condition("grasp_offset.x", -0.02)))
    diagram = BehaviorDiagram.from_xml(path)
    assert diagram.segments[0].conditions == {"duration": 1.0, "grasp_offset.x": -0.02}


def test_a_written_diagram_reads_back(tmp_path):
    diagram = BehaviorDiagram(
        [DiagramSegment("pulling", 0.0, 1.0, {"door_angle": 1.2, "goal": 0.0})], "door", {"a": 1}
    )
    assert BehaviorDiagram.from_xml(diagram.to_xml(tmp_path / "d.xml")) == diagram


@pytest.mark.parametrize("value", ["nan", "inf", "-inf", "1e999"])
def test_non_finite_switching_conditions(tmp_path, value):
    _refused(tmp_path, _xml(_condition("door_angle", value)), "door_angle", "finite")


@pytest.mark.parametrize("name", ["duration", "contact_force", "stall_time", "close_distance"])
def test_negative_switching_parameters(tmp_path, name):
    _refused(tmp_path, _xml(_condition(name, -1.0)), name, ">= 0")


def test_an_unknown_goal_code(tmp_path):
    _refused(tmp_path, _xml(_condition("goal", 7)), "goal", "one of 0")


def test_a_condition_without_a_name(tmp_path):
    _refused(tmp_path, _xml('<CONDITION value="1.0" />'), "no name")


def test_an_unknown_encoding_declaration(tmp_path):
    text = _xml(declaration='<?xml version="1.0" encoding="klingon-8"?>')
    _refused(tmp_path, text, "encoding", "klingon-8", "UTF-8")


def test_a_dtd_with_entities_is_refused(tmp_path):
    text = '<?xml version="1.0"?><!DOCTYPE x [<!ENTITY a "b">]>' + _xml(declaration="")
    _refused(tmp_path, text, "DOCTYPE")


@pytest.mark.parametrize(
    "meta, needle",
    [
        ("[1, 2]", "must be a JSON object"),
        ('"text"', "must be a JSON object"),
        ('{"labels": "stand-still"}', "labels"),
        ("{not json", "not valid JSON"),
    ],
)
def test_metadata_of_the_wrong_type_is_refused_at_load(tmp_path, meta, needle):
    _refused(tmp_path, _xml(meta=meta), "META", needle)


def test_metadata_nested_too_deep(tmp_path):
    _refused(tmp_path, _xml(meta="[" * 5000 + "]" * 5000), f"at most {MAX_JSON_DEPTH}")


def test_a_folder(tmp_path):
    with pytest.raises(DiagramError, match="is a folder"):
        BehaviorDiagram.from_xml(tmp_path)


def test_a_fifo_does_not_hang(tmp_path):
    fifo = tmp_path / "d.xml"
    os.mkfifo(fifo)
    done = []

    def load():
        with pytest.raises(DiagramError, match="FIFO"):
            BehaviorDiagram.from_xml(fifo)
        done.append(True)

    worker = threading.Thread(target=load, daemon=True)
    worker.start()
    worker.join(10)
    assert done, "reading a FIFO as a diagram hung"
