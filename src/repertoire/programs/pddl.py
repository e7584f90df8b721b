"""PDDL text to and from the STRIPS model of ``strips.py``, through unified-planning.

    >>> domain = read_domain("blocksworld/domain.pddl")          # a strips.Domain
    >>> problem = read_problem("blocksworld/problem-1.pddl", "blocksworld/domain.pddl")
    >>> text = domain_pddl(domain)                               # PDDL again, read back equal

unified-planning's ``PDDLReader`` parses the text; this module maps its model to ours
(``Domain``, ``Signature``, ``Atom``) and refuses what our model cannot hold. Names come out
lower-case (PDDL is case-insensitive). Variables keep PDDL's ``?``.

What is kept: types (``type -> parent``, the root is ``object``), constants, predicates, and per
action its typed variables, its precondition literals (negative ones and equality ``=``
included), its effect literals (``(not ...)`` deletes) and its constant cost. Costs follow
PDDL's ``:action-costs``: an action costs the sum of its ``(increase (total-cost) N)`` effects,
and in a domain that declares ``(total-cost)`` an action without one costs 0 (Sokoban's
``move``); in a domain without ``(total-cost)`` every action costs 1.

What is refused, with a one-line ``PlanningError`` naming the file: syntax errors, numeric
fluents other than ``(total-cost)``, durative actions, processes and events, conditional and
universal effects, disjunctive (``or``, ``imply``, a negated ``and``) or quantified
preconditions and goals, timed initial literals and trajectory constraints.

``(either A B)`` types, which unified-planning's reader refuses, are compiled away before
reading:

- in a predicate's (or function's) parameters, ``(either A B)`` becomes the least common
  supertype of A and B. This is exact: atoms in the initial state and in effects are built from
  typed objects and action variables, so the predicate's declared type only ever widens a check;
- an action variable of type ``(either A B)`` is exact only as one copy of the action per
  member type, so the action is split: ``lift`` with ``?x - (either crate pallet)`` becomes
  ``lift-crate`` and ``lift-pallet`` (with several such variables, one copy per combination,
  the member type names joined by ``-`` in parameter order). Plans then name the copies;
- ``either`` in ``:types``, ``:constants`` or ``:objects`` (multiple inheritance) is refused.

``domain_pddl`` and ``problem_pddl`` write our model back as PDDL text, directly rather than
through ``PDDLWriter``, which renames variables (see ``domain_pddl``);
``read_domain(domain_pddl(d))`` gives back ``d``'s signatures, types, predicates and constants.
Behaviors with non-unit costs are written with ``:action-costs``. (Fast Downward still gets its
input from ``PDDLWriter``, inside up-fast-downward, which maps its renamings back.)
"""

from __future__ import annotations

import functools
import itertools
import logging
import re
from collections.abc import Iterable
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

from repertoire.programs.strips import (
    EQUALITY,
    ROOT_TYPE,
    Atom,
    Domain,
    PlanningError,
    Predicate,
    Problem,
    Signature,
    TypedName,
)

if TYPE_CHECKING:
    import unified_planning.model as upm

log = logging.getLogger(__name__)

TOTAL_COST = "total-cost"

_TOKEN = re.compile(r"\(|\)|[^\s()]+")
_COMMENT = re.compile(r";[^\n]*")

# An s-expression: a token or a list of s-expressions.
SExpr = Any


# ----------------------------------------------------------------------------- reading


def read_domain(path: str | Path) -> Domain:
    """The domain in a PDDL file; ``PlanningError`` names the file and what is wrong with it."""
    return _load_domain(Path(path))[0]


def read_problem(problem_path: str | Path, domain_path: str | Path) -> Problem:
    """The problem in a PDDL file over the domain in another (a problem needs its domain)."""
    problem_path = Path(problem_path)
    domain, domain_text = _load_domain(Path(domain_path))
    problem_text = _read_text(problem_path)
    if re.search(r"\(\s*either\b", _COMMENT.sub("", problem_text), re.IGNORECASE):
        raise PlanningError(f"{problem_path}: (either ...) types of objects are not supported")
    upp = _parse(problem_path, domain_text, problem_text)
    return _problem_from_up(upp, domain, problem_path)


