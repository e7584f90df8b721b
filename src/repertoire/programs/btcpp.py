"""Export a behavior program as BehaviorTree.CPP v4 XML, and check such XML against its rules.

Why: BehaviorTree.CPP (BT.CPP) is the behavior-tree format robotics tools read (Groot2 draws and
edits it, ROS 2 Nav2 runs it, py_trees 2.6 parses it). ``export_btcpp`` writes a program -- a
``Graph`` of primitives, nested behaviors and branches -- as one such file; ``check_btcpp``
lists what in a file breaks the published rules we rely on (the generated ``bt4.xsd`` schema,
``VerifyXML`` of ``xml_parsing.cpp``, the name rules and the port connection rules).

The file::

    <root BTCPP_format="4" main_tree_to_execute="PROGRAM">
      <BehaviorTree ID="PROGRAM"> ... </BehaviorTree>      the program
      <BehaviorTree ID="PICK"> ... </BehaviorTree>         one per nested behavior, however
                                                            often it is used
      <TreeNodesModel>                                     one model per primitive and behavior
        <Action ID="MOVE_TO"><input_port name="place" type="Place">doc</input_port>...
        <SubTree ID="PICK"><input_port name="pose" type="Pose">doc</input_port>...
      </TreeNodesModel>
    </root>

Mapping from our graph to BT.CPP nodes (``X`` is a node with its retries, ``T(n)`` everything
that runs from ``n`` on, ``S(n, j)`` the part from ``n`` until the paths meet again at ``j``)::

    our graph                                  BT.CPP
    primitive P, node id n                     <P name="n" port="..."/> (compact form)
    nested behavior B, node id n               <SubTree ID="B" name="n" port="{entry}"/>: every
                                               interface port remapped explicitly
    retries=N                                  <RetryUntilSuccessful num_attempts="N+1"> X
    a -> b -> c (success edges)                <Sequence> a b c </Sequence> (flattened)
    b fails -> r, r rejoins at b's successor   <Fallback> b S(r, c) </Fallback>, then c
    b -> c on success, b -> r on failure,      <IfThenElse> b S(c, j) S(r, j) </IfThenElse>,
      the two paths meet at j                  then j (no meeting point: T(c) and T(r))
    b with only a failure edge -> r            <Fallback> b T(r) </Fallback>
    branch on condition, true -> t, false -> f <IfThenElse name="n">
                                                 <ScriptCondition code="rec_found == true"/>
                                                 S(t, j) S(f, j)   (or T(t) T(f))
                                               </IfThenElse>
    a missing branch edge                      <AlwaysSuccess/> (the behavior ends, succeeding)
    both edges of a node lead to the same j    <ForceSuccess> X, then j

Leaves are named after their node id; the control nodes around them after it too (``look.retry``,
``rec.or_recover``, ``b.succeeded``, ``if.condition``), so Groot2 and py_trees show where each
came from. A branch has no failure, so its ``retries`` have nothing to repeat and are dropped.

The mapping is exact, not a "Fallback(main path, recovery)" approximation: a failure edge in the
middle of a chain only catches that node's failure, so later failures never start its recovery.
A path may end early with failure inside ``S(n, j)`` (failure propagates to the end, as in our
engine); a node is only shared as a meeting point ``j`` when no path to it can end early with
success, otherwise the rest of the program is written out on both sides (the tree unfolds the
graph; node instance names repeat, which BT.CPP allows).

Data: blackboard entries are named ``node_port`` (``rec.found`` -> ``{rec_found}``): BT.CPP
forbids dots in port names and its scripting language reads ``a.b`` as no variable at all. A
behavior's own inputs are ``{name}``, and the port that provides a behavior output writes
``{output}`` so the SubTree remapping carries it out. Literals are the attribute's text. Every
output port is remapped (BT.CPP cannot write an unremapped output). ``_autoremap`` is never
set: it would expose a behavior's inner entries to its caller, and two instances of one
behavior would share them; explicit remapping of each interface port gives the same data flow
with isolation (an unwired optional input is remapped to an entry nobody writes, so BT.CPP's
check of the SubTree model passes and the port stays empty, as in our engine). A branch is a
``ScriptCondition`` because BT.CPP v4 scripts read entries by their bare name. Primitives are
``<Action>`` models even when they only output a Bool: they report a decision as data and
succeed, where a BT.CPP Condition reports it as its status. ``Node.args`` (planning symbols of
a nested behavior's VARIABLES) carry no data and are not written.

Known gaps (BT.CPP semantics we cannot express): a literal given to a nested behavior's Bool
input arrives there as a string, and a branch inside on that input compares a string with
``true`` (BT.CPP refuses); BT.CPP compares C++ port types exactly, so our subtyping (a
HandImage output feeding an Image input) needs both registered as one C++ type or the input
``AnyTypeAllowed``. ``check_btcpp`` applies our subtyping there.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from collections.abc import Iterable
from dataclasses import dataclass, field

from repertoire.errors import RepertoireError
from repertoire.programs.graph import (
    BRANCH,
    FAILURE_EDGE,
    FALSE_EDGE,
    SUCCESS_EDGE,
    TRUE_EDGE,
    Graph,
    Node,
    Resolver,
    check,
    node_ports,
    split_source,
)
from repertoire.programs.ports import ANY, PORT_TYPES, Port, PortError

try:  # a hardened parser for files from elsewhere, when installed
    from defusedxml.ElementTree import fromstring as _fromstring
except ImportError:  # pragma: no cover - the standard parser (expat limits entity expansion)
    _fromstring = ET.fromstring

FORMAT = "4"
MAX_ELEMENTS = 20_000  # a graph whose tree unfolds beyond this is refused

# Attributes BT.CPP reserves on every node (name_validation_rules.md); never ports.
RESERVED_ATTRIBUTES = frozenset(
    [
        "ID",
        "name",
        "_description",
        "_skipIf",
        "_successIf",
        "_failureIf",
        "_while",
        "_onlyIf",
        "_onStart",
        "_onSuccess",
        "_onFailure",
        "_onHalted",
        "_post",
        "_autoremap",
        "__shared_blackboard",
    ]
)
_FORBIDDEN_NAME_CHARS = frozenset(" \t\n\r<>&\"'/\\:*?|.")
_IDENTIFIER = re.compile(r"[A-Za-z][A-Za-z0-9_]*\Z")
_KEY = re.compile(r"\{([^{}\s]+)\}\Z")

ACTION, CONDITION, CONTROL, DECORATOR, SUBTREE = [
    "Action",
    "Condition",
    "Control",
    "Decorator",
    "SubTree",
]
MODEL_KINDS = (ACTION, CONDITION, CONTROL, DECORATOR, SUBTREE)


class BtcppError(RepertoireError):
    """A program cannot be written as BT.CPP XML (a name BT.CPP forbids, a body missing)."""


@dataclass(frozen=True)
class Builtin:
    """A node BT.CPP registers itself: its kind, its ports (required ones first), children."""

    kind: str
    required: tuple[str, ...] = ()
    optional: tuple[str, ...] = ()
    children: tuple[int, int | None] | None = None  # (min, max); None: by kind

    @property
    def ports(self) -> frozenset[str]:
        return frozenset(self.required + self.optional)

    def child_range(self) -> tuple[int, int | None]:
        if self.children is not None:
            return self.children
        return {ACTION: (0, 0), CONDITION: (0, 0), DECORATOR: (1, 1)}.get(self.kind, (1, None))


def _switch(n: int) -> Builtin:
    cases = tuple(f"case_{i}" for i in range(1, n + 1))
    return Builtin(CONTROL, ("variable", *cases), children=(n + 1, n + 1))


_LOOP = Builtin(DECORATOR, ("queue", "value"), ("if_empty",))

# The nodes of BT.CPP 4 (tools/generated/bt4.xsd): name -> kind, ports, children.
BUILTINS: dict[str, Builtin] = {
    "AlwaysFailure": Builtin(ACTION),
    "AlwaysSuccess": Builtin(ACTION),
    "Script": Builtin(ACTION, ("code",)),
    "SetBlackboard": Builtin(ACTION, ("output_key", "value")),
    "Sleep": Builtin(ACTION, ("msec",)),
    "UnsetBlackboard": Builtin(ACTION, ("key",)),
    "ScriptCondition": Builtin(CONDITION, ("code",)),
    "WasEntryUpdated": Builtin(CONDITION, ("entry",)),
    "AsyncFallback": Builtin(CONTROL),
    "AsyncSequence": Builtin(CONTROL),
    "Fallback": Builtin(CONTROL),
    "IfThenElse": Builtin(CONTROL, children=(2, 3)),
    "Parallel": Builtin(CONTROL, (), ("failure_count", "success_count")),
    "ParallelAll": Builtin(CONTROL, (), ("max_failures",)),
    "ReactiveFallback": Builtin(CONTROL),
    "ReactiveSequence": Builtin(CONTROL),
    "Sequence": Builtin(CONTROL),
    "SequenceWithMemory": Builtin(CONTROL),
    "TryCatch": Builtin(CONTROL, (), ("catch_on_halt",)),
    "WhileDoElse": Builtin(CONTROL, children=(2, 3)),
    **{f"Switch{n}": _switch(n) for n in range(2, 7)},
    "Delay": Builtin(DECORATOR, ("delay_msec",)),
    "ForceFailure": Builtin(DECORATOR),
    "ForceSuccess": Builtin(DECORATOR),
    "Inverter": Builtin(DECORATOR),
    "KeepRunningUntilFailure": Builtin(DECORATOR),
    "LoopBool": _LOOP,
    "LoopDouble": _LOOP,
    "LoopInt": _LOOP,
    "LoopString": _LOOP,
    "Precondition": Builtin(DECORATOR, ("if",), ("else",)),
    "Repeat": Builtin(DECORATOR, ("num_cycles",)),
    "RetryUntilSuccessful": Builtin(DECORATOR, ("num_attempts",)),
    "RunOnce": Builtin(DECORATOR, (), ("then_skip",)),
    "SkipUnlessUpdated": Builtin(DECORATOR, ("entry",)),
    "Timeout": Builtin(DECORATOR, ("msec",)),
    "WaitValueUpdate": Builtin(DECORATOR, ("entry",)),
}


def allowed_port_name(name: str) -> bool:
    """BT.CPP's ``IsAllowedPortName``: starts with a letter, no forbidden character, not
    reserved (``name``, ``ID``, ``_autoremap``, ...)."""
    if not name or name in RESERVED_ATTRIBUTES:
        return False
    if not (name[0].isalpha() or ord(name[0]) >= 0x80):
        return False
    return not any(c in _FORBIDDEN_NAME_CHARS or ord(c) < 32 or ord(c) == 127 for c in name)


def allowed_model_name(name: str) -> bool:
    """BT.CPP's rule for a node type or tree ID: not empty, not ``Root``, no forbidden char."""
    if not name or name == "Root":
        return False
    return not any(c in _FORBIDDEN_NAME_CHARS or ord(c) < 32 or ord(c) == 127 for c in name)


