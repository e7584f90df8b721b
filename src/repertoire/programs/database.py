"""The behavior database and program files, in the paper's XML form.

The paper stores each behavior with its name, VARIABLES, PRECOND and EFFECT (a ``!`` negates)::

    <BEHAVIOR name="PICK_UP_OBJECT" cost="1">
      <VARIABLES>x - object</VARIABLES>
      <PRECOND>OBJECT_IN_FRONT<VARIABLES>x</VARIABLES></PRECOND>
      <EFFECT>OBJECT_IN_GRIPPER<VARIABLES>x</VARIABLES></EFFECT>
      <EFFECT>!OBJECT_IN_FRONT<VARIABLES>x</VARIABLES></EFFECT>
      <BODY start="grasp"> ... nodes, NEXT edges, its own INPUT/OUTPUT ports ... </BODY>
      <TRAINING> ... one TRAINED per trained node: its demonstration file and values ... </TRAINING>
    </BEHAVIOR>

around which a ``<BEHAVIORS>`` file declares the TYPES, CONSTANTS and PREDICATES the planner
needs. A ``<PROGRAM>`` file holds one body, its instances' training, and an optional start
``STATE``. ``schema/behaviors.rng`` (RELAX NG) is the documented schema of both; the tests
validate what we write against it.

Reading is safe (``xml_io``: no DTD, no entities), every error names its file and line, and
writing is byte-stable: ``write(read(f))`` reproduces a file we wrote, byte for byte.
Variables are written as in the paper (``x``); the model holds them as PDDL does (``?x``).
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

from repertoire.files import write_text
from repertoire.programs.actions import Training
from repertoire.programs.graph import (
    CONTROLS,
    SUCCESS_EDGE,
    Edge,
    Graph,
    Input,
    InterfacePort,
    Node,
)
from repertoire.programs.strips import (
    EQUALITY,
    ROOT_TYPE,
    Atom,
    Domain,
    Predicate,
    Signature,
    TypedName,
    format_atoms,
    parse_atoms,
)
from repertoire.programs.xml_io import Element, XmlError, read_xml, to_xml

FORMAT_VERSION = "1"
SCHEMA = Path(__file__).with_name("schema") / "behaviors.rng"


class DatabaseError(XmlError):
    """A behavior database or program file holds something we cannot use; names file and line."""


@dataclass
class Behavior:
    """One stored behavior: what the planner knows of it, its body, and its training."""

    signature: Signature
    body: Graph | None = None
    training: dict[str, Training] = field(default_factory=dict)
    doc: str = ""
    line: int | None = None

    @property
    def name(self) -> str:
        return self.signature.name

    @property
    def trained(self) -> bool:
        """Whether it was stored with training data (a trained behavior, like PICK_UP.MILK)."""
        return bool(self.training)


@dataclass
class BehaviorDatabase:
    """Behaviors by name, plus the types, constants and predicates their conditions use."""

    name: str = "behaviors"
    types: dict[str, str | None] = field(default_factory=lambda: {ROOT_TYPE: None})
    constants: tuple[TypedName, ...] = ()
    predicates: dict[str, Predicate] = field(default_factory=dict)
    behaviors: dict[str, Behavior] = field(default_factory=dict)
    path: Path | None = None

    # -- the resolver a graph's validation and the executor use ----------------------------
    def behavior_graph(self, name: str) -> Graph | None:
        return self.behaviors[name].body

    def behavior_names(self) -> Iterable[str]:
        return self.behaviors.keys()

    def get(self, name: str) -> Behavior:
        """The behavior called ``name``; an unknown one is refused with the closest names."""
        from repertoire.errors import UnknownNameError
        from repertoire.programs.ports import did_you_mean

        try:
            return self.behaviors[name]
        except KeyError:
            raise UnknownNameError(
                f"unknown behavior {name!r}{did_you_mean(name, self.behaviors)}"
            ) from None

    def by_signature_name(self, name: str) -> Behavior:
        """The behavior whose name matches a plan step's action name (case-insensitive)."""
        for behavior in self.behaviors.values():
            if behavior.name.lower() == name.lower():
                return behavior
        return self.get(name)

    def domain(self) -> Domain:
        """The planner's view: every behavior's signature over the declared symbols."""
        return Domain(
            self.name,
            dict(self.types),
            tuple(self.constants),
            dict(self.predicates),
            [b.signature for b in self.behaviors.values()],
        )

    @classmethod
    def from_domain(cls, domain: Domain) -> BehaviorDatabase:
        """A database with one untrained, bodiless behavior per action of ``domain``."""
        return cls(
            domain.name,
            dict(domain.types),
            tuple(domain.constants),
            dict(domain.predicates),
            {a.name: Behavior(a) for a in domain.actions},
        )

    def add(self, behavior: Behavior, *, replace: bool = False) -> Behavior:
        """Add a behavior; the planner considers it from the next plan on (the paper's DROP)."""
        if behavior.name in self.behaviors and not replace:
            raise DatabaseError(
                f"a behavior called {behavior.name} exists already; pick another name"
            )
        self.behaviors[behavior.name] = behavior
        return behavior

    def set_cost(self, name: str, cost: float) -> Behavior:
        """Change a behavior's preference cost (skill refinement)."""
        from dataclasses import replace

        behavior = self.get(name)
        behavior.signature = replace(behavior.signature, cost=cost)
        return behavior

    # -- XML ------------------------------------------------------------------------------
    @classmethod
    def read(cls, path: str | os.PathLike[str]) -> BehaviorDatabase:
        """Read a ``<BEHAVIORS>`` file (safely; errors name the line)."""
        root = read_xml(path, what="behavior database")
        database = database_from_element(root, str(path))
        database.path = Path(path)
        return database

    def to_xml(self) -> str:
        """The database as XML text (stable: the same database, the same bytes)."""
        return to_xml(database_element(self))

    def write(self, path: str | os.PathLike[str]) -> Path:
        """Write the database atomically."""
        self.path = Path(path)
        return write_text(path, self.to_xml())


