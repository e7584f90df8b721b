"""Chain behaviors into a plan: the STRIPS model handed to unified-planning's planners.

    >>> problem = problem_from_facts(domain, parse_atoms("(at office) (in milk kitchen)"),
    ...                              parse_atoms("(holding milk)"))    # objects' types inferred
    >>> solve(problem).to_json()                                       # Fast Downward
    {"plan": [["go-to-kitchen", "office"], ["take", "milk", "kitchen"]], "valid": true,
     "planner": "fast-downward", "cost": 2.0, "seconds": 0.21}

``to_up`` builds a ``unified_planning.model.Problem``: the user types with their parents (a type
``object`` of its own only when something is declared ``- object``, as unified-planning's reader
does), one boolean fluent per predicate (default false), the objects with the domain's
constants, one instantaneous action per ``Signature`` and, when some behavior does not cost 1,
``MinimizeActionCosts`` with each behavior's preference cost (all costs 1 give
``MinimizeSequentialPlanLength``, the same optimum, which pyperplan also accepts). Fast Downward
takes integer costs only, so ``solve`` scales fractional costs by a power of ten (1.25 and 1.2
become 125 and 120); the reported cost is always the sum of our own costs.

Planners (``solve(planner=...)``; ``PlanResult.planner`` is the name that ran, ``"none"`` for
the empty plan of a goal that already holds):

- ``"fast-downward"``: Fast Downward (the up-fast-downward wheel ships its binary), satisficing
  with :data:`FD_SATISFICING`, which is LAMA 2011 without its unit-cost first pass, each pass
  run once: ``lazy_greedy`` with the FF and landmark-sum heuristics on ``plusone`` costs, then
  ``lazy_wastar`` with weights 5, 3, 2 and 1, each bounded by the best plan so far and given
  at most 0.25 s. FD's default ``lama-first`` plans as if every action cost 1, so it would
  ignore skill refinement's penalties; the weighted A* passes rank states by the real path cost
  g plus w times the cost-aware heuristic, so of two equally long alternatives the cheaper one
  wins. The w=1 pass is A* with an inadmissible heuristic: cheap plans, no proof of optimality.
  On the shared IPC problems this takes 0.2-1.5 s. ``timeout`` stops FD; the best plan found
  by then is kept. Each FD run translates into its own ``--sas-file`` in a private folder:
  FD's default ``output.sas`` in the working directory made concurrent runs (two planning
  commands, two test workers) read each other's tasks and report wrong plans or none.
- ``"fast-downward-opt"``: Fast Downward's A* with LM-cut: optimal for the costs, and only
  quick on small problems.
- ``"pyperplan"``: pyperplan's weighted A* with h_FF in this process. It accepts no negative
  preconditions, no equality and no action costs (asking for it then raises
  ``PlanningError``); it ignores ``timeout``.
- ``"auto"``: Fast Downward when its binary is installed and ``supports(problem.kind)``, else
  pyperplan when it supports the problem's kind, else ``PlanningError``.

Every plan is checked by unified-planning's ``SequentialPlanValidator`` (``valid``). When no
plan is found, a relaxed reachability analysis (delete relaxation, grounding by joins over the
reached facts) says why in one line: the goal facts that no chain of behaviors can bring about
from this state, or, when each of them could be, that the search space was exhausted.
"""

from __future__ import annotations

import functools
import importlib.resources
import logging
import math
import time
from collections import OrderedDict, defaultdict
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import TYPE_CHECKING, Any

from repertoire.programs.pddl import used_predicates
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
    format_atoms,
    holds,
)

if TYPE_CHECKING:
    import unified_planning.model as upm

log = logging.getLogger(__name__)

PLANNERS = ("auto", "fast-downward", "fast-downward-opt", "pyperplan")

