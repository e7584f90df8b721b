"""Behavior graphs: every kind of problem is named by node and port, good graphs pass."""

from typing import ClassVar

import pytest

from repertoire.programs.actions import ActionPrimitive, Status, Step
from repertoire.programs.database import BehaviorDatabase
from repertoire.programs.graph import (
    Edge,
    Graph,
    GraphError,
    Input,
    InterfacePort,
    Node,
    check,
    validate,
    wire_refusal,
)
from repertoire.programs.ports import Port
from repertoire.programs.registry import register_primitive


@register_primitive
class CaptureHand(ActionPrimitive):
    """Test: a hand camera image."""

    name: ClassVar[str] = "TEST_CAPTURE_HAND"
    outputs: ClassVar[tuple[Port, ...]] = (Port("image", "HandImage"),)

    def run(self, tick):
        return Step(Status.SUCCESS)


@register_primitive
class Similar(ActionPrimitive):
    """Test: compares an image with a stored one."""

    name: ClassVar[str] = "TEST_SIMILAR"
    inputs: ClassVar[tuple[Port, ...]] = (Port("image", "Image"),)
    outputs: ClassVar[tuple[Port, ...]] = (Port("same", "Bool"),)

    def run(self, tick):
        return Step(Status.SUCCESS)


@register_primitive
class Passthrough(ActionPrimitive):
    """Test: an untyped output."""

    name: ClassVar[str] = "TEST_PASS"
    inputs: ClassVar[tuple[Port, ...]] = (Port("value", "Any", required=False),)
    outputs: ClassVar[tuple[Port, ...]] = (Port("value", "Any"),)

    def run(self, tick):
        return Step(Status.SUCCESS)


def sort_graph() -> Graph:
    return Graph(
        "look",
        {
            "look": Node("look", primitive="TEST_CAPTURE_HAND"),
            "same": Node(
                "same", primitive="TEST_SIMILAR", inputs={"image": Input("image", "look.image")}
            ),
            "if": Node(
                "if", control="branch", inputs={"condition": Input("condition", "same.same")}
            ),
            "left": Node(
                "left", primitive="MOVE_TO", inputs={"place": Input("place", value="1,2,0")}
            ),
            "right": Node(
                "right", primitive="MOVE_TO", inputs={"place": Input("place", value="3,2,0")}
            ),
        },
        [
            Edge("look", "same"),
            Edge("same", "if"),
            Edge("if", "left", "true"),
            Edge("if", "right", "false"),
        ],
    )


def messages(graph, db=None):
    return [str(p) for p in validate(graph, db)]


def test_the_sort_behavior_is_valid():
    assert validate(sort_graph()) == []


def test_a_type_mismatch_names_both_types_and_both_ports():
    graph = sort_graph()
    graph.nodes["left"].inputs["place"] = Input("place", "look.image")
    (problem,) = validate(graph)
    assert problem.where == "program/left.place"
    assert (
        "Place" in problem.message
        and "HandImage" in problem.message
        and "look.image" in problem.message
    )


def test_an_any_entry_is_fixed_by_its_first_typed_user():
    graph = Graph(
        "p",
        {
            "p": Node("p", primitive="TEST_PASS"),
            "a": Node("a", primitive="TEST_SIMILAR", inputs={"image": Input("image", "p.value")}),
            "b": Node("b", primitive="MOVE_TO", inputs={"place": Input("place", "p.value")}),
        },
        [Edge("p", "a"), Edge("a", "b")],
    )
    (problem,) = validate(graph)
    assert problem.where == "program/b.place"
    assert "fixed by a.image" in problem.message and "Image" in problem.message


def test_unknown_port_and_primitive_names_get_the_closest_names():
    graph = sort_graph()
    graph.nodes["same"].inputs = {"imag": Input("imag", "look.image")}
    graph.nodes["look"].primitive = "TEST_CAPTURE_HANDS"
    text = " | ".join(messages(graph))
    assert "no input 'imag' (did you mean image?)" in text
    assert "unknown primitive 'TEST_CAPTURE_HANDS' (did you mean TEST_CAPTURE_HAND" in text