def _load_domain(path: Path) -> tuple[Domain, str]:
    """The domain in a file (a fresh copy) and its text with ``either`` compiled away."""
    text = _compile_either(_read_text(path), path)
    domain = _domain_from_text(text, path)
    fresh = replace(
        domain,
        types=dict(domain.types),
        predicates=dict(domain.predicates),
        actions=list(domain.actions),
    )
    return fresh, text


@functools.lru_cache(maxsize=32)
def _domain_from_text(text: str, path: Path) -> Domain:
    """Parsing is the slow part (pyparsing: 0.3 s for Barman), and each problem needs its domain."""
    return _domain_from_up(_parse(path, text), path)


def _read_text(path: Path) -> str:
    """The file's text, or a ``PlanningError`` naming the path when it cannot be read."""
    try:
        return path.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise PlanningError(f"{path}: no such PDDL file") from None
    except (OSError, UnicodeDecodeError) as err:
        raise PlanningError(f"{path}: cannot read the PDDL file ({_one_line(err)})") from None


def _one_line(err: BaseException | str) -> str:
    """An error message folded onto one line."""
    return " ".join(str(err).split()) or type(err).__name__


def _parse(path: Path, domain_text: str, problem_text: str | None = None) -> upm.Problem:
    """unified-planning's reading of the text; its errors become one-line ``PlanningError``s."""
    from pyparsing import ParseBaseException
    from unified_planning.exceptions import UPException
    from unified_planning.io import PDDLReader

    try:
        return PDDLReader().parse_problem_string(domain_text, problem_text)
    except ParseBaseException as err:
        raise PlanningError(f"{path}: PDDL syntax error: {_one_line(err)}") from err
    except (SyntaxError, UPException) as err:
        raise PlanningError(f"{path}: {_one_line(err)}") from err
    except (KeyError, ValueError, IndexError, TypeError, AssertionError, AttributeError) as err:
        # the reader's own checks miss some malformed input and fail inside
        raise PlanningError(f"{path}: cannot read the PDDL ({_one_line(err)})") from err


# ----------------------------------------------------------------- unified-planning -> ours


def _domain_from_up(upp: upm.Problem, path: Path) -> Domain:
    """Our domain from a problem read by unified-planning (refusing what STRIPS cannot hold)."""
    _refuse_beyond_strips(upp, path)
    types: dict[str, str | None] = {ROOT_TYPE: None}
    for t in upp.user_types:
        if t.name != ROOT_TYPE:
            father = t.father
            types[t.name] = father.name if father is not None else ROOT_TYPE
    predicates: dict[str, Predicate] = {}
    has_costs = False
    for fluent in upp.fluents:
        if fluent.type.is_bool_type():
            params = tuple(TypedName(f"?{p.name}", _type_name(p.type)) for p in fluent.signature)
            predicates[fluent.name] = Predicate(fluent.name, params)
        elif fluent.name == TOTAL_COST and not fluent.signature:
            has_costs = True
        else:
            raise PlanningError(
                f"{path}: numeric fluent ({fluent.name}) is not supported; "
                "only (total-cost) for action costs"
            )
    constants = tuple(TypedName(o.name, _type_name(o.type)) for o in upp.all_objects)
    actions = [_signature_from_up(a, has_costs, path) for a in upp.actions]
    return Domain(upp.name or path.stem, types, constants, predicates, actions)


def _refuse_beyond_strips(upp: upm.Problem, path: Path) -> None:
    """Raise for the parts of a unified-planning problem that are not (typed) STRIPS."""
    from unified_planning.model import InstantaneousAction

    for action in upp.actions:
        if not isinstance(action, InstantaneousAction):
            raise PlanningError(
                f"{path}: {action.name} is a durative action; only instantaneous ones are supported"
            )
    if getattr(upp, "processes", None) or getattr(upp, "events", None):
        raise PlanningError(f"{path}: processes and events (PDDL+) are not supported")
    if upp.timed_effects:
        raise PlanningError(f"{path}: timed initial literals are not supported")
    if upp.trajectory_constraints:
        raise PlanningError(f"{path}: trajectory constraints are not supported")


