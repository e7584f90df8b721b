"""The Program page's endpoints: the node editor's graph, wires, behaviors and plans.

    >>> client.post("/api/program/graph", json={"program": xml}).json()["nodes"][0]["id"]
    >>> client.post("/api/program/xml", json=graph).json()["xml"]     # what `program check` reads

=================================  ==============================================================
``POST /api/program/graph``        a program's XML -> its graph as the editor draws it: nodes
                                   (primitive, nested behavior or branch, with their ports and
                                   whether a trainable primitive was trained), control edges,
                                   data wires, literal values, the program's own ports, training
``POST /api/program/xml``          that graph -> the program's XML, through the engine's model
                                   and writer (byte-stable, the file ``program check`` accepts)
``POST /api/program/wires``        one wire source and many target inputs -> whether each fits
                                   and the engine's reason when not (``wire_refusal``), so a
                                   dragged wire colours every input at once
``POST /api/program/check``        every problem of the graph (``program check``'s list)
``GET /api/program/behaviors``     a database file's behaviors (ports, conditions, training and
                                   body graph), the control nodes, and goals to plan for
``GET /api/program/files``         the workspace's program and database files (by root element)
``GET /api/program/robots``        the worlds (mobile robot) and tasks (manipulator) to run on
``POST /api/plan``                 a goal (and start state) over a database -> the plan
                                   (``program_api.plan``) and its graph, ready to run
=================================  ==============================================================

The graph is the engine's ``Program`` in JSON: every conversion goes through
``repertoire.programs`` (the reader for XML in, the model and ``Program.to_xml`` for XML out,
``node_ports`` for ports, ``wire_refusal`` and ``validate`` for the rules), so the editor and the
CLI agree. Node positions are the editor's own and are not part of a program file.
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any

from fastapi import APIRouter, HTTPException, Query
from pydantic import BaseModel, Field

from repertoire.errors import RepertoireError
from repertoire.web.workspace import Workspace

log = logging.getLogger(__name__)

MAX_XML = 4 * 1024 * 1024  # [characters] a program sent in a request body
MAX_NODES = 2000  # nodes in one graph
MAX_NAME = 200  # [characters] a node id, port, primitive or behavior name
MAX_GOALS = 300  # goal suggestions listed per database


class PortValue(BaseModel):
    """What feeds one input: a wire from ``source`` ("node.port" or "$input") or a literal."""

    port: str = Field(max_length=MAX_NAME)
    source: str | None = Field(None, max_length=2 * MAX_NAME + 1)
    value: str | None = Field(None, max_length=10_000)


class NodeModel(BaseModel):
    """One block: exactly one of ``primitive``, ``behavior`` or ``control``."""

    id: str = Field(max_length=MAX_NAME)
    primitive: str | None = Field(None, max_length=MAX_NAME)
    behavior: str | None = Field(None, max_length=MAX_NAME)
    control: str | None = Field(None, max_length=MAX_NAME)
    args: list[str] = Field(default_factory=list, max_length=50)
    retries: int = Field(0, ge=0, le=999_999)
    inputs: list[PortValue] = Field(default_factory=list, max_length=100)


class EdgeModel(BaseModel):
    """A control arrow, taken on the source's outcome ``when``."""

    source: str = Field(max_length=MAX_NAME)
    target: str = Field(max_length=MAX_NAME)
    when: str = Field("success", max_length=20)


class InterfaceModel(BaseModel):
    """The program's own input or output port."""

    name: str = Field(max_length=MAX_NAME)
    type: str = Field(max_length=MAX_NAME)
    doc: str = Field("", max_length=2000)
    source: str | None = Field(None, max_length=2 * MAX_NAME + 1)
    required: bool = True


class TrainingModel(BaseModel):
    """One trained node instance (kept as loaded: the editor does not change training)."""

    node: str = Field(max_length=2000)
    source: str = Field(max_length=2000)
    sha256: str = Field(max_length=200)
    values: dict[str, str] = Field(default_factory=dict, max_length=200)


