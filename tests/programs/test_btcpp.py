"""Export to BehaviorTree.CPP v4 XML: structure, models, data wiring, exact control flow."""

from __future__ import annotations

import itertools
import random
import xml.etree.ElementTree as ET
from typing import ClassVar

import pytest

from repertoire.programs.actions import ActionPrimitive, Status, Step
from repertoire.programs.btcpp import BtcppError, check_btcpp, export_btcpp
from repertoire.programs.graph import (
    Edge,
    Graph,
    GraphError,
    Input,
    InterfacePort,
    Node,
    validate,
    walk,
)
from repertoire.programs.ports import Port
from repertoire.programs.registry import register_primitive

lxml_etree = pytest.importorskip("lxml.etree")


class _Test(ActionPrimitive):
    def run(self, tick):
        return Step(Status.SUCCESS)


@register_primitive
class Beep(_Test):
    """Make a sound (a test primitive without ports)."""

    name = "TEST_BT_BEEP"


@register_primitive
class Look(_Test):
    """Take a picture with the hand camera."""

    name = "TEST_BT_LOOK"
    outputs = (Port("image", "HandImage", "the picture"),)


@register_primitive
class Recognise(_Test):
    """Find an object in a picture."""

    name = "TEST_BT_RECOGNISE"
    inputs = (Port("image", "Image", "where to look"), Port("object", "Text", "what to find"))
    outputs = (Port("found", "Bool", "whether it was found"), Port("pose", "Pose", "where it is"))


@register_primitive
class Grasp(_Test):
    """Grasp at a pose."""

    name = "TEST_BT_GRASP"
    inputs = (
        Port("pose", "Pose", "where to grasp"),
        Port("force", "Number", "how hard [N]", required=False, default="5"),
    )
    outputs = (Port("holding", "Bool", "whether something is held"),)


@register_primitive
class Goto(_Test):
    """Drive to a place."""

    name = "TEST_BT_GOTO"
    inputs = (Port("place", "Place", "where to go"),)


@register_primitive
class BadPort(_Test):
    """A primitive whose port name BT.CPP reserves."""

    name = "TEST_BT_BAD_PORT"
    inputs = (Port("name", "Text", "clashes with the instance name", required=False),)


@register_primitive
class Say(_Test):
    """Say something."""

    name = "TEST_BT_SAY"
    inputs = (Port("text", "Text", "what to say"),)


@register_primitive
class OutC(_Test):
    """Give a number."""

    name = "TEST_BT_OUT_C"
    outputs = (Port("c", "Number"),)


@register_primitive
class OutBC(_Test):
    """Give another number."""

    name = "TEST_BT_OUT_BC"
    outputs = (Port("b_c", "Number"),)


class Behaviors:
    """A tiny behavior database: name -> body."""

    def __init__(self, **graphs: Graph | None) -> None:
        self.graphs = graphs

    def behavior_graph(self, name):
        return self.graphs[name]

    def behavior_names(self):
        return list(self.graphs)


def pick_body() -> Graph:
    return Graph(
        start="grasp",
        nodes={
            "grasp": Node(
                "grasp", primitive="TEST_BT_GRASP", inputs={"pose": Input("pose", source="$pose")}
            ),
            "beep": Node("beep", primitive="TEST_BT_BEEP"),
        },
        edges=[Edge("grasp", "beep")],
        inputs=[InterfacePort("pose", "Pose", "where the object is")],
        outputs=[InterfacePort("holding", "Bool", "whether it holds it", source="grasp.holding")],
    )


RESOLVER = Behaviors(TEST_BT_PICK=pick_body())


def program() -> Graph:
    """open -> look (2 retries) -> rec (recovery: recover, rejoining) -> if found: left PICK,
    else right PICK -> done."""
    nodes = [
        Node("open", primitive="TEST_BT_BEEP"),
        Node("look", primitive="TEST_BT_LOOK", retries=2),
        Node(
            "rec",
            primitive="TEST_BT_RECOGNISE",
            inputs={
                "image": Input("image", source="look.image"),
                "object": Input("object", value="rice"),
            },
        ),
        Node("recover", primitive="TEST_BT_BEEP"),
        Node("if", control="branch", inputs={"condition": Input("condition", source="rec.found")}),
        Node("left", behavior="TEST_BT_PICK", inputs={"pose": Input("pose", source="rec.pose")}),
        Node("right", behavior="TEST_BT_PICK", inputs={"pose": Input("pose", value="0.6,0,0.9")}),
        Node("done", primitive="TEST_BT_BEEP"),
    ]
    edges = [
        Edge("open", "look"),
        Edge("look", "rec"),
        Edge("rec", "if"),
        Edge("rec", "recover", "failure"),
        Edge("recover", "if"),
        Edge("if", "left", "true"),
        Edge("if", "right", "false"),
        Edge("left", "done"),
        Edge("right", "done"),
    ]
    return Graph(start="open", nodes={n.id: n for n in nodes}, edges=edges)