# -- export -------------------------------------------------------------------------------------


@dataclass
class _El:
    """An element being built: tag, attributes in writing order, children."""

    tag: str
    attrib: dict[str, str] = field(default_factory=dict)
    children: list[_El] = field(default_factory=list)
    text: str | None = None

    def to_xml(self) -> ET.Element:
        element = ET.Element(self.tag, self.attrib)
        if self.text:
            element.text = self.text
        element.extend(child.to_xml() for child in self.children)
        return element


def export_btcpp(graph: Graph, resolver: Resolver, *, name: str) -> str:
    """The program ``graph`` as BehaviorTree.CPP v4 XML text, its main tree called ``name``.

    The graph must be valid (a ``GraphError`` names its first problem); names BT.CPP cannot
    carry (a port called ``name``, a tree ID with a dot) raise ``BtcppError``. The same graph
    gives the same bytes: the text is pretty-printed, UTF-8, with an XML declaration.
    """
    check(graph, resolver)
    return _Exporter(resolver, name).run(graph)


class _Exporter:
    """One export: the trees written so far and the primitive and behavior models they use."""

    def __init__(self, resolver: Resolver, name: str) -> None:
        self.resolver = resolver
        self.name = name
        self.trees: dict[str, _El] = {}
        self.behaviors: dict[str, Graph] = {}
        self.primitives: dict[str, tuple[tuple[Port, ...], tuple[Port, ...], str]] = {}
        self.elements = 0

    def run(self, graph: Graph) -> str:
        if not allowed_model_name(self.name):
            raise BtcppError(
                f"{self.name!r} cannot be a BehaviorTree ID: use letters, digits, _ or -"
            )
        self.trees[self.name] = _Compiler(self, graph, self.name).tree()
        names = [self.name, *sorted(n for n in self.trees if n != self.name)]
        clash = sorted(set(names) & (set(self.primitives) | set(BUILTINS)))
        if clash:
            raise BtcppError(
                f"{clash[0]} names both a behavior tree and a node type; BT.CPP needs them apart"
            )
        root = _El("root", {"BTCPP_format": FORMAT, "main_tree_to_execute": self.name})
        root.children.extend(self.trees[n] for n in names)
        root.children.append(self.models())
        element = root.to_xml()
        ET.indent(element, space="  ")
        body = ET.tostring(element, encoding="unicode")
        return f'<?xml version="1.0" encoding="UTF-8"?>\n{body}\n'

    def models(self) -> _El:
        model = _El("TreeNodesModel")
        for prim in sorted(self.primitives):
            inputs, outputs, doc = self.primitives[prim]
            element = _El(ACTION, {"ID": prim})
            element.children.extend(_port_model(p, "input_port") for p in inputs)
            element.children.extend(_port_model(p, "output_port") for p in outputs)
            if doc:
                element.children.append(_El("description", text=doc))
            model.children.append(element)
        for behavior in sorted(self.behaviors):
            body = self.behaviors[behavior]
            element = _El(SUBTREE, {"ID": behavior})
            element.children.extend(_port_model(p.as_port(), "input_port") for p in body.inputs)
            element.children.extend(_port_model(p.as_port(), "output_port") for p in body.outputs)
            model.children.append(element)
        return model

    def count(self) -> None:
        self.elements += 1
        if self.elements > MAX_ELEMENTS:
            raise BtcppError(
                f"the program unfolds into more than {MAX_ELEMENTS} BT.CPP nodes; join its "
                "paths into fewer meeting points or split it into nested behaviors"
            )

    def use_primitive(self, node: Node, ports: tuple[tuple[Port, ...], tuple[Port, ...]]) -> None:
        from repertoire.programs.registry import primitive_class

        assert node.primitive is not None
        if node.primitive in self.primitives:
            return
        if not allowed_model_name(node.primitive):
            raise BtcppError(f"primitive {node.primitive!r} cannot be a BT.CPP node type name")
        for port in (*ports[0], *ports[1]):
            _require_port_name(port.name, f"primitive {node.primitive}")
        doc = (primitive_class(node.primitive).__doc__ or "").strip()
        self.primitives[node.primitive] = (*ports, doc.splitlines()[0] if doc else "")

    def use_behavior(self, behavior: str) -> Graph:
        body = self.resolver.behavior_graph(behavior)
        if body is None:
            raise BtcppError(f"behavior {behavior} has no body yet; it cannot be exported")
        if behavior not in self.trees:
            if behavior == self.name:
                raise BtcppError(f"the program and a nested behavior are both called {behavior}")
            if not allowed_model_name(behavior):
                raise BtcppError(f"behavior {behavior!r} cannot be a BehaviorTree ID")
            self.behaviors[behavior] = body  # validated: a behavior never contains itself
            self.trees[behavior] = _Compiler(self, body, behavior).tree()
        return body