class GraphModel(BaseModel):
    """A program as the editor holds it."""

    name: str = Field("program", min_length=1, max_length=MAX_NAME)
    doc: str = Field("", max_length=100_000)
    state: str = Field("", max_length=100_000, description="start facts, e.g. '(at office)'")
    start: str = Field("", max_length=MAX_NAME)
    nodes: list[NodeModel] = Field(default_factory=list, max_length=MAX_NODES)
    edges: list[EdgeModel] = Field(default_factory=list, max_length=4 * MAX_NODES)
    inputs: list[InterfaceModel] = Field(default_factory=list, max_length=100)
    outputs: list[InterfaceModel] = Field(default_factory=list, max_length=100)
    training: list[TrainingModel] = Field(default_factory=list, max_length=MAX_NODES)


class XmlQuery(BaseModel):
    """A program's XML, and the workspace database its behaviors come from."""

    program: str = Field(max_length=MAX_XML)
    database: str | None = Field(None, max_length=1000)


class GraphQuery(BaseModel):
    """A graph, and the workspace database its behaviors come from."""

    graph: GraphModel
    database: str | None = Field(None, max_length=1000)


class WiresQuery(BaseModel):
    """Would a wire from ``source`` fit each of ``targets`` ("node.port") in ``graph``?"""

    graph: GraphModel
    source: str = Field(max_length=2 * MAX_NAME + 1)
    targets: list[str] = Field(max_length=10 * MAX_NODES)
    database: str | None = Field(None, max_length=1000)


class PlanQuery(BaseModel):
    """Plan over ``database`` from ``state`` (facts; empty: nothing holds) to ``goal``."""

    database: str = Field(max_length=1000)
    goal: str = Field(min_length=1, max_length=100_000)
    state: str = Field("", max_length=100_000)
    planner: str = Field("auto", max_length=50)


def _engine(call: Any) -> Any:
    """Run an engine call; its RepertoireError becomes a 400 with the engine's own message."""
    try:
        return call()
    except RepertoireError as exc:
        raise HTTPException(400, str(exc)) from None


# -- engine model <-> editor JSON ----------------------------------------------------------
def program_from_model(model: GraphModel) -> Any:
    """The engine's ``Program`` for an edited graph (facts parsed by the engine)."""
    from repertoire.programs.actions import Training
    from repertoire.programs.database import Program
    from repertoire.programs.graph import Edge, Graph, Input, InterfacePort, Node
    from repertoire.programs.strips import parse_atoms

    nodes: dict[str, Node] = {}
    for n in model.nodes:
        if n.id in nodes:
            raise HTTPException(400, f"node id {n.id} is used twice; give each node its own id")
        inputs = {
            p.port: Input(p.port, source=p.source or None, value=None if p.source else p.value)
            for p in n.inputs
            if p.source or p.value is not None
        }
        nodes[n.id] = Node(
            n.id,
            primitive=n.primitive,
            behavior=n.behavior,
            control=n.control,
            args=tuple(a.lower() for a in n.args),
            inputs=inputs,
            retries=n.retries,
        )
    start = model.start if model.start in nodes else next(iter(nodes), "")
    graph = Graph(
        start,
        nodes,
        [Edge(e.source, e.target, e.when) for e in model.edges],
        [InterfacePort(p.name, p.type, p.doc, required=p.required) for p in model.inputs],
        [InterfacePort(p.name, p.type, p.doc, p.source) for p in model.outputs],
    )
    state = tuple(_engine(lambda: parse_atoms(model.state, what="STATE")))
    training = {t.node: Training(t.source, t.sha256, dict(t.values)) for t in model.training}
    return Program(model.name, graph, training, state, model.doc)


def _ports(node: Any, resolver: Any) -> tuple[list[dict[str, Any]], list[dict[str, Any]], str]:
    """A node's input and output ports as the palette describes them, or why it has none."""
    from repertoire.programs.graph import node_ports

    try:
        inputs, outputs = node_ports(node, resolver)
    except RepertoireError as exc:
        return [], [], str(exc)
    return [p.describe() for p in inputs], [p.describe() for p in outputs], ""


