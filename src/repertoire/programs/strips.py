"""The symbolic side of behaviors: STRIPS types, predicates, atoms, action signatures, problems.

The behavior database stores, for each behavior, what the paper's planner needs (its
VARIABLES, PRECOND and EFFECT, and a preference cost); a PDDL domain holds the same things.
This module is that common model, with no XML and no PDDL text in it::

    Domain(types, constants, predicates, actions: [Signature])   what can be done
    Problem(domain, objects, init, goal)                          where we are, what we want
    Signature(name, variables, precond, effect, cost)             one behavior or PDDL action
    Atom(predicate, args, positive)                               (on a b), (not (clear c))

Equality is the predicate ``"="`` (``(not (= ?x ?y))``), as in PDDL. Costs are constant per
behavior (``:action-costs`` with ``(increase (total-cost) N)``); skill refinement changes them.

Facts are written as PDDL literals, ``"(at robot office) (not (door-open))"``, or as a
comma-separated list, ``"at robot office, not door-open"``; ``parse_atoms`` reads both.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, replace

from repertoire.errors import RepertoireError

ROOT_TYPE = "object"
EQUALITY = "="


class PlanningError(RepertoireError):
    """A planning domain, problem, state or goal is malformed, or a goal cannot be reached."""


@dataclass(frozen=True, order=True)
class Atom:
    """A literal: ``predicate(args)`` or its negation; args are variables (``?x``) or objects."""

    predicate: str
    args: tuple[str, ...] = ()
    positive: bool = True

    def negate(self) -> Atom:
        """The same atom with the opposite sign."""
        return replace(self, positive=not self.positive)

    @property
    def positive_atom(self) -> Atom:
        """The atom without its sign."""
        return replace(self, positive=True)

    def ground(self, binding: Mapping[str, str]) -> Atom:
        """Substitute variables by objects (unbound names are kept)."""
        return replace(self, args=tuple(binding.get(a, a) for a in self.args))

    def __str__(self) -> str:
        core = f"({' '.join((self.predicate, *self.args))})"
        return core if self.positive else f"(not {core})"


@dataclass(frozen=True)
class TypedName:
    """A variable or object with its type: ``?x - block``."""

    name: str
    type: str = ROOT_TYPE

    def __str__(self) -> str:
        return f"{self.name} - {self.type}"


@dataclass(frozen=True)
class Predicate:
    """A predicate's name and typed parameters."""

    name: str
    params: tuple[TypedName, ...] = ()


@dataclass(frozen=True)
class Signature:
    """What a behavior (or a PDDL action) needs and does: the planner's view of it."""

    name: str
    variables: tuple[TypedName, ...] = ()
    precond: tuple[Atom, ...] = ()
    effect: tuple[Atom, ...] = ()
    cost: float = 1.0

    def grounded(self, args: Iterable[str]) -> tuple[tuple[Atom, ...], tuple[Atom, ...]]:
        """Preconditions and effects with the variables bound to ``args`` in order."""
        values = tuple(args)
        if len(values) != len(self.variables):
            raise PlanningError(
                f"behavior {self.name} takes {len(self.variables)} arguments "
                f"({' '.join(v.name for v in self.variables) or 'none'}), got {len(values)}; "
                "give one object per variable"
            )
        binding = {v.name: a for v, a in zip(self.variables, values)}
        return (
            tuple(a.ground(binding) for a in self.precond),
            tuple(a.ground(binding) for a in self.effect),
        )


@dataclass
class Domain:
    """Types (name -> parent), constants, predicates and action signatures."""

    name: str
    types: dict[str, str | None] = field(default_factory=lambda: {ROOT_TYPE: None})
    constants: tuple[TypedName, ...] = ()
    predicates: dict[str, Predicate] = field(default_factory=dict)
    actions: list[Signature] = field(default_factory=list)

    def action(self, name: str) -> Signature:
        """The signature called ``name`` (case-insensitive, as PDDL names are)."""
        for sig in self.actions:
            if sig.name.lower() == name.lower():
                return sig
        raise PlanningError(f"no behavior or action called {name!r} in domain {self.name}")

    def ancestors(self, type_name: str) -> list[str]:
        """``type_name`` and its supertypes up to ``object``."""
        chain, seen = [], set()
        current: str | None = type_name
        while current is not None and current not in seen:
            chain.append(current)
            seen.add(current)
            current = self.types.get(current, ROOT_TYPE if current != ROOT_TYPE else None)
        return chain


@dataclass
class Problem:
    """A state to start from and a goal to reach, over a domain's objects."""

    name: str
    domain: Domain
    objects: tuple[TypedName, ...] = ()
    init: frozenset[Atom] = frozenset()
    goal: tuple[Atom, ...] = ()


def apply(state: frozenset[Atom], effect: Iterable[Atom]) -> frozenset[Atom]:
    """The state after an effect: delete the negative atoms, then add the positive ones."""
    effect = tuple(effect)
    deleted = {a.positive_atom for a in effect if not a.positive}
    added = {a for a in effect if a.positive}
    return frozenset((state - deleted) | added)


def holds(state: frozenset[Atom], literals: Iterable[Atom]) -> list[Atom]:
    """The literals that do *not* hold in ``state`` (closed world; ``=`` compares names)."""
    missing = []
    for lit in literals:
        if lit.predicate == EQUALITY:
            true = len(set(lit.args)) == 1
        else:
            true = lit.positive_atom in state
        if true != lit.positive:
            missing.append(lit)
    return missing


_NAME = r"[^\s()]+"
_LITERAL = re.compile(r"\(\s*not\s*\(([^()]*)\)\s*\)|\(([^()]*)\)")


def parse_atoms(text: str, *, what: str = "facts") -> list[Atom]:
    """Read facts such as ``"(on a b) (not (clear c))"`` or ``"on a b, not clear c"``."""
    text = text.strip()
    if not text:
        return []
    atoms: list[Atom] = []
    if text.startswith("("):
        body = re.sub(r"^\(\s*and\b", "(", text)  # accept a PDDL (and ...) wrapper
        if body != text:
            body = body[1:].rstrip()
            if not body.endswith(")"):
                raise PlanningError(f"{what}: unbalanced parentheses in {text[:60]!r}")
            body = body[:-1]
        rest = _LITERAL.sub(" ", body).strip()
        if rest:
            raise PlanningError(
                f"{what}: cannot read {rest[:40]!r}; write facts as (predicate arg ...) "
                "or (not (predicate arg ...))"
            )
        for match in _LITERAL.finditer(body):
            negated, plain = match.group(1), match.group(2)
            words = (negated if negated is not None else plain).split()
            if not words:
                raise PlanningError(f"{what}: an empty fact () in {text[:60]!r}")
            atoms.append(
                Atom(words[0].lower(), tuple(w.lower() for w in words[1:]), negated is None)
            )
        return atoms
    for part in text.split(","):
        words = part.split()
        if not words:
            raise PlanningError(f"{what}: an empty fact in {text[:60]!r}; separate facts by commas")
        positive = words[0].lower() != "not"
        if not positive:
            words = words[1:]
        if not words or not all(re.fullmatch(_NAME, w) for w in words):
            raise PlanningError(f"{what}: cannot read {part.strip()!r}")
        atoms.append(Atom(words[0].lower(), tuple(w.lower() for w in words[1:]), positive))
    return atoms


def format_atoms(atoms: Iterable[Atom]) -> str:
    """Facts in the PDDL form ``parse_atoms`` reads, sorted so the text is stable."""
    return " ".join(str(a) for a in sorted(atoms))