#: Fast Downward's satisficing search: LAMA 2011's cost-aware iterations, each run once, the
#: improving ones (bounded by the best plan so far) for at most 0.25 s each.
FD_SATISFICING = (
    "let(hlm,eval_modify_costs(landmark_sum(lm_reasonable_orders_hps(lm_rhw()),pref=true),"
    "cost_type=plusone),"
    "let(hff,eval_modify_costs(ff(),cost_type=plusone),"
    "iterated([lazy_greedy([hff,hlm],preferred=[hff,hlm],reopen_closed=false),"
    + ",".join(
        f"lazy_wastar([hff,hlm],preferred=[hff,hlm],w={w},max_time=0.25)" for w in (5, 3, 2, 1)
    )
    + "],repeat_last=false)))"
)
#: seconds beyond the timeout after which a Fast Downward run that has not answered is stopped
_WATCHDOG = 30.0

_COST_SCALES = (1, 10, 100, 1000, 10_000, 100_000, 1_000_000)


@dataclass
class PlanResult:
    """A plan: its steps (behavior name, then its arguments), cost and who found it."""

    steps: list[tuple[str, ...]]
    cost: float
    valid: bool
    planner: str
    seconds: float

    def to_json(self) -> dict[str, Any]:
        """``{"plan": [["move", "office", "hall"], ...], "valid": true, "planner": ...}``."""
        return {
            "plan": [list(step) for step in self.steps],
            "valid": self.valid,
            "planner": self.planner,
            "cost": self.cost,
            "seconds": round(self.seconds, 4),
        }


# ---------------------------------------------------------------------- facts -> problem


def problem_from_facts(
    domain: Domain,
    init: Iterable[Atom],
    goal: Iterable[Atom],
    objects: Iterable[TypedName] | Mapping[str, str] | None = None,
) -> Problem:
    """A problem over the objects the facts mention, each typed from where it appears.

    An object's type is the most specific of the predicate parameter types it fills (``crate``
    over ``surface``); two unrelated types (a ``hoist`` and a ``crate``) raise ``PlanningError``
    naming the object. ``objects`` may fix some types (names -> type); constants keep theirs.
    Negative initial facts are dropped (the state is closed-world).
    """
    init, goal = tuple(init), tuple(goal)
    given = (
        dict(objects.items())
        if isinstance(objects, Mapping)
        else {o.name: o.type for o in objects or ()}
    )
    constants = {c.name: c.type for c in domain.constants}
    seen: dict[str, list[tuple[str, Atom]]] = defaultdict(list)
    for atom in (*init, *goal):
        for name, typ in _argument_types(domain, atom):
            if name not in constants:
                seen[name].append((typ, atom))
            elif typ not in domain.ancestors(constants[name]):
                raise PlanningError(
                    f"{atom}: {name} is of type {constants[name]}, but {atom.predicate} takes "
                    f"type {typ} there; name an object of that type"
                )
    typed = []
    for name in sorted(set(seen) | set(given)):
        typed.append(TypedName(name, _most_specific(domain, name, seen.get(name, []), given)))
    return Problem(
        f"{domain.name}-problem",
        domain,
        tuple(typed),
        frozenset(a for a in init if a.positive and a.predicate != EQUALITY),
        goal,
    )


def _argument_types(domain: Domain, atom: Atom) -> list[tuple[str, str]]:
    """Each argument of a ground fact with the type its predicate gives that position."""
    for arg in atom.args:
        if arg.startswith("?"):
            raise PlanningError(f"fact {atom} has a variable {arg}; facts name objects")
    pred = domain.predicates.get(atom.predicate)
    if pred is None and atom.predicate != EQUALITY and domain.predicates:
        from repertoire.programs.ports import did_you_mean

        raise PlanningError(
            f"fact {atom} uses the unknown predicate {atom.predicate}"
            f"{did_you_mean(atom.predicate, domain.predicates)}"
        )
    if pred is None:
        return [(arg, ROOT_TYPE) for arg in atom.args]
    if len(pred.params) != len(atom.args):
        params = " ".join(str(p) for p in pred.params) or "none"
        raise PlanningError(
            f"fact {atom} has {len(atom.args)} arguments; {pred.name} takes "
            f"{len(pred.params)} ({params})"
        )
    return [(arg, p.type) for arg, p in zip(atom.args, pred.params)]


