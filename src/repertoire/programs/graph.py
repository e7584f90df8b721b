"""Behaviors as graphs: nodes, control edges, data wires, nesting, and their validation.

A behavior's body is what the paper's editor draws (Fig. 2): blocks (primitives, nested
behaviors, branches) joined by control arrows, with data wires from outputs to inputs::

    Graph(start="open",
          nodes={"open": Node("open", primitive="OPEN_GRIPPER"),
                 "look": Node("look", primitive="CAPTURE_HAND_IMAGE"),
                 "rec":  Node("rec", primitive="OBJECT_RECOGNITION",
                              inputs={"image": Input("image", source="look.image")}),
                 "if":   Node("if", control="branch",
                              inputs={"condition": Input("condition", source="rec.found")}),
                 "left": Node("left", behavior="PICK_AND_PLACE"),
                 "right": Node("right", behavior="PICK_AND_PLACE")},
          edges=[Edge("open", "look"), Edge("look", "rec"), Edge("rec", "if"),
                 Edge("if", "left", "true"), Edge("if", "right", "false")])

Control: an edge leaves its source on ``success`` (the default), on ``failure`` (the recovery
path; without one a failing node fails its behavior), or, from a branch, on ``true`` or
``false`` of its Bool ``condition``. A node with no edge for its outcome ends the behavior
with that outcome. ``retries`` re-runs a failing node before its failure counts.

Data: each input is a wire from an output (``"node.port"``), from the behavior's own input
(``"$name"``), or a literal in the port type's text form. Wires follow BehaviorTree.CPP's
blackboard rule: each output is an entry whose type is fixed by its first typed user (the
output itself unless it is ``Any``); a later user whose type does not fit is refused, naming
both types and both ports.

``validate`` returns every ``Problem`` with the node and port it is about and the XML line it
came from; the editor shows them (grey inputs, red nodes), the CLI prints the first.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from typing import Protocol

from repertoire.errors import RepertoireError, UnknownNameError
from repertoire.programs.ports import ANY, PORT_TYPES, Port, PortError, did_you_mean

SUCCESS_EDGE, FAILURE_EDGE, TRUE_EDGE, FALSE_EDGE = "success", "failure", "true", "false"
EDGE_KINDS = (SUCCESS_EDGE, FAILURE_EDGE, TRUE_EDGE, FALSE_EDGE)
BRANCH = "branch"
CONTROLS = (BRANCH,)
BRANCH_INPUTS = (Port("condition", "Bool", "which way to go: the true or the false edge"),)


class GraphError(RepertoireError):
    """A behavior graph is invalid; the message names the node and port (and the XML line)."""


@dataclass
class Input:
    """What feeds one input port: a wire (``source``) or a literal (``value``)."""

    port: str
    source: str | None = None  # "node.port" (an output) or "$name" (the behavior's input)
    value: str | None = None  # literal text in the port type's form
    line: int | None = None


@dataclass
class Node:
    """A block: a primitive, a nested behavior, or a control node (a branch)."""

    id: str
    primitive: str | None = None
    behavior: str | None = None
    control: str | None = None
    args: tuple[str, ...] = ()  # objects bound to a nested behavior's VARIABLES
    inputs: dict[str, Input] = field(default_factory=dict)
    retries: int = 0
    line: int | None = None

    @property
    def kind(self) -> str:
        """``primitive``, ``behavior`` or the control's name."""
        if self.primitive is not None:
            return "primitive"
        if self.behavior is not None:
            return "behavior"
        return self.control or "?"

    @property
    def ref(self) -> str:
        """What the node runs: the primitive's or behavior's name, or the control."""
        return self.primitive or self.behavior or self.control or "?"


@dataclass
class Edge:
    """A control arrow from ``source`` to ``target``, taken on the source's outcome ``when``."""

    source: str
    target: str
    when: str = SUCCESS_EDGE
    line: int | None = None


@dataclass
class InterfacePort:
    """A behavior's own port: an input its nodes read as ``$name``, or an output from a node."""

    name: str
    type: str
    doc: str = ""
    source: str | None = None  # outputs: the "node.port" that provides it
    required: bool = True
    line: int | None = None

    def as_port(self) -> Port:
        return Port(self.name, self.type, self.doc, required=self.required)