def _type_name(up_type: Any) -> str:
    """A unified-planning user type's name (``object`` for the root)."""
    return str(up_type.name) if up_type.is_user_type() else ROOT_TYPE


def _signature_from_up(action: Any, has_costs: bool, path: Path) -> Signature:
    """One action's variables, precondition, effect and cost."""
    where = f"{path}: action {action.name}"
    variables = tuple(TypedName(f"?{p.name}", _type_name(p.type)) for p in action.parameters)
    precond: list[Atom] = []
    for node in action.preconditions:
        precond.extend(_literals(node, f"{where}: precondition"))
    effect: list[Atom] = []
    cost = 0.0
    for eff in action.effects:
        if eff.is_conditional():
            raise PlanningError(f"{where}: conditional effects (when ...) are not supported")
        if eff.is_forall():
            raise PlanningError(f"{where}: universal effects (forall ...) are not supported")
        if eff.fluent.is_fluent_exp() and eff.fluent.fluent().name == TOTAL_COST:
            if not (eff.is_increase() and eff.value.is_constant()):
                raise PlanningError(
                    f"{where}: only a constant (increase (total-cost) N) is supported as a cost"
                )
            cost += float(eff.value.constant_value())
            continue
        if not (eff.is_assignment() and eff.value.is_bool_constant()):
            raise PlanningError(f"{where}: numeric effect on {eff.fluent} is not supported")
        atom = _atom(eff.fluent, f"{where}: effect")
        effect.append(atom if eff.value.bool_constant_value() else atom.negate())
    return Signature(
        action.name, variables, tuple(precond), tuple(effect), cost if has_costs else 1.0
    )


def _literals(node: Any, where: str) -> list[Atom]:
    """A condition as a conjunction of literals, or a ``PlanningError`` saying why it is not."""
    if node.is_and():
        return [lit for arg in node.args for lit in _literals(arg, where)]
    if node.is_true():
        return []
    if node.is_not():
        inner = node.arg(0)
        if inner.is_and() or inner.is_or():
            raise PlanningError(
                f"{where}: disjunctive conditions ((not (and ...))) are not supported"
            )
        return [lit.negate() for lit in _literals(inner, where)]
    if node.is_or() or node.is_implies():
        raise PlanningError(f"{where}: disjunctive conditions (or / imply) are not supported")
    if node.is_exists() or node.is_forall():
        raise PlanningError(f"{where}: quantified conditions (exists / forall) are not supported")
    return [_atom(node, where)]


def _atom(node: Any, where: str) -> Atom:
    """A fluent expression or an equality as a positive atom."""
    if node.is_fluent_exp():
        return Atom(node.fluent().name, tuple(_term(a, where) for a in node.args))
    if node.is_equals():
        return Atom(EQUALITY, tuple(_term(a, where) for a in node.args))
    raise PlanningError(f"{where}: {node} is not a STRIPS literal")


def _term(node: Any, where: str) -> str:
    """A parameter (``?x``) or an object name."""
    if node.is_parameter_exp():
        return f"?{node.parameter().name}"
    if node.is_object_exp():
        return str(node.object().name)
    raise PlanningError(f"{where}: argument {node} is neither a variable nor an object")


def _problem_from_up(upp: upm.Problem, domain: Domain, path: Path) -> Problem:
    """Our problem (objects, initial facts, goal) from a problem read by unified-planning."""
    _refuse_beyond_strips(upp, path)
    constants = {c.name for c in domain.constants}
    objects = tuple(
        TypedName(o.name, _type_name(o.type)) for o in upp.all_objects if o.name not in constants
    )
    init = frozenset(
        _atom(fluent, f"{path}: init")
        for fluent, value in upp.explicit_initial_values.items()
        if fluent.type.is_bool_type() and value.is_true()
    )
    goal: list[Atom] = []
    for node in upp.goals:
        goal.extend(_literals(node, f"{path}: goal"))
    return Problem(upp.name or path.stem, domain, objects, init, tuple(goal))