def _most_specific(
    domain: Domain, name: str, uses: list[tuple[str, Atom]], given: Mapping[str, str]
) -> str:
    """The type below all the types an object is used as, or a ``PlanningError``."""
    if name in given:
        best = given[name]
    else:
        best = ROOT_TYPE
        for typ, _ in uses:
            if best in domain.ancestors(typ):
                best = typ
    for typ, atom in uses:
        if typ not in domain.ancestors(best):
            first = next(a for t, a in uses if t == best) if name not in given else None
            where = f"in {first}" if first is not None else "by the caller"
            raise PlanningError(
                f"object {name} is a {typ} in {atom} but a {best} {where}; "
                "these types are unrelated, so one of the facts names the wrong object"
            )
    return best


# ----------------------------------------------------------------- ours -> unified-planning


def to_up(problem: Problem) -> upm.Problem:
    """The problem as a ``unified_planning.model.Problem`` (see the module docstring)."""
    return _build(problem, cost_scale=None)


def _build(problem: Problem, cost_scale: int | None) -> upm.Problem:
    """``_Builder``'s problem; what unified-planning refuses becomes a ``PlanningError``."""
    from unified_planning.exceptions import UPException

    try:
        return _Builder(problem, cost_scale).build()
    except UPException as err:
        message = " ".join(str(err).split())
        raise PlanningError(f"problem {problem.name} cannot be planned: {message}") from err