@dataclass
class Graph:
    """A behavior body: nodes in document order, control edges, and the behavior's own ports."""

    start: str
    nodes: dict[str, Node] = field(default_factory=dict)
    edges: list[Edge] = field(default_factory=list)
    inputs: list[InterfacePort] = field(default_factory=list)
    outputs: list[InterfacePort] = field(default_factory=list)
    line: int | None = None

    def successor(self, node: str, when: str) -> str | None:
        """The node after ``node`` on outcome ``when``, or None where the behavior ends."""
        for edge in self.edges:
            if edge.source == node and edge.when == when:
                return edge.target
        return None

    def children(self, node: str) -> list[str]:
        """Every node an edge leads to from ``node``, in edge order."""
        return [e.target for e in self.edges if e.source == node]


@dataclass(frozen=True)
class Problem:
    """One thing wrong with a graph: where (``behavior/node.port``), what, and the XML line."""

    where: str
    message: str
    line: int | None = None

    def __str__(self) -> str:
        at = f"line {self.line}: " if self.line else ""
        return f"{at}{self.where}: {self.message}"


class Resolver(Protocol):
    """What validation needs to know of nested behaviors (the behavior database provides it)."""

    def behavior_graph(self, name: str) -> Graph | None:
        """The body of behavior ``name`` (None for one without a body yet)."""
        ...

    def behavior_names(self) -> Iterable[str]:
        """Every behavior's name."""
        ...


class NoBehaviors:
    """A resolver with no behaviors: graphs of primitives only."""

    def behavior_graph(self, name: str) -> Graph | None:
        raise UnknownNameError(f"unknown behavior {name!r} (no behavior database was given)")

    def behavior_names(self) -> Iterable[str]:
        return ()


def node_ports(node: Node, resolver: Resolver) -> tuple[tuple[Port, ...], tuple[Port, ...]]:
    """A node's input and output ports; an unknown primitive or behavior gets "did you mean"."""
    if node.primitive is not None:
        from repertoire.programs.registry import primitive_class

        cls = primitive_class(node.primitive)
        return cls.inputs, cls.outputs
    if node.behavior is not None:
        names = list(resolver.behavior_names())
        if node.behavior not in names:
            hint = (
                did_you_mean(node.behavior, names)
                if names
                else " (give the behavior database: --db)"
            )
            raise UnknownNameError(f"unknown behavior {node.behavior!r}{hint}")
        body = resolver.behavior_graph(node.behavior)
        if body is None:
            return (), ()
        return (
            tuple(p.as_port() for p in body.inputs),
            tuple(p.as_port() for p in body.outputs),
        )
    if node.control == BRANCH:
        return BRANCH_INPUTS, ()
    raise GraphError(f"node {node.id} is neither a primitive, a behavior nor a {BRANCH}")


def split_source(source: str) -> tuple[str, str]:
    """``"node.port"`` -> (node, port); ``"$name"`` -> ("$", name)."""
    if source.startswith("$"):
        return "$", source[1:]
    node, dot, port = source.rpartition(".")
    if not dot or not node or not port:
        raise GraphError(f"wire source {source!r} must be node.port or $input")
    return node, port