def _port_model(port: Port, tag: str) -> _El:
    attrib = {"name": port.name, "type": port.type}
    if tag == "input_port" and port.default is not None:
        attrib["default"] = port.default
    return _El(tag, attrib, text=port.doc or None)


def _require_port_name(name: str, owner: str) -> None:
    if not allowed_port_name(name):
        raise BtcppError(
            f"{owner} has a port {name!r}, which BT.CPP cannot carry (a port name starts with "
            f"a letter, has no . : / or spaces, and is not one of name, ID, _autoremap); "
            "rename it"
        )


def _require_text(text: str, what: str) -> None:
    if any(ord(c) < 32 and c not in "\t\n\r" for c in text):
        raise BtcppError(f"{what} {text!r} has a control character, which XML cannot hold")


def _sanitize(text: str) -> str:
    name = re.sub(r"[^A-Za-z0-9_]", "_", text)
    return name if name[:1].isalpha() else f"n_{name}"


class _Compiler:
    """One graph (the program or a behavior body) as one ``<BehaviorTree>``."""

    def __init__(self, exporter: _Exporter, graph: Graph, tree_id: str) -> None:
        self.ex, self.graph, self.tree_id = exporter, graph, tree_id
        self.ports = {n: node_ports(node, exporter.resolver) for n, node in graph.nodes.items()}
        self.order = {n: i for i, n in enumerate(self._topological())}
        self.reach = {n: self._reachable(n) for n in graph.nodes}
        self.entries = self._entries()
        self._valid: dict[tuple[str, str, str | None], bool] = {}

    # -- data --------------------------------------------------------------------------------
    def _entries(self) -> dict[str, str]:
        """Blackboard entry of each ``$input``, ``node.port`` (outputs) and ``node.<port``
        (an unwired optional input of a nested behavior)."""
        entries: dict[str, str] = {}
        used: set[str] = set()
        where = f"behavior {self.tree_id}"
        for port in (*self.graph.inputs, *self.graph.outputs):
            if not _IDENTIFIER.match(port.name) or not allowed_port_name(port.name):
                raise BtcppError(
                    f"{where} has a port {port.name!r}; BT.CPP needs a letter followed by "
                    "letters, digits or _, and not name or ID"
                )
            if port.name in used:
                raise BtcppError(f"{where} has an input and an output both called {port.name}")
            used.add(port.name)
        for port in self.graph.inputs:
            entries[f"${port.name}"] = port.name
        for port in self.graph.outputs:
            assert port.source is not None
            if port.source in entries:
                raise BtcppError(
                    f"{where}: outputs {entries[port.source]} and {port.name} both come from "
                    f"{port.source}; BT.CPP remaps a port to one entry only"
                )
            entries[port.source] = port.name

        def fresh(base: str) -> str:
            name, k = _sanitize(base), 2
            candidate = name
            while candidate in used:
                candidate, k = f"{name}_{k}", k + 1
            used.add(candidate)
            return candidate

        for node_id, node in self.graph.nodes.items():
            inputs, outputs = self.ports[node_id]
            for out in outputs:
                key = f"{node_id}.{out.name}"
                if key not in entries:
                    entries[key] = fresh(f"{node_id}_{out.name}")
            if node.behavior is not None:
                for inp in inputs:
                    given = node.inputs.get(inp.name)
                    if given is None or (given.source is None and given.value is None):
                        entries[f"{node_id}.<{inp.name}"] = fresh(f"{node_id}_{inp.name}")
        return entries

    def _attributes(self, node: Node) -> dict[str, str]:
        inputs, outputs = self.ports[node.id]
        _require_text(node.id, f"{self.tree_id}: the node id")
        attrib = {"name": node.id}
        for port in inputs:
            given = node.inputs.get(port.name)
            if given is not None and given.value is not None:
                value = given.value
                if value.startswith("{") and value.endswith("}"):
                    raise BtcppError(
                        f"{self.tree_id}/{node.id}.{port.name}: the literal {value!r} would be "
                        "read by BT.CPP as a blackboard entry"
                    )
                _require_text(value, f"{self.tree_id}/{node.id}.{port.name}: the literal")
                attrib[port.name] = value
            elif given is not None and given.source is not None:
                attrib[port.name] = "{" + self._entry(given.source) + "}"
            elif node.behavior is not None:
                attrib[port.name] = "{" + self.entries[f"{node.id}.<{port.name}"] + "}"
        for port in outputs:
            attrib[port.name] = "{" + self.entries[f"{node.id}.{port.name}"] + "}"
        return attrib

    def _entry(self, source: str) -> str:
        node, port = split_source(source)
        return self.entries[f"${port}" if node == "$" else source]

    # -- control -----------------------------------------------------------------------------
    def _topological(self) -> list[str]:
        order: list[str] = []
        seen: set[str] = set()

        def visit(n: str) -> None:
            seen.add(n)
            for target in self.graph.children(n):
                if target not in seen:
                    visit(target)
            order.append(n)

        for n in self.graph.nodes:
            if n not in seen:
                visit(n)
        return order[::-1]

    def _reachable(self, start: str) -> frozenset[str]:
        seen, todo = {start}, [start]
        while todo:
            for target in self.graph.children(todo.pop()):
                if target not in seen:
                    seen.add(target)
                    todo.append(target)
        return frozenset(seen)

    def tree(self) -> _El:
        return _El(
            "BehaviorTree",
            {"ID": self.tree_id},
            [self._block(self._chain(self.graph.start, None), None)],
        )

    def _succ(self, n: str, when: str) -> str | None:
        return self.graph.successor(n, when)

    def _ends_at(self, n: str | None, j: str, stop: str | None) -> bool:
        """Whether every path from ``n`` reaches ``j`` (before ``stop``) or ends by failing:
        then ``S(n, j)`` succeeds exactly when the program goes on at ``j``."""
        if n is None:
            return False  # the behavior ends here, succeeding
        if n == j:
            return True
        if n == stop:
            return False
        key = (n, j, stop)
        if key not in self._valid:
            self._valid[key] = False  # acyclic: never consulted while computing
            node = self.graph.nodes[n]
            if node.control == BRANCH:
                ok = all(self._ends_at(self._succ(n, w), j, stop) for w in (TRUE_EDGE, FALSE_EDGE))
            else:
                fail = self._succ(n, FAILURE_EDGE)
                ok = self._ends_at(self._succ(n, SUCCESS_EDGE), j, stop) and (
                    fail is None or self._ends_at(fail, j, stop)
                )
            self._valid[key] = ok
        return self._valid[key]

    def _meeting(self, a: str | None, b: str | None, stop: str | None) -> str | None:
        """The first node (in control order) where the paths from ``a`` and ``b`` meet, each
        path reaching it unless it fails first; None when they never meet so."""
        if a is None or b is None:
            return None
        candidates = set(self.reach[a] & self.reach[b])
        if stop is not None:
            candidates.add(stop)
        for j in sorted(candidates, key=lambda n: self.order[n]):
            if self._ends_at(a, j, stop) and self._ends_at(b, j, stop):
                return j
        return None

    def _chain(self, start: str | None, stop: str | None) -> list[_El]:
        """What runs from ``start`` until ``stop`` (None: the end of the behavior), in order."""
        items: list[_El] = []
        current = start
        while current is not None and current != stop:
            node = self.graph.nodes[current]
            if node.control == BRANCH:
                yes, no = self._succ(current, TRUE_EDGE), self._succ(current, FALSE_EDGE)
                condition = self._condition(node)
                join = self._meeting(yes, no, stop)
                until = join if join is not None else stop
                items.append(
                    self._make(
                        "IfThenElse",
                        {"name": node.id},
                        [
                            condition,
                            self._block(self._chain(yes, until), f"{node.id}.true"),
                            self._block(self._chain(no, until), f"{node.id}.false"),
                        ],
                    )
                )
                if join is None:
                    break
                current = join
                continue
            action = self._action(node)
            ok, fail = self._succ(current, SUCCESS_EDGE), self._succ(current, FAILURE_EDGE)
            if fail is None:
                items.append(action)
                current = ok
                continue
            if ok is None:  # success ends the behavior, failure recovers
                recovery = self._block(self._chain(fail, stop), f"{node.id}.recover")
                items.append(
                    self._make("Fallback", {"name": f"{node.id}.or_recover"}, [action, recovery])
                )
                break
            join = self._meeting(ok, fail, stop)
            if join is not None and join == ok == fail:
                items.append(self._make("ForceSuccess", {"name": f"{node.id}.either"}, [action]))
            elif join is not None and join == ok:
                recovery = self._block(self._chain(fail, join), f"{node.id}.recover")
                items.append(
                    self._make("Fallback", {"name": f"{node.id}.or_recover"}, [action, recovery])
                )
            else:
                until = join if join is not None else stop
                items.append(
                    self._make(
                        "IfThenElse",
                        {"name": f"{node.id}.succeeded"},
                        [
                            action,
                            self._block(self._chain(ok, until), f"{node.id}.then"),
                            self._block(self._chain(fail, until), f"{node.id}.recover"),
                        ],
                    )
                )
                if join is None:
                    break
            current = join
        return items

    def _make(
        self, tag: str, attrib: dict[str, str] | None = None, children: Iterable[_El] = ()
    ) -> _El:
        self.ex.count()
        return _El(tag, attrib or {}, list(children))

    def _block(self, items: list[_El], name: str | None) -> _El:
        if not items:
            return self._make("AlwaysSuccess")
        if len(items) == 1:
            return items[0]
        return self._make("Sequence", {"name": name} if name else {}, items)

    def _condition(self, node: Node) -> _El:
        given = node.inputs.get("condition")
        assert given is not None  # validated: the branch input is mandatory
        if given.value is not None:
            code = PORT_TYPES["Bool"].format(PORT_TYPES["Bool"].parse(given.value))
        else:
            assert given.source is not None
            entry = self._entry(given.source)
            if not _IDENTIFIER.match(entry):
                raise BtcppError(f"{self.tree_id}/{node.id}: {entry!r} is not a script name")
            code = f"{entry} == true"
        return self._make("ScriptCondition", {"name": f"{node.id}.condition", "code": code})

    def _action(self, node: Node) -> _El:
        ports = self.ports[node.id]
        if node.primitive is not None:
            self.ex.use_primitive(node, ports)
            element = self._make(node.primitive, self._attributes(node))
        else:
            assert node.behavior is not None
            self.ex.use_behavior(node.behavior)
            attrib = self._attributes(node)
            element = self._make(SUBTREE, {"ID": node.behavior, **attrib})
        if node.retries > 0:
            element = self._make(
                "RetryUntilSuccessful",
                {"name": f"{node.id}.retry", "num_attempts": str(node.retries + 1)},
                [element],
            )
        return element