def chain(*ids: str, primitive: str = "TEST_BT_BEEP") -> dict[str, Node]:
    return {i: Node(i, primitive=primitive) for i in ids}


def export(graph: Graph, resolver=RESOLVER, name: str = "TEST_BT_MAIN") -> str:
    assert validate(graph, resolver) == []
    text = export_btcpp(graph, resolver, name=name)
    assert check_btcpp(text) == []
    return text


def parse(text: str):
    return lxml_etree.fromstring(text.encode("utf-8"))


def main_root(doc):
    (tree,) = doc.xpath("/root/BehaviorTree[@ID=$id]", id=doc.get("main_tree_to_execute"))
    (node,) = list(tree)
    return node


# -- structure ----------------------------------------------------------------------------------


def test_the_file_has_a_root_one_tree_per_behavior_and_models():
    doc = parse(export(program()))
    assert doc.tag == "root"
    assert doc.get("BTCPP_format") == "4" and doc.get("main_tree_to_execute") == "TEST_BT_MAIN"
    assert [t.get("ID") for t in doc.findall("BehaviorTree")] == ["TEST_BT_MAIN", "TEST_BT_PICK"]
    models = doc.find("TreeNodesModel")
    assert [(m.tag, m.get("ID")) for m in models] == [
        ("Action", "TEST_BT_BEEP"),
        ("Action", "TEST_BT_GRASP"),
        ("Action", "TEST_BT_LOOK"),
        ("Action", "TEST_BT_RECOGNISE"),
        ("SubTree", "TEST_BT_PICK"),
    ]


def test_a_linear_chain_is_one_sequence():
    graph = Graph(start="a", nodes=chain("a", "b", "c"), edges=[Edge("a", "b"), Edge("b", "c")])
    root = main_root(parse(export(graph)))
    assert root.tag == "Sequence"
    assert [(c.tag, c.get("name")) for c in root] == [("TEST_BT_BEEP", n) for n in "abc"]


def test_a_single_node_is_the_tree_itself():
    root = main_root(parse(export(Graph(start="a", nodes=chain("a")))))
    assert root.tag == "TEST_BT_BEEP" and root.get("name") == "a"


def test_the_program_maps_to_sequence_retry_fallback_and_ifthenelse():
    root = main_root(parse(export(program())))
    assert root.tag == "Sequence"
    assert [c.tag for c in root] == [
        "TEST_BT_BEEP",
        "RetryUntilSuccessful",
        "Fallback",
        "IfThenElse",
        "TEST_BT_BEEP",
    ]
    retry = root[1]
    assert retry.get("num_attempts") == "3" and [c.get("name") for c in retry] == ["look"]
    fallback = root[2]  # the recovery rejoins at the branch: Fallback(rec, recover), then go on
    assert [(c.tag, c.get("name")) for c in fallback] == [
        ("TEST_BT_RECOGNISE", "rec"),
        ("TEST_BT_BEEP", "recover"),
    ]
    branch = root[3]
    assert branch.get("name") == "if"
    condition, yes, no = branch
    assert condition.tag == "ScriptCondition" and condition.get("code") == "rec_found == true"
    assert (yes.tag, yes.get("ID"), yes.get("name")) == ("SubTree", "TEST_BT_PICK", "left")
    assert (no.tag, no.get("ID"), no.get("name")) == ("SubTree", "TEST_BT_PICK", "right")


def test_a_failure_edge_in_the_middle_catches_only_that_node():
    # a -> b -> c, b fails -> r (which ends the behavior): c's failure must not start r
    nodes = chain("a", "b", "c", "r")
    edges = [Edge("a", "b"), Edge("b", "c"), Edge("b", "r", "failure")]
    root = main_root(parse(export(Graph(start="a", nodes=nodes, edges=edges))))
    assert [c.tag for c in root] == ["TEST_BT_BEEP", "IfThenElse"]
    assert [c.get("name") for c in root[1]] == ["b", "c", "r"]