class _Builder:
    """Builds a unified-planning problem from ours; ``cost_scale`` makes costs integers."""

    def __init__(self, problem: Problem, cost_scale: int | None) -> None:
        from unified_planning.shortcuts import get_environment

        get_environment().credits_stream = None
        self.problem = problem
        self.domain = problem.domain
        self.cost_scale = cost_scale
        self.types: dict[str, Any] = {}
        self.fluents: dict[str, Any] = {}
        self.objects: dict[str, Any] = {}
        self.preds: dict[str, Predicate] = {}
        self.needs_root = False

    def build(self) -> upm.Problem:
        from unified_planning.shortcuts import FALSE, BoolType

        upp = _strips_problem_class()(self.problem.name, initial_defaults={BoolType(): FALSE()})
        preds = self.preds = self._predicates()
        typed = [p for pred in preds.values() for p in pred.params]
        typed += [v for sig in self.domain.actions for v in sig.variables]
        typed += [*self.domain.constants, *self.problem.objects]
        self.needs_root = any(t.type == ROOT_TYPE for t in typed)
        for name in self.domain.types:
            if name != ROOT_TYPE or self.needs_root:
                upp._add_user_type(self._type(name))
        for pred in preds.values():
            upp.add_fluent(self._fluent(pred))
        for obj in self._objects():
            upp.add_object(obj)
        actions = {}
        for sig in self.domain.actions:
            if sig.name in actions:
                raise PlanningError(f"two behaviors are called {sig.name}; names must be unique")
            if not sig.effect:  # changes nothing (a body-only behavior); Fast Downward
                continue  # fails on effect-less actions, and no plan needs one
            actions[sig.name] = self._action(sig)
            upp.add_action(actions[sig.name])
        for atom in self.problem.init:
            if atom.positive and atom.predicate != EQUALITY:
                upp.set_initial_value(self._literal(atom, {}, "initial state"), True)
        for atom in self.problem.goal:
            upp.add_goal(self._literal(atom, {}, "goal"))
        metric = self._metric(actions)
        if metric is not None:
            upp.add_quality_metric(metric)
        return upp

    def _type(self, name: str) -> Any:
        """The user type called ``name``, its parents first (unknown types go under object).

        As unified-planning's reader does, ``object`` is a type of its own only when something
        is declared ``- object``; otherwise the top types have no parent (flat typing when
        there is no hierarchy, which every planner accepts).
        """
        from unified_planning.shortcuts import UserType

        if name not in self.types:
            if name == ROOT_TYPE:
                self.types[name] = UserType(ROOT_TYPE)
            else:
                parent = self.domain.types.get(name) or ROOT_TYPE
                if parent == name or name in self.domain.ancestors(parent):
                    raise PlanningError(f"type {name} is its own supertype")
                father = self._type(parent) if parent != ROOT_TYPE or self.needs_root else None
                self.types[name] = UserType(name, father)
        return self.types[name]

    def _predicates(self) -> dict[str, Predicate]:
        """The declared predicates plus, typed ``object``, those only used in facts or actions."""
        literals = [*self.problem.init, *self.problem.goal]
        for sig in self.domain.actions:
            literals.extend((*sig.precond, *sig.effect))
        return used_predicates(self.domain, literals)

    def _fluent(self, pred: Predicate) -> Any:
        from unified_planning.model import Fluent
        from unified_planning.shortcuts import BoolType

        params = OrderedDict((n, self._type(p.type)) for n, p in _parameter_names(pred.params))
        self.fluents[pred.name] = Fluent(pred.name, BoolType(), params)
        return self.fluents[pred.name]

    def _objects(self) -> list[Any]:
        from unified_planning.model import Object

        for obj in (*self.domain.constants, *self.problem.objects):
            known = self.objects.get(obj.name)
            if known is not None:
                if known.type.name != obj.type:
                    raise PlanningError(
                        f"object {obj.name} is declared both as {known.type.name} and {obj.type}"
                    )
                continue
            self.objects[obj.name] = Object(obj.name, self._type(obj.type))
        return list(self.objects.values())

    def _action(self, sig: Signature) -> Any:
        from unified_planning.model import InstantaneousAction

        names = _parameter_names(sig.variables)
        action = InstantaneousAction(
            sig.name, OrderedDict((n, self._type(v.type)) for n, v in names)
        )
        params = {v.name: action.parameter(n) for n, v in names}
        where = f"behavior {sig.name}"
        for lit in sig.precond:
            action.add_precondition(self._literal(lit, params, f"{where}: precondition"))
        added = {a for a in sig.effect if a.positive}
        for lit in sig.effect:
            if lit.predicate == EQUALITY:
                raise PlanningError(f"{where}: an effect cannot be an equality ({lit})")
            if not lit.positive and lit.positive_atom in added:
                continue  # PDDL: an atom both added and deleted is added
            fluent = self._literal(lit.positive_atom, params, f"{where}: effect")
            action.add_effect(fluent, lit.positive)
        return action

    def _literal(self, lit: Atom, params: Mapping[str, Any], where: str) -> Any:
        """A literal as an expression over the action's parameters and the objects."""
        from unified_planning.exceptions import UPException
        from unified_planning.shortcuts import Equals, Not

        args = [self._term(a, params, where) for a in lit.args]
        self._check_object_types(lit, where)
        try:
            if lit.predicate == EQUALITY:
                if len(args) != 2:
                    raise PlanningError(f"{where}: equality takes two arguments, not {lit}")
                expr = Equals(args[0], args[1])
            else:
                expr = self.fluents[lit.predicate](*args)
        except UPException as err:  # a variable of the wrong type
            pred = self.preds.get(lit.predicate)
            takes = " ".join(str(p) for p in pred.params) if pred is not None else "objects"
            raise PlanningError(f"{where}: {lit} does not fit the types ({takes})") from err
        return expr if lit.positive else Not(expr)

    def _check_object_types(self, lit: Atom, where: str) -> None:
        """Objects in a literal must be of the predicate's parameter types (or subtypes)."""
        pred = self.preds.get(lit.predicate)
        for arg, param in zip(lit.args, pred.params if pred is not None else ()):
            obj = self.objects.get(arg)
            if obj is not None and param.type not in self.domain.ancestors(obj.type.name):
                raise PlanningError(
                    f"{where}: in {lit}, {arg} is a {obj.type.name} but {lit.predicate} "
                    f"takes a {param.type} there"
                )

    def _term(self, name: str, params: Mapping[str, Any], where: str) -> Any:
        if name in params:
            return params[name]
        if name.startswith("?"):
            raise PlanningError(f"{where}: {name} is not one of the behavior's variables")
        if name not in self.objects:
            raise PlanningError(
                f"{where}: unknown object {name}; declare it (or use problem_from_facts)"
            )
        return self.objects[name]

    def _metric(self, actions: Mapping[str, Any]) -> Any:
        """``MinimizeActionCosts`` with the behaviors' costs, or plan length if all cost 1."""
        from unified_planning.model.metrics import (
            MinimizeActionCosts,
            MinimizeSequentialPlanLength,
        )
        from unified_planning.shortcuts import Int, Real

        if not actions:
            return None
        costs = {sig.name: sig.cost for sig in self.domain.actions}
        for name, cost in costs.items():
            if not math.isfinite(cost) or cost < 0:
                raise PlanningError(f"behavior {name} has cost {cost}; costs must be >= 0")
        if all(c == 1 for c in costs.values()):
            return MinimizeSequentialPlanLength()
        exprs = {}
        for name, cost in costs.items():
            if self.cost_scale is not None:
                exprs[actions[name]] = Int(round(cost * self.cost_scale))
            elif float(cost).is_integer():
                exprs[actions[name]] = Int(int(cost))
            else:
                exprs[actions[name]] = Real(Fraction(cost).limit_denominator(10**6))
        return MinimizeActionCosts(exprs)