@dataclass
class Program:
    """A program: one body graph, its node instances' training, and an optional start state."""

    name: str
    body: Graph
    training: dict[str, Training] = field(default_factory=dict)
    state: tuple[Atom, ...] = ()
    doc: str = ""
    path: Path | None = None

    @property
    def workspace(self) -> Path:
        """Where the program's training files live: the folder of the program file."""
        return self.path.parent if self.path is not None else Path.cwd()

    @classmethod
    def read(cls, path: str | os.PathLike[str]) -> Program:
        """Read a ``<PROGRAM>`` file (safely; errors name the line)."""
        root = read_xml(path, what="program")
        program = program_from_element(root, str(path))
        program.path = Path(path)
        return program

    def to_xml(self) -> str:
        return to_xml(program_element(self))

    def write(self, path: str | os.PathLike[str] | None = None) -> Path:
        """Write the program atomically (to its own file when no path is given)."""
        target = Path(path) if path is not None else self.path
        if target is None:
            raise DatabaseError("the program has no file yet; give a path")
        self.path = target
        return write_text(target, self.to_xml())


# -- reading ------------------------------------------------------------------------------
class _Reader:
    """Element-to-model conversion with file and line in every error."""

    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, element: Element | None, message: str) -> DatabaseError:
        line = f"line {element.line}: " if element is not None and element.line else ""
        return DatabaseError(f"{self.source}: {line}{message}")

    def attr(self, element: Element, name: str) -> str:
        value = element.attrib.get(name)
        if value is None or not value.strip():
            raise self.fail(element, f"<{element.tag}> needs a {name} attribute")
        return value.strip()

    def number(self, element: Element, name: str, default: float, *, minimum: float) -> float:
        text = element.attrib.get(name)
        if text is None:
            return default
        try:
            value = float(text)
        except ValueError:
            value = math.nan
        if not math.isfinite(value) or value < minimum:
            raise self.fail(element, f"{name}={text[:20]!r} must be a number >= {minimum:g}")
        return value

    def integer(self, element: Element, name: str, default: int) -> int:
        text = element.attrib.get(name)
        if text is None:
            return default
        if not text.strip().isdigit() or len(text.strip()) > 6:
            raise self.fail(element, f"{name}={text[:20]!r} must be a whole number >= 0")
        return int(text)

    def only(self, element: Element, allowed: tuple[str, ...]) -> None:
        for child in element.children:
            if child.tag not in allowed:
                raise self.fail(
                    child,
                    f"unexpected <{child.tag}> in <{element.tag}> (allowed: {', '.join(allowed)})",
                )

    def typed_list(self, element: Element) -> tuple[TypedName, ...]:
        """``x y - block z - place`` (PDDL's typed list) -> typed names (variables get ``?``)."""
        words = element.text.split()
        names: list[TypedName] = []
        pending: list[str] = []
        i = 0
        while i < len(words):
            if words[i] == "-":
                if i + 1 >= len(words) or not pending:
                    raise self.fail(
                        element, f"a '-' must stand between names and a type in {element.text!r}"
                    )
                names.extend(TypedName(n, words[i + 1].lower()) for n in pending)
                pending = []
                i += 2
                continue
            pending.append(words[i].lower())
            i += 1
        names.extend(TypedName(n) for n in pending)
        return tuple(names)

    def literal(self, element: Element, variables: set[str]) -> Atom:
        name = element.text.split()[0] if element.text.split() else ""
        if not name:
            raise self.fail(element, f"<{element.tag}> needs a predicate name as its text")
        positive = not name.startswith("!")
        predicate = name.lstrip("!").lower()
        if not predicate:
            raise self.fail(element, f"<{element.tag}> needs a predicate name after '!'")
        if len(element.text.split()) > 1:
            raise self.fail(
                element, f"<{element.tag}> text is one predicate name; put arguments in <VARIABLES>"
            )
        self.only(element, ("VARIABLES",))
        held = element.find("VARIABLES")
        args = tuple(held.text.lower().split()) if held is not None else ()
        return Atom(predicate, tuple(f"?{a}" if a in variables else a for a in args), positive)