def test_a_recovery_that_rejoins_is_a_fallback_in_the_chain():
    nodes = chain("a", "b", "c", "r")
    edges = [Edge("a", "b"), Edge("b", "c"), Edge("b", "r", "failure"), Edge("r", "c")]
    root = main_root(parse(export(Graph(start="a", nodes=nodes, edges=edges))))
    assert [c.tag for c in root] == ["TEST_BT_BEEP", "Fallback", "TEST_BT_BEEP"]
    assert [c.get("name") for c in root[1]] == ["b", "r"]


def test_a_failure_edge_at_the_end_is_a_fallback():
    nodes = chain("a", "b", "r1", "r2")
    edges = [Edge("a", "b", "failure"), Edge("b", "r1", "failure"), Edge("r1", "r2")]
    root = main_root(parse(export(Graph(start="a", nodes=nodes, edges=edges))))
    assert root.tag == "Fallback" and [c.get("name") for c in root] == ["a", "b.or_recover"]
    inner = root[1]
    assert inner.tag == "Fallback"
    assert inner[0].get("name") == "b" and [c.get("name") for c in inner[1]] == ["r1", "r2"]


def test_a_missing_branch_edge_is_always_success():
    nodes = {
        **chain("a", "t"),
        "if": Node("if", control="branch", inputs={"condition": Input("condition", value="yes")}),
    }
    edges = [Edge("a", "if"), Edge("if", "t", "true")]
    root = main_root(parse(export(Graph(start="a", nodes=nodes, edges=edges))))
    branch = root[1]
    assert [c.tag for c in branch] == ["ScriptCondition", "TEST_BT_BEEP", "AlwaysSuccess"]
    assert branch[0].get("code") == "true"  # a literal condition, in BT.CPP's script form


def test_both_edges_to_one_node_force_success():
    nodes = chain("a", "b")
    edges = [Edge("a", "b"), Edge("a", "b", "failure")]
    root = main_root(parse(export(Graph(start="a", nodes=nodes, edges=edges))))
    assert [c.tag for c in root] == ["ForceSuccess", "TEST_BT_BEEP"]


def test_retries_wrap_the_node_in_retry_until_successful():
    nodes = {"a": Node("a", primitive="TEST_BT_BEEP", retries=4)}
    root = main_root(parse(export(Graph(start="a", nodes=nodes))))
    assert root.tag == "RetryUntilSuccessful" and root.get("num_attempts") == "5"
    assert [c.get("name") for c in root] == ["a"]


def test_paths_that_cannot_share_a_tail_unfold_it():
    # a ok -> b, a fails -> c; b ok -> j, b fails -> d (d's success ends the behavior); c -> j.
    # j cannot be a meeting point (the path through d ends early with success): it is
    # written on both sides.
    nodes = chain("a", "b", "c", "d", "j")
    edges = [
        Edge("a", "b"),
        Edge("a", "c", "failure"),
        Edge("b", "j"),
        Edge("b", "d", "failure"),
        Edge("c", "j"),
    ]
    text = export(Graph(start="a", nodes=nodes, edges=edges))
    doc = parse(text)
    assert len(doc.xpath("//TEST_BT_BEEP[@name='j']")) == 2
    root = main_root(doc)
    assert root.tag == "IfThenElse" and [c.get("name") for c in root] == [
        "a",
        "b.succeeded",
        "a.recover",
    ]
    tree = py_trees_tree(text)  # py_trees wants unique names: the two j's sit on named paths
    assert type(tree).__name__ == "IfThenElse" and len(tree.children) == 3


# -- data ---------------------------------------------------------------------------------------


def test_wires_and_literals_become_entries_and_text():
    doc = parse(export(program()))
    (look,) = doc.xpath("//TEST_BT_LOOK")
    (rec,) = doc.xpath("//TEST_BT_RECOGNISE")
    assert look.get("image") == "{look_image}"
    assert dict(rec.attrib) == {
        "name": "rec",
        "image": "{look_image}",  # the wire look.image
        "object": "rice",  # a literal is the attribute's text
        "found": "{rec_found}",
        "pose": "{rec_pose}",
    }
    left, right = doc.xpath("/root/BehaviorTree//SubTree")
    assert dict(left.attrib) == {
        "ID": "TEST_BT_PICK",
        "name": "left",
        "pose": "{rec_pose}",
        "holding": "{left_holding}",
    }
    assert right.get("pose") == "0.6,0,0.9" and right.get("holding") == "{right_holding}"
    assert "_autoremap" not in left.attrib  # every interface port is remapped explicitly