def graph_json(graph: Any, resolver: Any, trained: set[str]) -> dict[str, Any]:
    """A body graph as the editor draws it; ``trained`` names the trained node instances."""
    from repertoire.programs.registry import primitive_class

    nodes = []
    wires = []
    for node in graph.nodes.values():
        inputs, outputs, problem = _ports(node, resolver)
        trainable, variables, stored_trained = False, [], False
        if node.primitive is not None and not problem:
            trainable = primitive_class(node.primitive).demonstration is not None
        known = getattr(resolver, "behaviors", {})
        if node.behavior is not None and node.behavior in known:
            behavior = known[node.behavior]
            variables = [f"{v.name.lstrip('?')} - {v.type}" for v in behavior.signature.variables]
            stored_trained = behavior.trained
        nodes.append(
            {
                "id": node.id,
                "kind": node.kind,
                "primitive": node.primitive,
                "behavior": node.behavior,
                "control": node.control,
                "args": list(node.args),
                "retries": node.retries,
                "inputs": inputs,
                "outputs": outputs,
                "values": {
                    g.port: g.value for g in node.inputs.values() if g.source is None and g.value
                },
                "trainable": trainable,
                "trained": node.id in trained or stored_trained,
                "variables": variables,
                "problem": problem,
                "line": node.line,
            }
        )
        for given in node.inputs.values():
            if given.source is not None:
                wires.append({"source": given.source, "target": f"{node.id}.{given.port}"})
    return {
        "start": graph.start,
        "nodes": nodes,
        "edges": [{"source": e.source, "target": e.target, "when": e.when} for e in graph.edges],
        "wires": wires,
        "inputs": [_interface(p) for p in graph.inputs],
        "outputs": [_interface(p) for p in graph.outputs],
    }


def _interface(port: Any) -> dict[str, Any]:
    return {
        "name": port.name,
        "type": port.type,
        "doc": port.doc,
        "source": port.source,
        "required": port.required,
    }


def program_json(program: Any, resolver: Any) -> dict[str, Any]:
    """A whole program for the editor: its body graph, name, doc, start state and training."""
    from repertoire.programs.strips import format_atoms

    return {
        "name": program.name,
        "doc": program.doc,
        "state": format_atoms(program.state),
        **graph_json(program.body, resolver, set(program.training)),
        "training": [
            {"node": k, "source": t.source, "sha256": t.sha256, "values": dict(t.values)}
            for k, t in sorted(program.training.items())
        ],
    }


def goal_suggestions(database: Any) -> list[str]:
    """Every grounded positive EFFECT of the database's behaviors (variables bound to the
    constants of their type): the goals a plan can reach in one behavior, for the goal menu."""
    from repertoire.programs.strips import Atom

    def is_a(kind: str, wanted: str) -> bool:
        current: str | None = kind
        while current is not None:
            if current == wanted:
                return True
            current = database.types.get(current)
        return False

    found: list[str] = []
    for behavior in database.behaviors.values():
        typed = {v.name: v.type for v in behavior.signature.variables}
        for atom in behavior.signature.effect:
            if not atom.positive:
                continue
            groundings: list[tuple[str, ...]] = [()]
            for arg in atom.args:
                options = (
                    [c.name for c in database.constants if is_a(c.type, typed.get(arg, "object"))]
                    if arg.startswith("?")
                    else [arg]
                )
                groundings = [(*g, o) for g in groundings for o in options]
            for args in groundings:
                text = str(Atom(atom.predicate, args))
                if text not in found:
                    found.append(text)
                if len(found) >= MAX_GOALS:
                    return found
    return found