def database_from_element(root: Element, source: str) -> BehaviorDatabase:
    """A ``BehaviorDatabase`` from a parsed ``<BEHAVIORS>`` element."""
    r = _Reader(source)
    if root.tag != "BEHAVIORS":
        raise r.fail(
            root, f"the root element is <{root.tag}>, not <BEHAVIORS>; is this a behavior database?"
        )
    r.only(root, ("TYPES", "CONSTANTS", "PREDICATES", "BEHAVIOR"))
    db = BehaviorDatabase(root.attrib.get("name", "behaviors"))
    for types in root.find_all("TYPES"):
        r.only(types, ("TYPE",))
        for t in types.children:
            db.types[r.attr(t, "name").lower()] = t.attrib.get("parent", ROOT_TYPE).lower()
    db.types[ROOT_TYPE] = None
    for parent_of in list(db.types):
        _check_type_chain(db.types, parent_of, r, root)
    constants = []
    for block in root.find_all("CONSTANTS"):
        r.only(block, ("CONSTANT",))
        for c in block.children:
            constants.append(
                TypedName(r.attr(c, "name").lower(), c.attrib.get("type", ROOT_TYPE).lower())
            )
    db.constants = tuple(constants)
    for block in root.find_all("PREDICATES"):
        r.only(block, ("PREDICATE",))
        for p in block.children:
            r.only(p, ("VARIABLES",))
            held = p.find("VARIABLES")
            params = r.typed_list(held) if held is not None else ()
            name = r.attr(p, "name").lower()
            db.predicates[name] = Predicate(
                name, tuple(TypedName(f"?{v.name}", v.type) for v in params)
            )
    for element in root.find_all("BEHAVIOR"):
        behavior = _behavior(element, r)
        if behavior.name in db.behaviors:
            raise r.fail(element, f"behavior {behavior.name} is defined twice")
        db.behaviors[behavior.name] = behavior
    _check_symbols(db, r, root)
    return db