@functools.cache
def _strips_problem_class() -> type:
    """A ``unified_planning.model.Problem`` whose ``initial_values`` are only the true facts.

    unified-planning's ``initial_values`` grounds every fluent (21 000 for Sokoban p03, 0.8 s
    in ``PDDLWriter``) and, in 1.3, stores them all among the explicit values, which then slows
    every later step (validation took 2.7 s). Every fluent here is boolean with default false,
    so the true facts are the whole initial state; the writer prints just those.
    """
    from unified_planning.model import Problem as UPProblem

    class StripsProblem(UPProblem):
        @property
        def initial_values(self) -> dict[Any, Any]:
            return dict(self.explicit_initial_values)

        def clone(self) -> StripsProblem:
            new = super().clone()
            new.__class__ = type(self)
            return new

    return StripsProblem


def _parameter_names(params: Iterable[TypedName]) -> list[tuple[str, TypedName]]:
    """unified-planning parameter names (``?`` dropped, made unique) with their variables."""
    out, used = [], set()
    for i, p in enumerate(params):
        name = p.name.lstrip("?") or f"x{i}"
        while name in used:
            name = f"{name}_{i}"
        used.add(name)
        out.append((name, p))
    return out


def _cost_scale(domain: Domain) -> int:
    """The smallest power of ten that makes every behavior's cost an integer (at most 10^6)."""
    for scale in _COST_SCALES:
        if all(abs(s.cost * scale - round(s.cost * scale)) < 1e-9 for s in domain.actions):
            return scale
    return _COST_SCALES[-1]


# ----------------------------------------------------------------------------- solving


def solve(problem: Problem, planner: str = "auto", timeout: float = 10.0) -> PlanResult:
    """A validated plan for ``problem``, or a one-line ``PlanningError`` saying why there is none.

    ``planner`` is one of :data:`PLANNERS`; ``timeout`` bounds Fast Downward's run in seconds.
    """
    if planner not in PLANNERS:
        raise PlanningError(
            f"unknown planner {planner!r}; choose one of {', '.join(PLANNERS)}", param="planner"
        )
    began = time.perf_counter()
    upp = _build(problem, cost_scale=_cost_scale(problem.domain))
    if not holds(problem.init, problem.goal):
        return PlanResult([], 0.0, _validate(upp, []), "none", time.perf_counter() - began)
    name, engine = _engine(planner, upp)
    result = _run(name, engine, upp, timeout)
    plan = result.plan
    if plan is None:
        raise PlanningError(_no_plan_message(problem, name, result.status, timeout))
    steps = [
        (ai.action.name, *(str(p.object().name) for p in ai.actual_parameters))
        for ai in plan.actions
    ]
    costs = {sig.name: sig.cost for sig in problem.domain.actions}
    valid = _validate(upp, plan.actions)
    if not valid:
        log.warning("%s returned a plan that does not validate: %s", name, steps)
    seconds = time.perf_counter() - began
    cost = float(sum(costs[s[0]] for s in steps))
    log.info("%s: %d steps, cost %g, %.3f s", name, len(steps), cost, seconds)
    return PlanResult(steps, cost, valid, name, seconds)