class _Checker:
    """One validation pass over one graph; collects ``Problem``s instead of stopping at one."""

    def __init__(self, graph: Graph, resolver: Resolver, where: str, stack: tuple[str, ...]):
        self.graph, self.resolver, self.where, self.stack = graph, resolver, where, stack
        self.problems: list[Problem] = []
        self.ports: dict[str, tuple[tuple[Port, ...], tuple[Port, ...]]] = {}

    def add(self, place: str, message: str, line: int | None) -> None:
        self.problems.append(
            Problem(f"{self.where}/{place}" if place else self.where, message, line)
        )

    def run(self) -> list[Problem]:
        graph = self.graph
        if graph.start not in graph.nodes:
            self.add(
                "",
                f"start node {graph.start!r} does not exist"
                f"{did_you_mean(graph.start, graph.nodes)}",
                graph.line,
            )
        self.resolve_nodes()
        self.check_edges()
        order = self.check_cycles()
        self.check_reachable()
        self.check_inputs(order)
        self.check_outputs()
        return self.problems

    def resolve_nodes(self) -> None:
        for node in self.graph.nodes.values():
            if node.retries < 0:
                self.add(node.id, f"retries must be >= 0, not {node.retries}", node.line)
            if node.behavior is not None and node.behavior in self.stack:
                loop = " -> ".join((*self.stack, node.behavior))
                self.add(node.id, f"behavior {node.behavior} contains itself ({loop})", node.line)
                continue
            try:
                self.ports[node.id] = node_ports(node, self.resolver)
            except (UnknownNameError, GraphError, PortError) as exc:
                self.add(node.id, str(exc), node.line)
                continue
            if node.behavior is not None:
                body = self.resolver.behavior_graph(node.behavior)
                if body is not None:
                    inner = _Checker(
                        body, self.resolver, f"{self.where}/{node.id}", (*self.stack, node.behavior)
                    ).run()
                    self.problems.extend(inner)

    def check_edges(self) -> None:
        seen: dict[tuple[str, str], Edge] = {}
        for edge in self.graph.edges:
            label = f"{edge.source} -> {edge.target}"
            for end in (edge.source, edge.target):
                if end not in self.graph.nodes:
                    self.add(
                        label,
                        f"dangling edge: there is no node {end!r}"
                        f"{did_you_mean(end, self.graph.nodes)}",
                        edge.line,
                    )
            if edge.when not in EDGE_KINDS:
                self.add(
                    label,
                    f"unknown edge kind {edge.when!r} (use {', '.join(EDGE_KINDS)})",
                    edge.line,
                )
                continue
            source = self.graph.nodes.get(edge.source)
            if source is not None:
                is_branch = source.control == BRANCH
                if is_branch and edge.when == SUCCESS_EDGE:
                    self.add(label, "a branch leaves by its true or false edge", edge.line)
                if not is_branch and edge.when in (TRUE_EDGE, FALSE_EDGE):
                    self.add(label, f"only a {BRANCH} has {edge.when} edges", edge.line)
            key = (edge.source, edge.when)
            if key in seen:
                self.add(label, f"{edge.source} already has a {edge.when} edge", edge.line)
            seen[key] = edge

    def check_cycles(self) -> list[str]:
        """Depth-first search for a control cycle; returns the nodes in a topological order."""
        graph = self.graph
        state: dict[str, int] = {}
        order: list[str] = []
        path: list[str] = []

        def visit(node: str) -> None:
            state[node] = 1
            path.append(node)
            for target in graph.children(node):
                if target not in graph.nodes:
                    continue
                if state.get(target) == 1:
                    loop = [*path[path.index(target) :], target]
                    self.add(
                        node,
                        f"control cycle {' -> '.join(loop)}; use retries for repetition",
                        graph.nodes[node].line,
                    )
                elif target not in state:
                    visit(target)
            path.pop()
            state[node] = 2
            order.append(node)

        for node in graph.nodes:
            if node not in state:
                visit(node)
        order.reverse()
        return order

    def check_reachable(self) -> None:
        if self.graph.start not in self.graph.nodes:
            return
        reached = self.reachable_from(self.graph.start)
        for node in self.graph.nodes.values():
            if node.id not in reached:
                self.add(
                    node.id, f"node {node.id} is never reached from {self.graph.start}", node.line
                )

    def reachable_from(self, start: str) -> set[str]:
        seen, todo = {start}, [start]
        while todo:
            for target in self.graph.children(todo.pop()):
                if target in self.graph.nodes and target not in seen:
                    seen.add(target)
                    todo.append(target)
        return seen

    def check_inputs(self, order: list[str]) -> None:
        entries: dict[str, tuple[str, str]] = {}  # entry -> (its type, the port that fixed it)
        for port in self.graph.inputs:
            if port.type not in PORT_TYPES:
                self.add(f"${port.name}", f"unknown port type {port.type!r}", port.line)
            else:
                entries[f"${port.name}"] = (port.type, f"${port.name}")
        for node_id in order:
            node = self.graph.nodes[node_id]
            if node_id not in self.ports:
                continue
            inputs, _ = self.ports[node_id]
            names = [p.name for p in inputs]
            for given in node.inputs.values():
                if given.port not in names:
                    self.add(
                        f"{node.id}.{given.port}",
                        f"{node.ref} has no input {given.port!r}{did_you_mean(given.port, names)}",
                        given.line,
                    )
            for declared in inputs:
                self.check_input(node, declared, node.inputs.get(declared.name), entries)

    def check_input(
        self, node: Node, port: Port, given: Input | None, entries: dict[str, tuple[str, str]]
    ) -> None:
        place = f"{node.id}.{port.name}"
        line = given.line if given is not None else node.line
        if given is None or (given.source is None and given.value is None):
            if port.required and port.default is None:
                self.add(place, f"mandatory input {port.name} ({port.type}) is not wired", line)
            return
        if given.value is not None:
            try:
                PORT_TYPES[port.type].parse(given.value)
            except PortError as exc:
                self.add(place, str(exc), line)
            return
        assert given.source is not None
        refusal = self.wire_refusal(given.source, node, port, entries)
        if refusal:
            self.add(place, refusal, line)

    def wire_refusal(
        self, source: str, node: Node, port: Port, entries: dict[str, tuple[str, str]]
    ) -> str | None:
        """Why ``source`` cannot feed ``node.port`` (None: it can); records the entry's type."""
        try:
            src_node, src_port = split_source(source)
        except GraphError as exc:
            return str(exc)
        if src_node == "$":
            names = [p.name for p in self.graph.inputs]
            if src_port not in names:
                return f"the behavior has no input ${src_port}{did_you_mean(src_port, names)}"
        else:
            if src_node not in self.graph.nodes:
                return (
                    f"dangling wire from {source}: there is no node {src_node!r}"
                    f"{did_you_mean(src_node, self.graph.nodes)}"
                )
            if src_node not in self.ports:
                return None  # its own problem is reported already
            outputs = self.ports[src_node][1]
            out_names = [p.name for p in outputs]
            if src_port not in out_names:
                ref = self.graph.nodes[src_node].ref
                hint = did_you_mean(src_port, out_names)
                return f"{ref} ({src_node}) has no output {src_port!r}{hint}"
            if src_node == node.id or node.id not in self.reachable_from(src_node):
                return f"{source} does not run before {node.id}, so it has no value yet"
            if source not in entries:
                out_type = next(p.type for p in outputs if p.name == src_port)
                if out_type != ANY:
                    entries[source] = (out_type, source)
        fixed = entries.get(source)
        if fixed is None:
            if port.type != ANY:
                entries[source] = (port.type, f"{node.id}.{port.name}")
            return None
        entry_type, fixed_by = fixed
        if not PORT_TYPES.accepts(port.type, entry_type):
            by = "" if fixed_by == source else f", fixed by {fixed_by}"
            return (
                f"type mismatch: {node.id}.{port.name} is a {port.type} but {source} "
                f"is a {entry_type}{by}"
            )
        return None

    def check_outputs(self) -> None:
        for port in self.graph.outputs:
            if port.type not in PORT_TYPES:
                self.add(f"${port.name}", f"unknown port type {port.type!r}", port.line)
                continue
            if port.source is None:
                self.add(f"${port.name}", "a behavior output needs a source node.port", port.line)
                continue
            try:
                src_node, src_port = split_source(port.source)
            except GraphError as exc:
                self.add(f"${port.name}", str(exc), port.line)
                continue
            if src_node not in self.ports:
                if src_node not in self.graph.nodes:
                    self.add(f"${port.name}", f"dangling wire from {port.source}", port.line)
                continue
            outputs = self.ports[src_node][1]
            match = [p for p in outputs if p.name == src_port]
            if not match:
                names = [p.name for p in outputs]
                self.add(
                    f"${port.name}",
                    f"{src_node} has no output {src_port!r}{did_you_mean(src_port, names)}",
                    port.line,
                )
            elif not PORT_TYPES.accepts(port.type, match[0].type):
                self.add(
                    f"${port.name}",
                    f"type mismatch: output ${port.name} is a {port.type} but {port.source} "
                    f"is a {match[0].type}",
                    port.line,
                )