# ------------------------------------------------------------------------ (either ...)


def _compile_either(text: str, path: Path) -> str:
    """The domain text with ``(either ...)`` types compiled away (see the module docstring).

    Text without ``either`` is returned unchanged, so unified-planning's error positions stay
    those of the file.
    """
    stripped = _COMMENT.sub("", text).lower()
    tokens = _TOKEN.findall(stripped)
    if not any(a == "(" and b == "either" for a, b in itertools.pairwise(tokens)):
        return text
    tree = _sexpr(tokens, path)
    if len(tree) != 1 or not isinstance(tree[0], list) or tree[0][:1] != ["define"]:
        raise PlanningError(f"{path}: expected one (define (domain ...) ...) form")
    define = tree[0]
    parents = _declared_types(define, path)
    sections: list[SExpr] = []
    for section in define[1:]:
        head = section[0] if isinstance(section, list) and section else None
        if head in (":predicates", ":functions"):
            section = [head] + [_retype_predicate(p, parents, path) for p in section[1:]]
        elif head == ":action":
            sections.extend(_split_action(section, parents, path))
            continue
        elif head in (":types", ":constants") and _has_either(section):
            raise PlanningError(f"{path}: (either ...) in {head} is not supported")
        sections.append(section)
    log.debug("%s: compiled (either ...) types away", path)
    return "(define " + "\n".join(_unparse(s) for s in sections) + ")\n"


def _sexpr(tokens: list[str], path: Path) -> list[SExpr]:
    """Nested lists from PDDL tokens."""
    stack: list[list[SExpr]] = [[]]
    for tok in tokens:
        if tok == "(":
            stack.append([])
        elif tok == ")":
            if len(stack) == 1:
                raise PlanningError(f"{path}: unbalanced parentheses: a ')' closes nothing")
            done = stack.pop()
            stack[-1].append(done)
        else:
            stack[-1].append(tok)
    if len(stack) != 1:
        raise PlanningError(f"{path}: unbalanced parentheses: {len(stack) - 1} '(' never closed")
    return stack[0]


def _unparse(expr: SExpr) -> str:
    """PDDL text of an s-expression."""
    if isinstance(expr, list):
        return "(" + " ".join(_unparse(e) for e in expr) + ")"
    return str(expr)


def _has_either(expr: SExpr) -> bool:
    """Whether an s-expression contains an ``(either ...)`` form."""
    if not isinstance(expr, list):
        return False
    return expr[:1] == ["either"] or any(_has_either(e) for e in expr)


def _typed_list(items: list[SExpr]) -> list[tuple[str, SExpr]]:
    """``a b - t c`` as ``[(a, t), (b, t), (c, object)]``; a type may be an either-list."""
    pairs: list[tuple[str, SExpr]] = []
    pending: list[str] = []
    i = 0
    while i < len(items):
        if items[i] == "-" and i + 1 < len(items):
            pairs.extend((name, items[i + 1]) for name in pending)
            pending = []
            i += 2
        else:
            pending.append(items[i])
            i += 1
    pairs.extend((name, ROOT_TYPE) for name in pending)
    return pairs


def _declared_types(define: list[SExpr], path: Path) -> dict[str, str]:
    """``type -> parent`` from the ``:types`` section."""
    parents: dict[str, str] = {}
    for section in define[1:]:
        if isinstance(section, list) and section[:1] == [":types"]:
            for name, parent in _typed_list(section[1:]):
                if not isinstance(name, str) or not isinstance(parent, str):
                    raise PlanningError(f"{path}: (either ...) in :types is not supported")
                parents[name] = parent
    return parents


def _common_supertype(members: list[SExpr], parents: dict[str, str], path: Path) -> str:
    """The most specific type that all ``members`` of an either-type are subtypes of."""
    chains = []
    for member in members:
        if not isinstance(member, str) or (member not in parents and member != ROOT_TYPE):
            raise PlanningError(f"{path}: (either ...) names an undeclared type {_unparse(member)}")
        chain, current = [], member
        while current not in chain:
            chain.append(current)
            current = parents.get(current, ROOT_TYPE)
        chains.append(chain)
    common = set(chains[0]).intersection(*chains[1:])
    return next(t for t in chains[0] if t in common)