def test_a_behavior_body_reads_its_inputs_and_writes_its_outputs_by_name():
    doc = parse(export(program()))
    (grasp,) = doc.xpath("/root/BehaviorTree[@ID='TEST_BT_PICK']//TEST_BT_GRASP")
    assert dict(grasp.attrib) == {"name": "grasp", "pose": "{pose}", "holding": "{holding}"}


def test_no_entry_name_has_a_dot_and_colliding_names_are_kept_apart():
    # node "a_b" port "c" and node "a" port "b_c" would both be a_b_c
    nodes = {
        "a_b": Node("a_b", primitive="TEST_BT_OUT_C"),
        "a": Node("a", primitive="TEST_BT_OUT_BC"),
    }
    doc = parse(export(Graph(start="a_b", nodes=nodes, edges=[Edge("a_b", "a")])))
    (first,) = doc.xpath("//TEST_BT_OUT_C")
    (second,) = doc.xpath("//TEST_BT_OUT_BC")
    assert first.get("c") == "{a_b_c}" and second.get("b_c") == "{a_b_c_2}"
    assert "." not in first.get("c") + second.get("b_c")


def test_an_unwired_optional_behavior_input_is_remapped_to_an_empty_entry():
    body = pick_body()
    body.inputs.append(InterfacePort("speed", "Number", "how fast", required=False))
    resolver = Behaviors(TEST_BT_PICK=body)
    nodes = {"p": Node("p", behavior="TEST_BT_PICK", inputs={"pose": Input("pose", value="1,2,3")})}
    doc = parse(export(Graph(start="p", nodes=nodes), resolver))
    (sub,) = doc.xpath("/root/BehaviorTree//SubTree")
    assert sub.get("speed") == "{p_speed}"


# -- models -------------------------------------------------------------------------------------


def test_every_custom_node_has_a_model_with_typed_documented_ports():
    doc = parse(export(program()))
    models = {m.get("ID"): m for m in doc.find("TreeNodesModel")}
    builtins = {"Sequence", "Fallback", "IfThenElse", "RetryUntilSuccessful", "ScriptCondition"}
    classes = {c.name: c for c in (Beep, Look, Recognise, Grasp)}
    for element in doc.xpath("/root/BehaviorTree//*"):
        if element.tag in builtins or element.tag == "SubTree":
            continue
        model = models[element.tag]
        cls = classes[element.tag]
        declared = [(p.tag, p.get("name"), p.get("type"), p.text) for p in model if "port" in p.tag]
        assert declared == [("input_port", p.name, p.type, p.doc) for p in cls.inputs] + [
            ("output_port", p.name, p.type, p.doc) for p in cls.outputs
        ]
        assert model.findtext("description") == cls.__doc__.strip().splitlines()[0]
        assert set(element.attrib) - {"name"} <= {p.get("name") for p in model}
    grasp = models["TEST_BT_GRASP"]
    assert grasp.find("input_port[@name='force']").get("default") == "5"
    pick = models["TEST_BT_PICK"]
    assert [(p.tag, p.get("name"), p.get("type")) for p in pick] == [
        ("input_port", "pose", "Pose"),
        ("output_port", "holding", "Bool"),
    ]


def test_each_subtree_resolves_and_a_behavior_used_twice_is_written_once():
    doc = parse(export(program()))
    ids = [t.get("ID") for t in doc.findall("BehaviorTree")]
    subtrees = doc.xpath("/root/BehaviorTree//SubTree")
    assert [s.get("ID") for s in subtrees] == ["TEST_BT_PICK", "TEST_BT_PICK"]
    assert all(s.get("ID") in ids for s in subtrees)
    assert ids.count("TEST_BT_PICK") == 1