# -- check --------------------------------------------------------------------------------------


@dataclass
class _Model:
    kind: str
    ports: dict[str, tuple[str, str, str | None]]  # name -> (direction, type, default)


def check_btcpp(xml_text: str) -> list[str]:
    """What in ``xml_text`` breaks the BT.CPP 4 rules we rely on; an empty list: none.

    Checked: ``<root BTCPP_format="4">`` with a ``main_tree_to_execute`` that names one of its
    ``<BehaviorTree>``s (each with a unique ID and exactly one child); every node is a BT.CPP
    builtin or has a model in the one ``<TreeNodesModel>``; each ``<SubTree ID>`` names a tree;
    children counts (actions and conditions none, decorators exactly one, IfThenElse and
    WhileDoElse two or three, SwitchN N+1, other controls at least one); every port attribute
    of a node is declared in its model, builtins carry their mandatory ports, outputs name a
    ``{entry}``, scripts name entries without braces, a SubTree remaps its model's ports; port
    and ID names follow BT.CPP's name rules; entries are not read and written as unrelated
    types (our subtyping applies; see the module docstring).
    """
    try:
        root = _fromstring(xml_text.encode("utf-8") if isinstance(xml_text, str) else xml_text)
    except ET.ParseError as exc:
        return [f"the XML is not well-formed: {exc}"]
    except Exception as exc:  # defusedxml refuses entities and DTDs with its own errors
        return [f"the XML cannot be read safely: {exc}"]
    return _Checker(root).run()