def router(workspace: Workspace) -> APIRouter:
    """The Program page's endpoints over ``workspace``."""
    api = APIRouter()

    def database(name: str | None) -> Any:
        from repertoire.programs.database import BehaviorDatabase

        if not name:
            return BehaviorDatabase()
        path = workspace.resolve(name)
        if not path.is_file():
            raise HTTPException(404, f"no database {name} in the workspace")
        return _engine(lambda: BehaviorDatabase.read(path))

    @api.post("/api/program/graph")
    def to_graph(query: XmlQuery) -> dict[str, Any]:
        from repertoire.programs.database import program_from_element
        from repertoire.programs.xml_io import parse_xml

        db = database(query.database)
        program = _engine(
            lambda: program_from_element(parse_xml(query.program.encode(), "program"), "program")
        )
        return program_json(program, db)

    @api.post("/api/program/xml")
    def to_xml(model: GraphModel) -> dict[str, Any]:
        if not model.nodes:
            raise HTTPException(400, "the program has no node; add at least one")
        program = program_from_model(model)
        return {"xml": _engine(program.to_xml)}

    @api.post("/api/program/wires")
    def wires(query: WiresQuery) -> dict[str, Any]:
        from repertoire.programs.graph import wire_refusal

        program, db = program_from_model(query.graph), database(query.database)
        answer = {}
        for target in query.targets:
            reason = _engine(lambda t=target: wire_refusal(program.body, query.source, t, db))
            answer[target] = {"fits": reason is None, "reason": reason}
        return {"source": query.source, "targets": answer}

    @api.post("/api/program/check")
    def check(query: GraphQuery) -> dict[str, Any]:
        from repertoire.program_api import check_program

        program, db = program_from_model(query.graph), database(query.database)
        if not program.body.nodes:
            return {"ok": False, "problems": [{"where": "program", "message": "no nodes yet"}]}
        problems = _engine(lambda: check_program(program, db))
        return {
            "ok": not problems,
            "problems": [{"where": p.where, "message": p.message} for p in problems],
        }

    @api.get("/api/program/behaviors")
    def behaviors(database_name: str | None = Query(None, alias="database")) -> dict[str, Any]:
        from repertoire.programs.graph import BRANCH, BRANCH_INPUTS

        db = database(database_name)
        listed = []
        for b in db.behaviors.values():
            sig = b.signature
            body = graph_json(b.body, db, set(b.training)) if b.body is not None else None
            listed.append(
                {
                    "name": b.name,
                    "doc": b.doc,
                    "cost": sig.cost,
                    "variables": [
                        {"name": v.name.lstrip("?"), "type": v.type} for v in sig.variables
                    ],
                    "precond": [str(a) for a in sig.precond],
                    "effect": [str(a) for a in sig.effect],
                    "trained": b.trained,
                    "inputs": body["inputs"] if body else [],
                    "outputs": body["outputs"] if body else [],
                    "body": body,
                }
            )
        return {
            "database": database_name,
            "behaviors": listed,
            "controls": [
                {
                    "name": BRANCH,
                    "doc": "go on by the true or the false edge of a Bool condition",
                    "inputs": [p.describe() for p in BRANCH_INPUTS],
                    "outputs": [],
                    "edges": ["true", "false"],
                }
            ],
            "predicates": sorted(db.predicates),
            "constants": [{"name": c.name, "type": c.type} for c in db.constants],
            "goals": goal_suggestions(db),
        }

    @api.get("/api/program/files")
    def files() -> dict[str, list[str]]:
        programs, databases = [], []
        for name in workspace.files():
            if not name.endswith(".xml"):
                continue
            root = _root_tag(workspace.resolve(name))
            if root == "PROGRAM":
                programs.append(name)
            elif root == "BEHAVIORS":
                databases.append(name)
        return {"programs": programs, "databases": databases}

    @api.get("/api/program/robots")
    def robots() -> dict[str, list[str]]:
        from repertoire.world.manipulator.layout import TASKS
        from repertoire.world.worlds import world_names

        return {"worlds": world_names(), "tasks": list(TASKS)}

    @api.post("/api/plan")
    def plan(query: PlanQuery) -> dict[str, Any]:
        from repertoire import program_api
        from repertoire.programs.frames import plan_graph

        db = database(query.database)
        result = _engine(
            lambda: program_api.plan(db, state=query.state, goal=query.goal, planner=query.planner)
        )
        steps = [(step[0], tuple(step[1:])) for step in result.steps]
        answer = result.to_json()
        answer["graph"] = graph_json(plan_graph(steps), db, set()) if steps else None
        return answer

    return api


def _root_tag(path: Path) -> str | None:
    """The root element's name of an XML file (read safely), or None when it is not XML."""
    from repertoire.programs.xml_io import read_xml

    try:
        return str(read_xml(path, what="file").tag)
    except (RepertoireError, OSError, ValueError):
        return None