def _check_type_chain(types: dict[str, str | None], name: str, r: _Reader, root: Element) -> None:
    seen: set[str] = set()
    current: str | None = name
    while current is not None:
        if current in seen:
            raise r.fail(root, f"type {name} is its own supertype; fix the TYPE parents")
        seen.add(current)
        parent = types.get(current)
        if parent is not None and parent not in types:
            raise r.fail(
                root, f"type {current} has an undeclared parent {parent}; declare it in <TYPES>"
            )
        current = parent


def _check_symbols(db: BehaviorDatabase, r: _Reader, root: Element) -> None:
    """Every type used is declared; every predicate used in a condition is declared (if any are)."""
    for c in db.constants:
        if c.type not in db.types:
            raise r.fail(root, f"constant {c.name} has the undeclared type {c.type}")
    for behavior in db.behaviors.values():
        for v in behavior.signature.variables:
            if v.type not in db.types:
                raise DatabaseError(
                    f"{r.source}: line {behavior.line}: behavior {behavior.name}: variable "
                    f"{v.name[1:]} has the undeclared type {v.type}; declare it in <TYPES>"
                )
        if not db.predicates:
            continue
        for atom in (*behavior.signature.precond, *behavior.signature.effect):
            if atom.predicate != EQUALITY and atom.predicate not in db.predicates:
                raise DatabaseError(
                    f"{r.source}: line {behavior.line}: behavior {behavior.name} uses the "
                    f"undeclared predicate {atom.predicate}; declare it in <PREDICATES>"
                )
            expected = (
                len(db.predicates[atom.predicate].params) if atom.predicate in db.predicates else 2
            )
            if len(atom.args) != expected:
                raise DatabaseError(
                    f"{r.source}: line {behavior.line}: behavior {behavior.name}: {atom} has "
                    f"{len(atom.args)} arguments, {atom.predicate} takes {expected}"
                )


def _behavior(element: Element, r: _Reader) -> Behavior:
    r.only(element, ("DOC", "VARIABLES", "PRECOND", "EFFECT", "BODY", "TRAINING"))
    name = r.attr(element, "name")
    held = element.find("VARIABLES")
    variables = r.typed_list(held) if held is not None else ()
    names = {v.name for v in variables}
    signature = Signature(
        name,
        tuple(TypedName(f"?{v.name}", v.type) for v in variables),
        tuple(r.literal(e, names) for e in element.find_all("PRECOND")),
        tuple(r.literal(e, names) for e in element.find_all("EFFECT")),
        r.number(element, "cost", 1.0, minimum=0.0),
    )
    body_el = element.find("BODY")
    doc_el = element.find("DOC")
    return Behavior(
        signature,
        _graph(body_el, r) if body_el is not None else None,
        _training(element.find("TRAINING"), r),
        doc_el.text if doc_el is not None else "",
        element.line,
    )


def _graph(element: Element, r: _Reader) -> Graph:
    r.only(element, ("INPUT", "OUTPUT", "NODE", "NEXT"))
    nodes: dict[str, Node] = {}
    for n in element.find_all("NODE"):
        node = _node(n, r)
        if node.id in nodes:
            raise r.fail(n, f"node id {node.id} is used twice; give each node its own id")
        nodes[node.id] = node
    start = element.attrib.get("start") or (next(iter(nodes)) if nodes else "")
    if not nodes:
        raise r.fail(element, "<BODY> has no <NODE>; add at least one")
    edges = [
        Edge(r.attr(e, "from"), r.attr(e, "to"), e.attrib.get("when", SUCCESS_EDGE), e.line)
        for e in element.find_all("NEXT")
    ]
    inputs = [
        InterfacePort(
            r.attr(p, "name"),
            r.attr(p, "type"),
            p.attrib.get("doc", ""),
            required=p.attrib.get("required", "true") != "false",
            line=p.line,
        )
        for p in element.find_all("INPUT")
    ]
    outputs = [
        InterfacePort(
            r.attr(p, "name"),
            r.attr(p, "type"),
            p.attrib.get("doc", ""),
            r.attr(p, "from"),
            line=p.line,
        )
        for p in element.find_all("OUTPUT")
    ]
    return Graph(start, nodes, edges, inputs, outputs, element.line)