def test_nested_behaviors_nest():
    outer = Graph(
        start="pick",
        nodes={
            "pick": Node(
                "pick", behavior="TEST_BT_PICK", inputs={"pose": Input("pose", source="$at")}
            )
        },
        inputs=[InterfacePort("at", "Pose", "where")],
    )
    resolver = Behaviors(TEST_BT_PICK=pick_body(), TEST_BT_OUTER=outer)
    nodes = {
        "o": Node("o", behavior="TEST_BT_OUTER", inputs={"at": Input("at", value="1,2,3")}),
        "p": Node("p", behavior="TEST_BT_PICK", inputs={"pose": Input("pose", value="3,2,1")}),
    }
    doc = parse(export(Graph(start="o", nodes=nodes, edges=[Edge("o", "p")]), resolver))
    ids = [t.get("ID") for t in doc.findall("BehaviorTree")]
    assert ids == ["TEST_BT_MAIN", "TEST_BT_OUTER", "TEST_BT_PICK"]
    (inner,) = doc.xpath("/root/BehaviorTree[@ID='TEST_BT_OUTER']/SubTree")
    assert inner.get("pose") == "{at}"


# -- determinism, text --------------------------------------------------------------------------


def test_the_output_is_byte_deterministic_pretty_and_utf8():
    first = export_btcpp(program(), RESOLVER, name="TEST_BT_MAIN")
    second = export_btcpp(program(), RESOLVER, name="TEST_BT_MAIN")
    assert first.encode("utf-8") == second.encode("utf-8")
    assert first.startswith('<?xml version="1.0" encoding="UTF-8"?>\n<root ')
    assert "\n    <Sequence>\n" in first  # indented two spaces a level
    graph = program()
    graph.nodes["rec"].inputs["object"] = Input("object", value="Müsli & <Reis>")
    text = export_btcpp(graph, RESOLVER, name="TEST_BT_MAIN")
    (rec,) = parse(text).xpath("//TEST_BT_RECOGNISE")
    assert rec.get("object") == "Müsli & <Reis>"
    assert check_btcpp(text) == []


# -- py_trees 2.6 reads the file ----------------------------------------------------------------


def py_trees_tree(text: str, tmp_path=None):
    """The exported text read by py_trees' BT.CPP parser, with stand-ins for the BT.CPP nodes
    py_trees does not have (IfThenElse, RetryUntilSuccessful, ScriptCondition, AlwaysSuccess,
    ForceSuccess) and one PortsMixin class per modelled primitive."""
    import tempfile
    from pathlib import Path

    py_trees = pytest.importorskip("py_trees")
    parser = pytest.importorskip("py_trees.parsers.behaviour_tree_xml")
    from py_trees.ports import BehaviourWithPorts, PortInformation, PortsMixin

    kinds = {"Bool": bool, "Number": float}

    def leaf(tag: str, inputs=(), outputs=(), **extra):
        def update(self):
            return py_trees.common.Status.SUCCESS

        attrs = {
            "INPUT_PORTS": {
                n: PortInformation(kinds.get(t, str), required=False) for n, t in inputs
            },
            "OUTPUT_PORTS": {n: PortInformation(object, required=False) for n, t in outputs},
            "update": update,
            **extra,
        }
        return type(tag, (BehaviourWithPorts,), attrs, register=False)

    class IfThenElse(PortsMixin, py_trees.composites.Sequence, register=False):
        INPUT_PORTS: ClassVar[dict] = {}
        OUTPUT_PORTS: ClassVar[dict] = {}

        def __init__(self, name, children=None, **kwargs):
            super().__init__(name=name, memory=True, children=children, **kwargs)

    class RetryUntilSuccessful(PortsMixin, py_trees.decorators.Retry, register=False):
        INPUT_PORTS: ClassVar[dict] = {}
        OUTPUT_PORTS: ClassVar[dict] = {}

        def __init__(self, name, child, num_attempts: int, **kwargs):
            super().__init__(name=name, child=child, num_failures=int(num_attempts), **kwargs)
            self.num_attempts = int(num_attempts)

    class ForceSuccess(PortsMixin, py_trees.decorators.FailureIsSuccess, register=False):
        INPUT_PORTS: ClassVar[dict] = {}
        OUTPUT_PORTS: ClassVar[dict] = {}

    def init_with_code(self, name, code: str, **kwargs):
        BehaviourWithPorts.__init__(self, name=name, **kwargs)
        self.code = code

    registry = {
        "IfThenElse": IfThenElse,
        "RetryUntilSuccessful": RetryUntilSuccessful,
        "ForceSuccess": ForceSuccess,
        "AlwaysSuccess": leaf("AlwaysSuccess"),
        "ScriptCondition": leaf("ScriptCondition", __init__=init_with_code),
    }
    for model in ET.fromstring(text).find("TreeNodesModel"):
        if model.tag == "Action":
            registry[model.get("ID")] = leaf(
                model.get("ID"),
                [(p.get("name"), p.get("type")) for p in model.findall("input_port")],
                [(p.get("name"), p.get("type")) for p in model.findall("output_port")],
            )
    with tempfile.TemporaryDirectory() as folder:
        path = Path(tmp_path or folder) / "program.xml"
        path.write_text(text, encoding="utf-8")
        py_trees.blackboard.Blackboard.clear()
        try:
            return parser.parse_behaviour_tree_xml(str(path), node_registry=registry)
        finally:
            py_trees.blackboard.Blackboard.clear()