def validate(
    graph: Graph,
    resolver: Resolver | None = None,
    *,
    where: str = "program",
    within: Iterable[str] = (),
) -> list[Problem]:
    """Every problem in ``graph`` and the behaviors it nests; an empty list means it can run."""
    return _Checker(graph, resolver or NoBehaviors(), where, tuple(within)).run()


def check(graph: Graph, resolver: Resolver | None = None, *, where: str = "program") -> None:
    """Raise a ``GraphError`` naming the first problem (and how many more there are)."""
    problems = validate(graph, resolver, where=where)
    if problems:
        more = f" (and {len(problems) - 1} more problems)" if len(problems) > 1 else ""
        raise GraphError(f"{problems[0]}{more}")


def wire_refusal(
    graph: Graph, source: str, target: str, resolver: Resolver | None = None
) -> str | None:
    """Why a wire from ``source`` ("node.port" or "$input") to ``target`` ("node.port") would be
    refused, or None if it fits: the editor's green or grey input, with its tooltip."""
    checker = _Checker(graph, resolver or NoBehaviors(), "program", ())
    checker.resolve_nodes()
    target_node, _, target_port = target.rpartition(".")
    node = graph.nodes.get(target_node)
    if node is None:
        return f"there is no node {target_node!r}{did_you_mean(target_node, graph.nodes)}"
    if target_node not in checker.ports:
        return f"node {target_node} cannot be resolved"
    inputs = checker.ports[target_node][0]
    match = [p for p in inputs if p.name == target_port]
    if not match:
        names = [p.name for p in inputs]
        return f"{node.ref} has no input {target_port!r}{did_you_mean(target_port, names)}"
    entries: dict[str, tuple[str, str]] = {}
    for port in graph.inputs:
        entries[f"${port.name}"] = (port.type, f"${port.name}")
    # the entry's type as the existing wires fixed it, in the graph's order
    for other_id in checker.check_cycles():
        other = graph.nodes[other_id]
        if other_id not in checker.ports:
            continue
        for declared in checker.ports[other_id][0]:
            given = other.inputs.get(declared.name)
            if given is not None and given.source == source and other_id != target_node:
                checker.wire_refusal(source, other, declared, entries)
    return checker.wire_refusal(source, node, match[0], entries)


