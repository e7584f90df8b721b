"""BehaviorDiagram: segments from labels, XML round trip, the Fig. 3 drawing, edit distance."""

import numpy as np
import pytest

from repertoire.errors import DiagramError, ParameterError
from repertoire.learning.diagram import (
    BehaviorDiagram,
    DiagramSegment,
    segment_edit_distance,
)

LABELS = ["stand-still"] * 5 + ["force-following"] * 10 + ["turning"] * 3 + ["stand-still"] * 2


def _diagram():
    t = np.arange(len(LABELS)) * 0.02
    return t, BehaviorDiagram.from_labels(t, LABELS, task="door")


def test_segments_from_labels():
    t, diagram = _diagram()
    assert diagram.sequence == ["stand-still", "force-following", "turning", "stand-still"]
    assert diagram.segments[1].start == pytest.approx(0.10)
    assert diagram.segments[1].end == pytest.approx(0.30)
    assert diagram.segments[-1].end == pytest.approx(t[-1] + 0.02)
    assert list(diagram.labels_at(t)) == LABELS


def test_xml_round_trip_in_the_behavior_database_family(tmp_path):
    _, diagram = _diagram()
    segments = [
        DiagramSegment(s.label, s.start, s.end, {"confidence": 0.9}) for s in diagram.segments
    ]
    diagram = BehaviorDiagram(segments, "door", {"svm": "linear"})
    path = diagram.to_xml(tmp_path / "door.xml")
    text = path.read_text()
    assert "<BEHAVIORS" in text and "<SEQUENCE>" in text and "<PRECOND>" in text
    back = BehaviorDiagram.from_xml(path)
    assert back.sequence == diagram.sequence and back.task == "door"
    assert back.segments[2].start == diagram.segments[2].start
    assert back.segments[0].conditions == {"confidence": 0.9}
    assert back.meta == {"svm": "linear"}
    assert not list(tmp_path.glob(".door.xml*"))


@pytest.mark.parametrize(
    "text,needle",
    [
        ("<BEHAVIORS><BEHAVIOR", "not well-formed"),
        ("<ROBOT/>", "not a behavior diagram"),
        (
            (
                '<BEHAVIORS><BEHAVIOR name="x"><SEQUENCE><BEHAVIOR name="a" start="zero" end="1"/>'
                "</SEQUENCE></BEHAVIOR></BEHAVIORS>"
            ),
            "not a number",
        ),
    ],
)
def test_malformed_xml_is_one_clear_line(tmp_path, text, needle):
    path = tmp_path / "bad.xml"
    path.write_text(text)
    with pytest.raises(DiagramError, match=needle) as err:
        BehaviorDiagram.from_xml(path)
    assert "\n" not in str(err.value)


def test_plot_like_fig_3(tmp_path):
    t, diagram = _diagram()
    raw = list(LABELS)
    raw[7] = "turning"
    out = diagram.plot(
        tmp_path / "fig3.png", t, demonstrated=LABELS, raw=raw, final=diagram.labels_at(t)
    )
    assert out.is_file() and out.stat().st_size > 5_000


def test_edit_distance():
    _, diagram = _diagram()
    assert segment_edit_distance(diagram, diagram.sequence) == 0
    assert segment_edit_distance(["a", "b", "c"], ["a", "c"]) == 1
    assert segment_edit_distance(["a", "b"], ["b", "a"]) == 2
    assert segment_edit_distance([], ["a"]) == 1


def test_a_short_hesitation_inside_one_behavior_is_joined_with_it():
    t = np.arange(0.0, 10.0, 0.1)
    labels = np.array(
        ["stand-still"] * 10
        + ["force-following"] * 20
        + ["stand-still"] * 5
        + ["force-following"] * 25
        + ["turning"] * 30
        + ["stand-still"] * 10
    )
    diagram = BehaviorDiagram.from_labels(t, labels)
    assert len(diagram) == 6
    joined = diagram.without_pauses(1.0)
    assert joined.sequence == ["stand-still", "force-following", "turning", "stand-still"]
    follow = joined.segments[1]
    assert follow.start == pytest.approx(1.0) and follow.end == pytest.approx(6.0)
    # a pause as long as the limit, or at the start and end, is a task step and stays
    assert diagram.without_pauses(0.5).sequence == diagram.sequence
    assert joined.segments[0].label == joined.segments[-1].label == "stand-still"
    with pytest.raises(ParameterError):
        diagram.without_pauses(-1.0)