def _node(element: Element, r: _Reader) -> Node:
    r.only(element, ("WIRE", "VALUE"))
    node_id = r.attr(element, "id")
    if not all(ch.isalnum() or ch in "_-" for ch in node_id):
        raise r.fail(element, f"node id {node_id!r} may hold only letters, digits, _ and -")
    kinds = [k for k in ("primitive", "behavior", "control") if k in element.attrib]
    if len(kinds) != 1:
        raise r.fail(
            element, f"node {node_id} needs exactly one of primitive=, behavior= or control="
        )
    control = element.attrib.get("control")
    if control is not None and control not in CONTROLS:
        raise r.fail(
            element, f"node {node_id}: unknown control {control!r} (known: {', '.join(CONTROLS)})"
        )
    inputs: dict[str, Input] = {}
    for given in element.children:
        port = r.attr(given, "port")
        if port in inputs:
            raise r.fail(given, f"node {node_id}: input {port} is given twice")
        if given.tag == "WIRE":
            inputs[port] = Input(port, source=r.attr(given, "from"), line=given.line)
        else:
            inputs[port] = Input(port, value=given.text, line=given.line)
    return Node(
        node_id,
        primitive=element.attrib.get("primitive"),
        behavior=element.attrib.get("behavior"),
        control=control,
        args=tuple(element.attrib.get("args", "").lower().split()),
        inputs=inputs,
        retries=r.integer(element, "retries", 0),
        line=element.line,
    )


def _training(element: Element | None, r: _Reader) -> dict[str, Training]:
    if element is None:
        return {}
    r.only(element, ("TRAINED",))
    training: dict[str, Training] = {}
    for t in element.children:
        r.only(t, ("VALUE",))
        node = r.attr(t, "node")
        source = r.attr(t, "source")
        if Path(source).is_absolute() or ".." in Path(source).parts:
            raise r.fail(t, f"training source {source!r} must be a path inside the workspace")
        training[node] = Training(
            source,
            r.attr(t, "sha256"),
            {r.attr(v, "key"): v.text for v in t.children},
        )
    return training


def program_from_element(root: Element, source: str) -> Program:
    """A ``Program`` from a parsed ``<PROGRAM>`` element."""
    r = _Reader(source)
    if root.tag != "PROGRAM":
        raise r.fail(
            root, f"the root element is <{root.tag}>, not <PROGRAM>; is this a program file?"
        )
    r.only(root, ("DOC", "STATE", "BODY", "TRAINING"))
    body = root.find("BODY")
    if body is None:
        raise r.fail(root, "<PROGRAM> needs a <BODY>")
    state_el = root.find("STATE")
    doc_el = root.find("DOC")
    from repertoire.programs.strips import PlanningError

    try:
        state = tuple(parse_atoms(state_el.text, what="STATE")) if state_el is not None else ()
    except PlanningError as exc:
        raise r.fail(state_el, str(exc)) from None
    return Program(
        root.attrib.get("name", Path(source).stem),
        _graph(body, r),
        _training(root.find("TRAINING"), r),
        state,
        doc_el.text if doc_el is not None else "",
    )


# -- writing ------------------------------------------------------------------------------
def _typed_text(names: Iterable[TypedName]) -> str:
    return " ".join(f"{n.name.lstrip('?')} - {n.type}" for n in names)


def _literal_element(parent: Element, tag: str, atom: Atom) -> None:
    el = parent.child(tag, text=("" if atom.positive else "!") + atom.predicate)
    if atom.args:
        el.child("VARIABLES", text=" ".join(a.lstrip("?") for a in atom.args))