def test_py_trees_reads_the_exported_file_with_the_same_structure(tmp_path):
    py_trees = pytest.importorskip("py_trees")
    text = export(program())
    root = py_trees_tree(text, tmp_path)
    assert isinstance(root, py_trees.composites.Sequence)
    assert [type(c).__name__ for c in root.children] == [
        "TEST_BT_BEEP",
        "RetryUntilSuccessful",
        "Selector",  # py_trees' name for a Fallback
        "IfThenElse",
        "TEST_BT_BEEP",
    ]
    assert root.children[1].num_attempts == 3
    branch = root.children[3]
    assert len(branch.children) == 3
    assert branch.children[0].code == "rec_found == true"
    left, right = branch.children[1:]  # each SubTree: the PICK body, a sequence of two
    assert [c.name for c in left.children] == ["if.left.grasp", "if.left.beep"]
    assert [c.name for c in right.children] == ["if.right.grasp", "if.right.beep"]
    # the subtree remapping carries the wires through, as BT.CPP's would
    grasp = left.children[0]._blackboard_client.remappings
    assert grasp["/left/pose"] == "/rec_pose" and grasp["/left/holding"] == "/left_holding"
    (rec,) = [n for n in root.iterate() if n.name.endswith(".rec")]
    assert rec._blackboard_client.remappings["/pose"] == "/rec_pose"


# -- exact control flow: the tree runs what the graph runs --------------------------------------


def run_graph(graph: Graph, resolver, outcome, prefix: str, trace: list[str]) -> bool:
    """Our engine's control rules, as the graph module documents them."""
    current = graph.start
    while True:
        node, path = graph.nodes[current], prefix + current
        if node.control == "branch":
            trace.append(path + "?")
            target = graph.successor(current, "true" if outcome[path] else "false")
            if target is None:
                return True
            current = target
            continue
        for _ in range(node.retries + 1):
            if node.primitive is not None:
                trace.append(path)
                ok = outcome[path]
            else:
                ok = run_graph(
                    resolver.behavior_graph(node.behavior), resolver, outcome, path + "/", trace
                )
            if ok:
                break
        target = graph.successor(current, "success" if ok else "failure")
        if target is None:
            return ok
        current = target


def run_tree(element, trees, outcome, prefix: str, trace: list[str]) -> bool:
    """BT.CPP's semantics of the nodes the exporter writes (no RUNNING: one-shot outcomes)."""
    tag, kids = element.tag, list(element)

    def tick(child, at=prefix):
        return run_tree(child, trees, outcome, at, trace)

    if tag == "Sequence":
        return all(tick(c) for c in kids)
    if tag == "Fallback":
        return any(tick(c) for c in kids)
    if tag == "IfThenElse":
        if tick(kids[0]):
            return tick(kids[1])
        return tick(kids[2]) if len(kids) == 3 else False
    if tag == "RetryUntilSuccessful":
        return any(tick(kids[0]) for _ in range(int(element.get("num_attempts"))))
    if tag == "ForceSuccess":
        tick(kids[0])
        return True
    if tag == "AlwaysSuccess":
        return True
    if tag == "ScriptCondition":
        path = prefix + element.get("name").removesuffix(".condition")
        trace.append(path + "?")
        return outcome[path]
    if tag == "SubTree":
        (body,) = list(trees[element.get("ID")])
        return tick(body, prefix + element.get("name") + "/")
    trace.append(prefix + element.get("name"))
    return outcome[prefix + element.get("name")]