def fast_downward_available() -> bool:
    """Whether up-fast-downward and the Fast Downward binary it ships are installed."""
    try:
        root = importlib.resources.files("up_fast_downward")
    except ModuleNotFoundError:
        return False
    release = root.joinpath("downward/builds/release/bin")
    return release.is_dir() and any(p.name.startswith("downward") for p in release.iterdir())


def _engine(planner: str, upp: upm.Problem) -> tuple[str, Any]:
    """The planner's name and engine for ``planner`` if it supports the problem's kind."""
    kind = upp.kind
    if planner == "auto":
        if fast_downward_available():
            engine = _make_engine("fast-downward")
            if engine.supports(kind):
                return "fast-downward", engine
        engine = _make_engine("pyperplan")
        if engine is not None and engine.supports(kind):
            return "pyperplan", engine
        raise PlanningError(
            f"no installed planner handles this problem ({_features(kind, _pyperplan_kind())}); "
            "pip install up-fast-downward"
        )
    if planner.startswith("fast-downward") and not fast_downward_available():
        raise PlanningError("Fast Downward is not installed; pip install up-fast-downward")
    engine = _make_engine(planner)
    if engine is None:
        raise PlanningError(f"{planner} is not installed; pip install up-{planner}")
    if not engine.supports(kind):
        hint = "; use planner='fast-downward'" if planner == "pyperplan" else ""
        raise PlanningError(
            f"{planner} does not support {_features(kind, engine.supported_kind())}{hint}"
        )
    return planner, engine


def _make_engine(planner: str) -> Any:
    """A new engine for ``planner`` (None when pyperplan is not installed)."""
    from unified_planning.shortcuts import get_environment

    get_environment().credits_stream = None
    if planner == "fast-downward-opt":
        from up_fast_downward import FastDownwardOptimalPDDLPlanner

        return _private_sas(FastDownwardOptimalPDDLPlanner)()
    if planner == "fast-downward":
        from up_fast_downward import FastDownwardPDDLPlanner

        return _private_sas(FastDownwardPDDLPlanner)(
            fast_downward_anytime_search_config=FD_SATISFICING
        )
    try:
        from up_pyperplan.engine import EngineImpl
    except ImportError:
        return None
    return EngineImpl(search="wastar", heuristic="hff")


def _private_sas(engine_class: type) -> type:
    """``engine_class`` translating into a SAS file beside its plan file, not ./output.sas."""

    class PrivateSas(engine_class):
        def _base_cmd(self, plan_filename: str) -> list[str]:
            cmd: list[str] = super()._base_cmd(plan_filename)
            sas = str(Path(plan_filename).with_name("output.sas"))
            return [cmd[0], cmd[1], "--sas-file", sas, *cmd[2:]]

    PrivateSas.__name__ = engine_class.__name__
    return PrivateSas


def _pyperplan_kind() -> Any:
    """What pyperplan supports (typed STRIPS, unit costs), to say what a problem has beyond."""
    engine = _make_engine("pyperplan")
    return engine.supported_kind() if engine is not None else None


def _features(kind: Any, supported: Any = None) -> str:
    """The problem's features a planner lacks, in words (``negative preconditions, ...``)."""
    words = {
        "NEGATIVE_CONDITIONS": "negative preconditions",
        "EQUALITIES": "equality",
        "ACTIONS_COST": "action costs",
        "INT_NUMBERS_IN_ACTIONS_COST": "action costs",
        "REAL_NUMBERS_IN_ACTIONS_COST": "fractional action costs",
    }
    names = sorted(kind.features - (supported.features if supported is not None else set()))
    return ", ".join(dict.fromkeys(words.get(n, n.lower().replace("_", " ")) for n in names))


def _run(name: str, engine: Any, upp: upm.Problem, timeout: float) -> Any:
    """The engine's one-shot result; unified-planning's own errors become ``PlanningError``s."""
    from unified_planning.exceptions import UPException

    try:
        if name == "pyperplan":
            return engine.solve(upp)  # in-process: it cannot be timed out
        if name == "fast-downward":
            return _anytime(engine, upp, timeout)
        return engine.solve(upp, timeout=timeout)
    except UPException as err:
        raise PlanningError(f"{name} failed: {' '.join(str(err).split())}") from err