def _retype(items: list[SExpr], parents: dict[str, str], path: Path) -> list[SExpr]:
    """A typed parameter list with each either-type replaced by its common supertype."""
    out: list[SExpr] = []
    for name, typ in _typed_list(items):
        if isinstance(typ, list):
            typ = _common_supertype(typ[1:], parents, path)
        out.extend([name, "-", typ])
    return out


def _retype_predicate(pred: SExpr, parents: dict[str, str], path: Path) -> SExpr:
    """A predicate declaration ``(name ?x - (either a b))`` with the either-type widened."""
    if not isinstance(pred, list) or not pred:
        return pred
    return [pred[0], *_retype(pred[1:], parents, path)]


def _split_action(action: list[SExpr], parents: dict[str, str], path: Path) -> list[SExpr]:
    """One copy of an action per combination of its either-typed variables' member types."""
    try:
        at = action.index(":parameters") + 1
        params = _typed_list(action[at])
    except (ValueError, IndexError, TypeError):
        return [action]
    choices = [typ[1:] if isinstance(typ, list) else [typ] for _, typ in params]
    if all(not isinstance(typ, list) for _, typ in params):
        return [action]
    copies = []
    for combo in itertools.product(*choices):
        for member in combo:
            if not isinstance(member, str):
                raise PlanningError(f"{path}: action {action[1]}: a malformed (either ...) type")
        split = [c for c, (_, typ) in zip(combo, params) if isinstance(typ, list)]
        copy = list(action)
        copy[1] = "-".join([str(action[1]), *split])
        copy[at] = [x for (name, _), t in zip(params, combo) for x in (name, "-", t)]
        copies.append(copy)
    return copies


# ----------------------------------------------------------------------------- writing


def domain_pddl(domain: Domain) -> str:
    """The domain as PDDL text (``:action-costs`` when some behavior does not cost 1).

    Written from our model directly rather than by ``PDDLWriter``: the writer renames variables
    that share a name but not a type across actions (``?c`` becomes ``?c_0``) and the root type,
    so its text would not read back to the same signatures. Predicates that the actions use
    but the domain does not declare are declared with ``object`` arguments.
    """
    costs = _has_costs(domain)
    literals = [a for sig in domain.actions for a in (*sig.precond, *sig.effect)]
    preds = used_predicates(domain, literals)
    lines = [f"(define (domain {_name(domain.name, 'domain')})", f"  {_requirements(domain)}"]
    subtypes: dict[str, list[str]] = {}
    for name, parent in domain.types.items():
        if name != ROOT_TYPE:
            subtypes.setdefault(parent or ROOT_TYPE, []).append(_name(name, "type"))
    if subtypes:
        groups = " ".join(
            f"{' '.join(names)} - {_name(p, 'type')}" for p, names in subtypes.items()
        )
        lines.append(f"  (:types {groups})")
    if domain.constants:
        lines.append(f"  (:constants {_typed(domain.constants, 'constant')})")
    if preds:
        lines.append("  (:predicates")
        for pred in preds.values():
            params = _typed(pred.params, "variable")
            lines.append(f"    ({_name(pred.name, 'predicate')}{' ' if params else ''}{params})")
        lines.append("  )")
    if costs:
        lines.append("  (:functions (total-cost) - number)")
    for sig in domain.actions:
        lines.extend(_action_pddl(sig, costs))
    lines.append(")")
    return "\n".join(lines) + "\n"


def problem_pddl(problem: Problem) -> str:
    """The problem as PDDL text, for the domain ``domain_pddl`` writes."""
    costs = _has_costs(problem.domain)
    name = _name(problem.name, "problem")
    lines = [f"(define (problem {name})", f"  (:domain {_name(problem.domain.name, 'domain')})"]
    if problem.objects:
        lines.append(f"  (:objects {_typed(problem.objects, 'object')})")
    facts = sorted(a for a in problem.init if a.positive and a.predicate != EQUALITY)
    lines.append("  (:init")
    lines.extend(f"    {_literal(a)}" for a in facts)
    if costs:
        lines.append("    (= (total-cost) 0)")
    lines.append("  )")
    lines.append(f"  (:goal (and {' '.join(_literal(a) for a in problem.goal)}))")
    if costs:
        lines.append("  (:metric minimize (total-cost))")
    lines.append(")")
    return "\n".join(lines) + "\n"