def assert_same_runs(graph: Graph, resolver=RESOLVER) -> None:
    text = export(graph, resolver)
    doc = ET.fromstring(text)
    trees = {t.get("ID"): t for t in doc.findall("BehaviorTree")}
    paths: list[str] = []
    walk(graph, resolver, lambda path, node: paths.append(path))
    for values in itertools.product((True, False), repeat=len(paths)):
        outcome = dict(zip(paths, values))
        expected: list[str] = []
        got: list[str] = []
        want = run_graph(graph, resolver, outcome, "", expected)
        have = run_tree(trees["TEST_BT_MAIN"][0], trees, outcome, "", got)
        assert (have, got) == (want, expected), (outcome, text)


def test_the_program_runs_the_same_under_every_outcome():
    assert_same_runs(program())


def random_graph(rng: random.Random) -> Graph:
    size = rng.randint(1, 6)
    ids = [f"n{i}" for i in range(size)]
    nodes: dict[str, Node] = {}
    edges: list[Edge] = []
    for i, node_id in enumerate(ids):
        branch = rng.random() < 0.3
        if branch:
            nodes[node_id] = Node(
                node_id, control="branch", inputs={"condition": Input("condition", value="true")}
            )
        else:
            nodes[node_id] = Node(node_id, primitive="TEST_BT_BEEP", retries=rng.choice((0, 0, 1)))
        later = ids[i + 1 :]
        for when in ("true", "false") if branch else ("success", "failure"):
            if later and rng.random() < 0.65:
                edges.append(Edge(node_id, rng.choice(later), when))
    graph = Graph(start="n0", nodes=nodes, edges=edges)
    reached, todo = {"n0"}, ["n0"]
    while todo:
        for target in graph.children(todo.pop()):
            if target not in reached:
                reached.add(target)
                todo.append(target)
    return Graph(
        start="n0",
        nodes={k: v for k, v in nodes.items() if k in reached},
        edges=[e for e in edges if e.source in reached],
    )


@pytest.mark.parametrize("seed", range(4))
def test_random_graphs_run_the_same_under_every_outcome(seed):
    rng = random.Random(seed)
    for _ in range(60):
        assert_same_runs(random_graph(rng))


# -- refusals -----------------------------------------------------------------------------------


def test_an_invalid_graph_is_refused_with_its_problem():
    graph = Graph(start="a", nodes=chain("a"), edges=[Edge("a", "ghost")])
    with pytest.raises(GraphError, match="ghost"):
        export_btcpp(graph, RESOLVER, name="TEST_BT_MAIN")


def one(node: Node) -> Graph:
    return Graph(start=node.id, nodes={node.id: node})


@pytest.mark.parametrize(
    ("graph", "resolver", "name", "match"),
    [
        pytest.param(
            one(Node("a", primitive="TEST_BT_BEEP")),
            RESOLVER,
            "bad.name",
            "BehaviorTree ID",
            id="tree-id-with-a-dot",
        ),
        pytest.param(
            one(Node("a", primitive="TEST_BT_BEEP")),
            RESOLVER,
            "TEST_BT_BEEP",
            "node type",
            id="tree-id-is-a-node-type",
        ),
        pytest.param(
            one(Node("a", primitive="TEST_BT_BAD_PORT")),
            RESOLVER,
            "TEST_BT_MAIN",
            "cannot carry",
            id="port-called-name",
        ),
        pytest.param(
            one(Node("a", behavior="TEST_BT_EMPTY")),
            Behaviors(TEST_BT_EMPTY=None),
            "TEST_BT_MAIN",
            "no body",
            id="behavior-without-body",
        ),
        pytest.param(
            one(Node("a", primitive="TEST_BT_SAY", inputs={"text": Input("text", value="{hi}")})),
            RESOLVER,
            "TEST_BT_MAIN",
            "blackboard entry",
            id="literal-like-an-entry",
        ),
        pytest.param(
            Graph(
                start="a",
                nodes={"a": Node("a", primitive="TEST_BT_BEEP")},
                inputs=[InterfacePort("name", "Text")],
            ),
            RESOLVER,
            "TEST_BT_MAIN",
            "not name or ID",
            id="interface-port-called-name",
        ),
    ],
)
def test_what_bt_cpp_cannot_carry_is_refused(graph, resolver, name, match):
    with pytest.raises(BtcppError, match=match):
        export_btcpp(graph, resolver, name=name)


# -- check_btcpp on hand-broken files -----------------------------------------------------------


def broken(edit) -> list[str]:
    doc = parse(export(program()))
    edit(doc)
    return check_btcpp(lxml_etree.tostring(doc, encoding="unicode"))