def _anytime(engine: Any, upp: upm.Problem, timeout: float) -> Any:
    """The last (best) result of FD's iterated search, read through the anytime interface.

    The iterated search writes one plan file per improvement, which the one-shot interface does
    not read. unified-planning's anytime reader waits forever if its worker thread fails, so the
    results are gathered in a thread of ours that is given up (and FD stopped) after the
    timeout plus a margin.
    """
    import threading

    results: list[Any] = []
    failure: list[BaseException] = []

    def gather() -> None:
        try:
            results.extend(engine.get_solutions(upp, timeout=timeout))
        except BaseException as err:  # handed to the caller's thread
            failure.append(err)

    worker = threading.Thread(target=gather, daemon=True)
    worker.start()
    worker.join(timeout + _WATCHDOG)
    if worker.is_alive():
        process = getattr(engine, "_process", None)
        if process is not None:
            process.kill()
        raise PlanningError(
            f"Fast Downward did not answer within {timeout + _WATCHDOG:g} s; try "
            "planner='fast-downward-opt' or pyperplan"
        )
    if failure:
        raise failure[0]
    if not results:
        raise PlanningError("Fast Downward returned no result")
    return results[-1]


def _validate(upp: upm.Problem, actions: Iterable[Any]) -> bool:
    """Whether unified-planning's sequential plan validator accepts the plan."""
    from unified_planning.engines import ValidationResultStatus
    from unified_planning.engines.plan_validator import SequentialPlanValidator
    from unified_planning.plans import SequentialPlan

    plan = SequentialPlan(list(actions))
    result = SequentialPlanValidator().validate(upp, plan)
    return bool(result.status == ValidationResultStatus.VALID)


def _no_plan_message(problem: Problem, planner: str, status: Any, timeout: float) -> str:
    """Why no plan came back: unreachable goal facts, an exhausted search, a timeout."""
    name = status.name
    if name == "TIMEOUT":
        return (
            f"{planner} found no plan within {timeout:g} s; raise the timeout or simplify the goal"
        )
    if name not in ("UNSOLVABLE_PROVEN", "UNSOLVABLE_INCOMPLETELY"):
        return f"{planner} stopped without a plan ({name.lower()})"
    missing = unreachable_goals(problem)
    if missing:
        return (
            f"goal cannot be reached: no chain of behaviors' effects leads from this state to "
            f"{format_atoms(missing)} (it does not hold now)"
        )
    return (
        f"no plan reaches {format_atoms(problem.goal)}: {planner} exhausted the search space "
        "from this state (each goal fact is reachable on its own, but no sequence of behaviors "
        "reaches them together)"
    )


# --------------------------------------------------------------- relaxed reachability


def unreachable_goals(problem: Problem) -> list[Atom]:
    """Goal literals that do not hold and that no chain of behaviors can make true.

    Delete relaxation: starting from the initial state, a grounded behavior applies when its
    positive preconditions have been reached and its negative ones can be false (false at the
    start or deleted by an applicable behavior); it then adds its add effects and marks its
    deletes as possibly false. A literal outside the fixpoint cannot be reached by any plan.
    """
    true, can_be_false = _relaxed_fixpoint(problem)
    init = problem.init
    missing = []
    for lit in holds(init, problem.goal):
        if lit.predicate == EQUALITY:
            missing.append(lit)  # false now, and no behavior changes which object is which
        elif lit.positive:
            if lit not in true:
                missing.append(lit)
        elif lit.positive_atom in init and lit.positive_atom not in can_be_false:
            missing.append(lit)
    return missing


def _relaxed_fixpoint(problem: Problem) -> tuple[set[Atom], set[Atom]]:
    """The atoms that can become true, and those in the initial state that can become false."""
    domain = problem.domain
    of_type = _objects_by_type(problem)
    true = {a for a in problem.init if a.positive and a.predicate != EQUALITY}
    can_be_false: set[Atom] = set()
    index = _FactIndex(true)
    changed = True
    while changed:
        changed = False
        for sig in domain.actions:
            for binding in list(_bindings(sig, index, of_type, problem.init, can_be_false)):
                for eff in sig.effect:
                    atom = eff.positive_atom.ground(binding)
                    if eff.positive and atom not in true:
                        true.add(atom)
                        index.add(atom)
                        changed = True
                    elif not eff.positive and atom in problem.init and atom not in can_be_false:
                        can_be_false.add(atom)
                        changed = True
    return true, can_be_false