def graph_element(graph: Graph) -> Element:
    """A body graph as a ``<BODY>`` element."""
    body = Element("BODY", {"start": graph.start})
    for p in graph.inputs:
        body.child(
            "INPUT",
            name=p.name,
            type=p.type,
            doc=p.doc or None,
            required=None if p.required else "false",
        )
    for p in graph.outputs:
        body.child(
            "OUTPUT", name=p.name, type=p.type, doc=p.doc or None, **{"from": p.source or ""}
        )
    for node in graph.nodes.values():
        attrib = {"id": node.id}
        if node.primitive is not None:
            attrib["primitive"] = node.primitive
        if node.behavior is not None:
            attrib["behavior"] = node.behavior
        if node.control is not None:
            attrib["control"] = node.control
        if node.args:
            attrib["args"] = " ".join(node.args)
        if node.retries:
            attrib["retries"] = str(node.retries)
        element = body.child("NODE", **attrib)
        for given in node.inputs.values():
            if given.source is not None:
                element.child("WIRE", port=given.port, **{"from": given.source})
            else:
                element.child("VALUE", text=given.value or "", port=given.port)
    for edge in graph.edges:
        extra = {} if edge.when == SUCCESS_EDGE else {"when": edge.when}
        body.child("NEXT", **{"from": edge.source, "to": edge.target}, **extra)
    return body


def _training_element(parent: Element, training: dict[str, Training]) -> None:
    if not training:
        return
    block = parent.child("TRAINING")
    for node in sorted(training):
        t = training[node]
        el = block.child("TRAINED", node=node, source=t.source, sha256=t.sha256)
        for key in sorted(t.values):
            el.child("VALUE", text=t.values[key], key=key)


def database_element(db: BehaviorDatabase) -> Element:
    """A database as a ``<BEHAVIORS>`` element."""
    root = Element("BEHAVIORS", {"name": db.name, "version": FORMAT_VERSION})
    declared = {k: v for k, v in db.types.items() if k != ROOT_TYPE}
    if declared:
        types = root.child("TYPES")
        for name in _types_in_order(db.types):
            types.child("TYPE", name=name, parent=db.types[name] or ROOT_TYPE)
    if db.constants:
        block = root.child("CONSTANTS")
        for c in db.constants:
            block.child("CONSTANT", name=c.name, type=c.type)
    if db.predicates:
        block = root.child("PREDICATES")
        for p in db.predicates.values():
            el = block.child("PREDICATE", name=p.name)
            if p.params:
                el.child("VARIABLES", text=_typed_text(p.params))
    for behavior in db.behaviors.values():
        sig = behavior.signature
        el = root.child("BEHAVIOR", name=sig.name, cost=repr(float(sig.cost)))
        if behavior.doc:
            el.child("DOC", text=behavior.doc)
        if sig.variables:
            el.child("VARIABLES", text=_typed_text(sig.variables))
        for atom in sig.precond:
            _literal_element(el, "PRECOND", atom)
        for atom in sig.effect:
            _literal_element(el, "EFFECT", atom)
        if behavior.body is not None:
            el.children.append(graph_element(behavior.body))
        _training_element(el, behavior.training)
    return root


def _types_in_order(types: dict[str, str | None]) -> list[str]:
    """Declared types, each after its parent (so a reader meets parents first)."""
    done: list[str] = []

    def place(name: str) -> None:
        parent = types.get(name)
        if parent is not None and parent != ROOT_TYPE and parent not in done:
            place(parent)
        if name not in done:
            done.append(name)

    for name in types:
        if name != ROOT_TYPE:
            place(name)
    return done


def program_element(program: Program) -> Element:
    """A program as a ``<PROGRAM>`` element."""
    root = Element("PROGRAM", {"name": program.name, "version": FORMAT_VERSION})
    if program.doc:
        root.child("DOC", text=program.doc)
    if program.state:
        root.child("STATE", text=format_atoms(program.state))
    root.children.append(graph_element(program.body))
    _training_element(root, program.training)
    return root