def find(doc, xpath):
    (element,) = doc.xpath(xpath)
    return element


def test_check_reports_malformed_xml():
    (problem,) = check_btcpp("<root BTCPP_format='4'><BehaviorTree ID='x'></root>")
    assert "not well-formed" in problem


def test_check_reports_the_root_rules():
    def edit(doc):
        doc.set("BTCPP_format", "3")
        del doc.attrib["main_tree_to_execute"]

    problems = broken(edit)
    assert any('BTCPP_format="4"' in p for p in problems)
    assert any("no main_tree_to_execute" in p for p in problems)
    assert check_btcpp("<tree/>") == ["the document element is <tree>; BT.CPP needs <root>"]
    problems = broken(lambda doc: doc.set("main_tree_to_execute", "NOPE"))
    assert problems == ["root: main_tree_to_execute='NOPE' names no <BehaviorTree>"]


def test_check_reports_unknown_nodes_and_unresolved_subtrees():
    def edit(doc):
        find(doc, "//TEST_BT_BEEP[@name='open']").tag = "TEST_BT_UNKNOWN"
        find(doc, "//SubTree[@name='left']").set("ID", "TEST_BT_NOWHERE")

    problems = broken(edit)
    assert any("TEST_BT_UNKNOWN is neither a BT.CPP builtin" in p for p in problems)
    assert any("SubTree ID 'TEST_BT_NOWHERE' names no <BehaviorTree>" in p for p in problems)


def test_check_reports_children_counts():
    def edit(doc):
        retry = find(doc, "//RetryUntilSuccessful")
        retry.append(lxml_etree.Element("AlwaysSuccess"))  # a decorator with two children
        branch = find(doc, "//IfThenElse")
        for child in list(branch)[1:]:
            branch.remove(child)  # an IfThenElse with one child
        find(doc, "//TEST_BT_BEEP[@name='done']").append(lxml_etree.Element("AlwaysSuccess"))
        tree = find(doc, "/root/BehaviorTree[@ID='TEST_BT_PICK']")
        tree.append(lxml_etree.Element("AlwaysFailure"))

    problems = broken(edit)
    assert any("RetryUntilSuccessful has 2 children; it needs exactly 1" in p for p in problems)
    assert any("IfThenElse has 1 children; it needs 2 to 3" in p for p in problems)
    assert any("TEST_BT_BEEP has 1 children; it needs exactly 0" in p for p in problems)
    assert any("BehaviorTree TEST_BT_PICK: has 2 children" in p for p in problems)


def test_check_reports_ports_not_in_the_model_and_bad_values():
    def edit(doc):
        find(doc, "//TEST_BT_BEEP[@name='open']").set("colour", "red")
        find(doc, "//TEST_BT_LOOK").set("image", "picture.png")  # an output needs an entry
        find(doc, "//ScriptCondition").set("code", "{rec_found} == true")
        del find(doc, "//RetryUntilSuccessful").attrib["num_attempts"]
        del find(doc, "//SubTree[@name='right']").attrib["pose"]
        find(doc, "//SubTree[@name='left']").set("speed", "3")

    problems = broken(edit)
    expected = [
        "the port colour is not declared in the model of TEST_BT_BEEP",
        "the output port image must name a blackboard entry",
        "a script names entries without braces",
        "RetryUntilSuccessful needs the attribute num_attempts",
        "the SubTree model of TEST_BT_PICK has the mandatory port pose, which is not remapped",
        "the port speed is not declared in the model of TEST_BT_PICK",
    ]
    for text in expected:
        assert any(text in p for p in problems), (text, problems)
    assert len(problems) == len(expected)


def test_check_reports_entries_of_unrelated_types_but_accepts_subtypes():
    def edit(doc):
        find(doc, "//TEST_BT_RECOGNISE").set("image", "{rec_pose}")  # an Image read from a Pose

    (problem,) = broken(edit)
    assert "entry {rec_pose} is written as a Pose" in problem and "read as a Image" in problem
    # look.image is a HandImage feeding an Image input: a subtype, accepted
    assert check_btcpp(export(program())) == []


def test_check_names_where_a_problem_is():
    problems = broken(lambda doc: find(doc, "//TEST_BT_BEEP[@name='done']").set("x", "1"))
    assert problems == [
        "TEST_BT_MAIN/Sequence/TEST_BT_BEEP[done]: "
        "the port x is not declared in the model of TEST_BT_BEEP"
    ]