def test_a_missing_mandatory_input_is_refused():
    graph = sort_graph()
    graph.nodes["same"].inputs = {}
    assert messages(graph) == ["program/same.image: mandatory input image (Image) is not wired"]


def test_a_control_cycle_is_refused_with_its_path():
    graph = sort_graph()
    graph.edges.append(Edge("left", "look"))
    assert any("control cycle look -> same -> if -> left -> look" in m for m in messages(graph))


def test_dangling_edges_and_wires_are_named():
    graph = sort_graph()
    graph.edges.append(Edge("right", "gone"))
    graph.nodes["same"].inputs["image"] = Input("image", "camera.image")
    text = " | ".join(messages(graph))
    assert "dangling edge: there is no node 'gone'" in text
    assert "dangling wire from camera.image" in text


def test_a_wire_from_a_node_that_runs_later_is_refused():
    graph = sort_graph()
    graph.nodes["look"].inputs = {}
    graph.nodes["left"].inputs["place"] = Input("place", "right.reached")
    assert any("right.reached does not run before left" in m for m in messages(graph))


def test_branch_edges_only_leave_branches():
    graph = sort_graph()
    graph.edges.append(Edge("left", "right", "true"))
    assert any("only a branch has true edges" in m for m in messages(graph))


def test_wire_refusal_is_the_editors_green_and_grey():
    graph = sort_graph()
    assert wire_refusal(graph, "look.image", "same.image") is None
    assert "type mismatch" in wire_refusal(graph, "look.image", "left.place")
    assert "no input 'places'" in wire_refusal(graph, "look.image", "left.places")


def test_nested_behaviors_are_checked_inside_and_must_not_contain_themselves():
    db = BehaviorDatabase()
    from repertoire.programs.database import Behavior
    from repertoire.programs.strips import Signature

    inner = Graph(
        "go",
        {"go": Node("go", primitive="MOVE_TO", inputs={"place": Input("place", "$to")})},
        inputs=[InterfacePort("to", "Place")],
    )
    db.add(Behavior(Signature("GO"), inner))
    outer = Graph("g", {"g": Node("g", behavior="GO", inputs={"to": Input("to", value="1,1")})})
    assert validate(outer, db) == []
    outer.nodes["g"].inputs = {"to": Input("to", value="oops")}
    assert "g.to" in messages(outer, db)[0]
    db.add(Behavior(Signature("LOOP"), Graph("l", {"l": Node("l", behavior="LOOP")})))
    loop = Graph("x", {"x": Node("x", behavior="LOOP")})
    assert any("contains itself" in m for m in messages(loop, db))


def test_check_raises_one_line_with_the_count():
    graph = sort_graph()
    graph.nodes["same"].inputs = {}
    graph.edges.append(Edge("right", "gone"))
    with pytest.raises(GraphError, match=r"and 1 more problems"):
        check(graph)


def test_connect_makes_a_wire_only_when_it_fits():
    from repertoire.programs.graph import connect

    graph = sort_graph()
    graph.nodes["same"].inputs = {}
    connect(graph, "look.image", "same.image")
    assert graph.nodes["same"].inputs["image"].source == "look.image"
    with pytest.raises(GraphError, match="cannot wire look.image into left.place: type mismatch"):
        connect(graph, "look.image", "left.place")
    assert graph.nodes["left"].inputs["place"].value == "1,2,0"  # left as it was


def test_an_unknown_behavior_without_a_database_says_to_give_one():
    graph = Graph("a", {"a": Node("a", behavior="POUR_MILK")})
    assert "give the behavior database: --db" in messages(graph)[0]


def test_input_states_are_the_editors_green_and_grey_for_one_output():
    from repertoire.programs.graph import input_states

    states = input_states(sort_graph(), "look.image")
    assert states["same.image"] is None  # green: an Image input takes a HandImage
    assert "type mismatch" in states["left.place"]  # grey, with the reason as its tooltip
    assert set(states) == {"same.image", "if.condition", "left.place", "right.place"}
    assert "Bool" in states["if.condition"] and "HandImage" in states["if.condition"]