def used_predicates(domain: Domain, literals: Iterable[Atom]) -> dict[str, Predicate]:
    """The declared predicates plus, with ``object`` arguments, undeclared ones ``literals`` use.

    A literal whose arity differs from its predicate's raises ``PlanningError``.
    """
    preds = dict(domain.predicates)
    for atom in literals:
        if atom.predicate == EQUALITY:
            continue
        pred = preds.get(atom.predicate)
        if pred is None:
            params = tuple(TypedName(f"?x{i}") for i in range(len(atom.args)))
            preds[atom.predicate] = Predicate(atom.predicate, params)
            log.debug("predicate %s is not declared; its arguments are objects", atom.predicate)
        elif len(pred.params) != len(atom.args):
            raise PlanningError(
                f"{atom} has {len(atom.args)} arguments; {pred.name} takes {len(pred.params)}"
            )
    return preds


def _has_costs(domain: Domain) -> bool:
    """Whether some action costs other than 1 (then costs are written as ``:action-costs``)."""
    return any(sig.cost != 1 for sig in domain.actions)


def _requirements(domain: Domain) -> str:
    """The ``(:requirements ...)`` the domain needs."""
    precond = [lit for sig in domain.actions for lit in sig.precond]
    reqs = [":strips", ":typing"]
    if any(not lit.positive and lit.predicate != EQUALITY for lit in precond):
        reqs.append(":negative-preconditions")
    if any(lit.predicate == EQUALITY for lit in precond):
        reqs.append(":equality")
    if _has_costs(domain):
        reqs.append(":action-costs")
    return f"(:requirements {' '.join(reqs)})"


def _action_pddl(sig: Signature, costs: bool) -> list[str]:
    """The ``(:action ...)`` block of one signature."""
    effect = [_literal(a) for a in sig.effect]
    if costs and sig.cost < 0:
        raise PlanningError(f"behavior {sig.name} has cost {sig.cost}; costs must be >= 0")
    if costs and sig.cost != 0:
        effect.append(f"(increase (total-cost) {_number(sig.cost)})")
    return [
        f"  (:action {_name(sig.name, 'behavior')}",
        f"    :parameters ({_typed(sig.variables, 'variable')})",
        f"    :precondition (and {' '.join(_literal(a) for a in sig.precond)})",
        f"    :effect (and {' '.join(effect)}))",
    ]


def _typed(names: Iterable[TypedName], what: str) -> str:
    """``?x - block ?y - block`` (or objects), one ``- type`` per name, as PDDL allows."""
    return " ".join(f"{_name(n.name, what)} - {_name(n.type, 'type')}" for n in names)


def _literal(atom: Atom) -> str:
    """``(on a b)`` or ``(not (= ?x ?y))``, with names checked."""
    args = " ".join(_name(a, "argument") for a in atom.args)
    pred = atom.predicate if atom.predicate == EQUALITY else _name(atom.predicate, "predicate")
    core = f"({pred}{' ' if args else ''}{args})"
    return core if atom.positive else f"(not {core})"


_PDDL_NAME = re.compile(r"\??[a-z][a-z0-9_-]*")


def _name(name: str, what: str) -> str:
    """A name as PDDL writes it, or a ``PlanningError`` when PDDL cannot spell it."""
    low = name.lower()
    if not _PDDL_NAME.fullmatch(low):
        raise PlanningError(
            f"{what} {name!r} cannot be written in PDDL; use a letter, then letters, digits, - or _"
        )
    return low


def _number(value: float) -> str:
    """A cost as PDDL text: ``3`` or ``2.5``."""
    return str(int(value)) if float(value).is_integer() else repr(float(value))