class _Checker:
    def __init__(self, root: ET.Element) -> None:
        self.root = root
        self.problems: list[str] = []
        self.models: dict[str, _Model] = {}
        self.trees: dict[str, ET.Element] = {}

    def add(self, where: str, message: str) -> None:
        self.problems.append(f"{where}: {message}" if where else message)

    def run(self) -> list[str]:
        root = self.root
        if root.tag != "root":
            self.add("", f"the document element is <{root.tag}>; BT.CPP needs <root>")
            return self.problems
        fmt = root.get("BTCPP_format")
        if fmt != FORMAT:
            found = "no BTCPP_format" if fmt is None else f'BTCPP_format="{fmt}"'
            self.add("root", f'has {found}; BT.CPP 4 needs BTCPP_format="4"')
        for child in root:
            if child.tag not in ("BehaviorTree", "TreeNodesModel", "include"):
                self.add(
                    "root",
                    f"<{child.tag}> is not allowed here (BehaviorTree, TreeNodesModel or include)",
                )
        self.read_models()
        for tree in root.findall("BehaviorTree"):
            tree_id = tree.get("ID")
            if not tree_id:
                self.add("root", "a <BehaviorTree> has no ID")
                continue
            if tree_id in self.trees:
                self.add(f"BehaviorTree {tree_id}", "the ID is used twice")
            elif not allowed_model_name(tree_id):
                self.add(f"BehaviorTree {tree_id}", "the ID has a character BT.CPP forbids")
            elif tree_id in BUILTINS or (
                tree_id in self.models and self.models[tree_id].kind != SUBTREE
            ):
                self.add(f"BehaviorTree {tree_id}", "the ID is the name of a node type")
            self.trees.setdefault(tree_id, tree)
        main = root.get("main_tree_to_execute")
        if main is None:
            self.add("root", "has no main_tree_to_execute")
        elif main not in self.trees:
            self.add("root", f"main_tree_to_execute={main!r} names no <BehaviorTree>")
        for tree_id, tree in self.trees.items():
            nodes = list(tree)
            if len(nodes) != 1:
                self.add(f"BehaviorTree {tree_id}", f"has {len(nodes)} children; it needs one")
            usage: dict[str, list[tuple[str, str, str]]] = {}
            for node in nodes:
                self.node(node, tree_id, usage)
            self.check_types(tree_id, usage)
        return self.problems

    def read_models(self) -> None:
        models = self.root.findall("TreeNodesModel")
        if len(models) > 1:
            self.add("root", "has more than one <TreeNodesModel>")
        for holder in models:
            for model in holder:
                kind, model_id = model.tag, model.get("ID")
                if kind not in MODEL_KINDS:
                    self.add(
                        "TreeNodesModel", f"<{kind}> is not a model (use {', '.join(MODEL_KINDS)})"
                    )
                    continue
                if not model_id:
                    self.add("TreeNodesModel", f"a <{kind}> model has no ID")
                    continue
                where = f"TreeNodesModel/{model_id}"
                if model_id in self.models:
                    self.add(where, "is modelled twice")
                if not allowed_model_name(model_id):
                    self.add(where, "the ID has a character BT.CPP forbids")
                ports: dict[str, tuple[str, str, str | None]] = {}
                for port in model:
                    if port.tag in ("description", "MetadataFields"):
                        continue
                    if port.tag not in ("input_port", "output_port", "inout_port"):
                        self.add(
                            where,
                            f"<{port.tag}> is not a port (input_port, output_port, inout_port)",
                        )
                        continue
                    port_name = port.get("name")
                    if not port_name:
                        self.add(where, f"an <{port.tag}> has no name")
                        continue
                    if not allowed_port_name(port_name):
                        self.add(where, f"the port name {port_name!r} is not allowed by BT.CPP")
                    if port_name in ports:
                        self.add(where, f"declares the port {port_name} twice")
                    direction = port.tag.split("_")[0]
                    ports[port_name] = (direction, port.get("type", ""), port.get("default"))
                self.models.setdefault(model_id, _Model(kind, ports))

    def node(
        self, element: ET.Element, path: str, usage: dict[str, list[tuple[str, str, str]]]
    ) -> None:
        tag = element.tag
        label = tag if element.get("name") is None else f"{tag}[{element.get('name')}]"
        where = f"{path}/{label}"
        children = list(element)
        if tag == SUBTREE:
            self.subtree(element, where, usage)
            if children:
                self.add(where, "a <SubTree> has no children")
            return
        explicit = tag in (ACTION, CONDITION, CONTROL, DECORATOR)
        type_id = element.get("ID") if explicit else tag
        if explicit and not type_id:
            self.add(where, f"<{tag}> needs the attribute ID")
            return
        assert type_id is not None
        builtin = BUILTINS.get(type_id)
        model = self.models.get(type_id)
        ports: dict[str, tuple[str, str, str | None]]
        if builtin is not None:
            kind, ports = builtin.kind, dict.fromkeys(builtin.ports, ("input", "", None))
            for required in builtin.required:
                if required not in element.attrib:
                    self.add(where, f"{type_id} needs the attribute {required}")
            low, high = builtin.child_range()
        elif model is not None and model.kind != SUBTREE:
            kind, ports = model.kind, model.ports
            low, high = Builtin(kind).child_range()
        elif model is not None:
            self.add(where, f'{type_id} is a SubTree; write <SubTree ID="{type_id}"/>')
            return
        else:
            self.add(
                where, f"{type_id} is neither a BT.CPP builtin nor modelled in <TreeNodesModel>"
            )
            return
        if explicit and tag != kind:
            self.add(where, f"{type_id} is a {kind}, not a {tag}")
        if len(children) < low or (high is not None and len(children) > high):
            wanted = (
                f"exactly {low}"
                if low == high
                else f"{low} to {high}"
                if high
                else f"at least {low}"
            )
            self.add(where, f"{type_id} has {len(children)} children; it needs {wanted}")
        for attr, value in element.attrib.items():
            if attr in RESERVED_ATTRIBUTES:
                if attr == "ID" and not explicit:
                    self.add(where, f"<{tag}> takes no ID attribute")
                continue
            if not allowed_port_name(attr):
                if not attr.startswith("_"):
                    self.add(where, f"{attr!r} is not a valid BT.CPP port name")
                continue
            if attr not in ports:
                self.add(where, f"the port {attr} is not declared in the model of {type_id}")
                continue
            direction, port_type, _ = ports[attr]
            self.port_value(where, attr, value, direction, port_type, usage)
        if type_id in ("Script", "ScriptCondition", "Precondition"):
            code = element.get("code", element.get("if", ""))
            if "{" in code or "}" in code:
                self.add(
                    where, "a script names entries without braces (rec_found, not {rec_found})"
                )
        for child in children:
            self.node(child, where, usage)

    def subtree(
        self, element: ET.Element, where: str, usage: dict[str, list[tuple[str, str, str]]]
    ) -> None:
        subtree_id = element.get("ID")
        if not subtree_id:
            self.add(where, "<SubTree> needs the attribute ID")
            return
        if subtree_id not in self.trees:
            self.add(where, f"SubTree ID {subtree_id!r} names no <BehaviorTree>")
        if subtree_id in BUILTINS or (
            subtree_id in self.models and self.models[subtree_id].kind != SUBTREE
        ):
            self.add(where, f"SubTree ID {subtree_id!r} is the name of a node type")
        model = self.models.get(subtree_id)
        ports = model.ports if model is not None and model.kind == SUBTREE else None
        autoremap = element.get("_autoremap", "false").lower() in ("true", "1")
        for attr, value in element.attrib.items():
            if attr in RESERVED_ATTRIBUTES or not allowed_port_name(attr):
                continue
            if ports is None:
                continue
            if attr not in ports:
                self.add(where, f"the port {attr} is not declared in the model of {subtree_id}")
                continue
            direction, port_type, _ = ports[attr]
            self.port_value(where, attr, value, direction, port_type, usage)
        for port_name, (_, _, default) in (ports or {}).items():
            if port_name not in element.attrib and default is None and not autoremap:
                self.add(
                    where,
                    f"the SubTree model of {subtree_id} has the mandatory port "
                    f"{port_name}, which is not remapped",
                )

    def port_value(
        self,
        where: str,
        attr: str,
        value: str,
        direction: str,
        port_type: str,
        usage: dict[str, list[tuple[str, str, str]]],
    ) -> None:
        is_key = value.startswith("{") and value.endswith("}")
        if is_key:
            match = _KEY.match(value)
            if match is None:
                self.add(where, f"{attr}={value!r} is not a valid blackboard entry")
                return
            if value != "{=}":
                usage.setdefault(match.group(1), []).append(
                    (direction, port_type, f"{where}.{attr}")
                )
        elif direction == "output":
            self.add(where, f"the output port {attr} must name a blackboard entry, like {{{attr}}}")

    def check_types(self, tree_id: str, usage: dict[str, list[tuple[str, str, str]]]) -> None:
        for key in sorted(usage):
            uses = usage[key]
            writers = [u for u in uses if u[0] in ("output", "inout")]
            readers = [u for u in uses if u[0] in ("input", "inout")]
            reported = False
            for _, w_type, w_where in writers:
                for _, r_type, r_where in readers:
                    if not reported and not _fits(r_type, w_type):
                        self.add(
                            f"BehaviorTree {tree_id}",
                            f"entry {{{key}}} is written as a {w_type} ({w_where}) but read as a "
                            f"{r_type} ({r_where})",
                        )
                        reported = True


def _fits(input_type: str, output_type: str) -> bool:
    """Whether an input of ``input_type`` may read an entry written as ``output_type``."""
    if not input_type or not output_type or input_type == output_type:
        return True
    if ANY in (input_type, output_type) or "AnyTypeAllowed" in (input_type, output_type):
        return True
    if input_type in PORT_TYPES and output_type in PORT_TYPES:
        try:
            return PORT_TYPES.accepts(input_type, output_type)
        except PortError:  # pragma: no cover - both names are registered
            return False
    return False


__all__ = [
    "BUILTINS",
    "BtcppError",
    "Builtin",
    "allowed_model_name",
    "allowed_port_name",
    "check_btcpp",
    "export_btcpp",
]