def _objects_by_type(problem: Problem) -> dict[str, list[str]]:
    """For each type, the objects (constants included) of that type or a subtype."""
    of_type: dict[str, list[str]] = defaultdict(list)
    for obj in {*problem.domain.constants, *problem.objects}:
        for typ in problem.domain.ancestors(obj.type):
            of_type[typ].append(obj.name)
    return of_type


class _FactIndex:
    """Reached atoms by predicate and by (predicate, position, object), for joins."""

    def __init__(self, atoms: Iterable[Atom]) -> None:
        self.by_pred: dict[str, list[tuple[str, ...]]] = defaultdict(list)
        self.by_arg: dict[tuple[str, int, str], list[tuple[str, ...]]] = defaultdict(list)
        for atom in atoms:
            self.add(atom)

    def add(self, atom: Atom) -> None:
        self.by_pred[atom.predicate].append(atom.args)
        for i, arg in enumerate(atom.args):
            self.by_arg[(atom.predicate, i, arg)].append(atom.args)

    def candidates(self, lit: Atom, binding: Mapping[str, str]) -> list[tuple[str, ...]]:
        """The reached argument tuples that may match ``lit`` under ``binding``."""
        best = self.by_pred.get(lit.predicate, [])
        for i, arg in enumerate(lit.args):
            value = binding.get(arg, None if arg.startswith("?") else arg)
            if value is not None:
                some = self.by_arg.get((lit.predicate, i, value), [])
                if len(some) < len(best):
                    best = some
        return best


def _bindings(
    sig: Signature,
    index: _FactIndex,
    of_type: Mapping[str, list[str]],
    init: frozenset[Atom],
    can_be_false: set[Atom],
) -> Iterator[dict[str, str]]:
    """Groundings of ``sig`` applicable in the relaxed state (a join over reached facts)."""
    types = {v.name: v.type for v in sig.variables}
    allowed = {v.name: set(of_type.get(v.type, ())) for v in sig.variables}
    positives = [p for p in sig.precond if p.positive and p.predicate != EQUALITY]
    others = [p for p in sig.precond if not p.positive or p.predicate == EQUALITY]

    def extend(todo: list[Atom], binding: dict[str, str]) -> Iterator[dict[str, str]]:
        if not todo:
            yield from _complete(binding)
            return
        lit = max(todo, key=lambda a: sum(x in binding or not x.startswith("?") for x in a.args))
        rest = [a for a in todo if a is not lit]
        for args in index.candidates(lit, binding):
            new = _match(lit.args, args, binding, allowed)
            if new is not None:
                yield from extend(rest, new)

    def _complete(binding: dict[str, str]) -> Iterator[dict[str, str]]:
        free = [v for v in types if v not in binding]
        if free:
            var = free[0]
            for obj in of_type.get(types[var], ()):
                yield from _complete({**binding, var: obj})
            return
        for lit in others:
            ground = lit.ground(binding)
            if ground.predicate == EQUALITY:
                if (len(set(ground.args)) == 1) != ground.positive:
                    return
            elif ground.positive_atom in init and ground.positive_atom not in can_be_false:
                return
        yield binding

    yield from extend(positives, {})


def _match(
    pattern: tuple[str, ...],
    args: tuple[str, ...],
    binding: dict[str, str],
    allowed: Mapping[str, set[str]],
) -> dict[str, str] | None:
    """``binding`` extended so that ``pattern`` equals ``args``, or None."""
    if len(pattern) != len(args):
        return None
    new = binding
    for p, a in zip(pattern, args):
        if not p.startswith("?"):
            if p != a:
                return None
        elif p in new:
            if new[p] != a:
                return None
        else:
            if p in allowed and a not in allowed[p]:
                return None
            if new is binding:
                new = dict(binding)
            new[p] = a
    return new