def input_states(
    graph: Graph, source: str, resolver: Resolver | None = None
) -> dict[str, str | None]:
    """For every input ("node.port") of the graph: None where ``source`` may be wired into it
    (the editor's green input), else the reason it may not (grey, with this tooltip)."""
    checker = _Checker(graph, resolver or NoBehaviors(), "program", ())
    checker.resolve_nodes()
    return {
        f"{node_id}.{port.name}": wire_refusal(graph, source, f"{node_id}.{port.name}", resolver)
        for node_id, (inputs, _) in checker.ports.items()
        for port in inputs
    }


def connect(graph: Graph, source: str, target: str, resolver: Resolver | None = None) -> Input:
    """Wire ``source`` ("node.port" or "$input") into ``target`` ("node.port"), if it fits.

    The wire is checked as it is made (the editor's drop): a refusal raises ``GraphError`` with
    the reason ``wire_refusal`` gives, and the graph is left as it was.
    """
    refusal = wire_refusal(graph, source, target, resolver)
    if refusal is not None:
        raise GraphError(f"cannot wire {source} into {target}: {refusal}")
    node_id, _, port = target.rpartition(".")
    wire = Input(port, source=source)
    graph.nodes[node_id].inputs[port] = wire
    return wire


def walk(
    graph: Graph, resolver: Resolver, visit: Callable[[str, Node], None], prefix: str = ""
) -> None:
    """Call ``visit(path, node)`` for every node, nested behaviors' nodes included."""
    for node in graph.nodes.values():
        path = f"{prefix}{node.id}"
        visit(path, node)
        if node.behavior is not None:
            body = resolver.behavior_graph(node.behavior)
            if body is not None:
                walk(body, resolver, visit, prefix=f"{path}/")
