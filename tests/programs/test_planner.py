"""Planning: shared IPC problems plan and validate, costs steer the plan, failures say why."""

import re
from dataclasses import replace
from pathlib import Path

import pytest

from repertoire.programs import planner as planner_module
from repertoire.programs.pddl import read_domain, read_problem
from repertoire.programs.planner import PlanResult, problem_from_facts, solve, to_up
from repertoire.programs.strips import (
    Atom,
    Domain,
    PlanningError,
    Problem,
    apply,
    holds,
    parse_atoms,
)

PDDL = Path(__file__).resolve().parents[2].parent / "shared" / "data" / "pddl"
PROBLEMS = [
    ("barman", "p01"),
    ("barman", "p02"),
    ("barman", "p03"),
    ("blocksworld", "problem-1"),
    ("blocksworld", "problem-2"),
    ("blocksworld", "problem-3"),
    ("childsnack", "p01"),
    ("childsnack", "p02"),
    ("childsnack", "p03"),
    ("sokoban", "p01"),
    ("sokoban", "p03"),
    ("storage", "p01"),
    ("storage", "p02"),
    ("storage", "p03"),
]

HOME = """
(define (domain home)
  (:requirements :strips :typing :negative-preconditions :action-costs)
  (:types place item - object)
  (:constants kitchen store - place)
  (:predicates (at ?l - place) (in ?i - item ?l - place) (holding ?i - item))
  (:functions (total-cost) - number)
  (:action go-to-store :parameters (?from - place)
     :precondition (and (at ?from) (not (at store)))
     :effect (and (not (at ?from)) (at store) (increase (total-cost) 1)))
  (:action go-to-kitchen :parameters (?from - place)
     :precondition (and (at ?from) (not (at kitchen)))
     :effect (and (not (at ?from)) (at kitchen) (increase (total-cost) 1)))
  (:action take :parameters (?i - item ?l - place)
     :precondition (and (at ?l) (in ?i ?l))
     :effect (and (not (in ?i ?l)) (holding ?i) (increase (total-cost) 1))))
"""


@pytest.fixture(scope="module")
def shared():
    """Read each shared problem once: {(domain, problem): Problem}."""
    if not PDDL.is_dir():
        pytest.fail("../shared/data/pddl is not beside the clone (CI lays it out there)")
    return {
        (d, p): read_problem(PDDL / d / f"{p}.pddl", PDDL / d / "domain.pddl") for d, p in PROBLEMS
    }


@pytest.fixture(scope="module")
def home(tmp_path_factory) -> Domain:
    path = tmp_path_factory.mktemp("home") / "home.pddl"
    path.write_text(HOME)
    return read_domain(path)


def _with_costs(domain: Domain, **costs: float) -> Domain:
    """The domain with some behaviors' preference costs changed (as skill refinement does)."""
    actions = [replace(s, cost=costs.get(s.name.replace("-", "_"), s.cost)) for s in domain.actions]
    return replace(domain, actions=actions)


def _milk(domain: Domain) -> Problem:
    return problem_from_facts(
        domain,
        parse_atoms("(at office) (in milk kitchen) (in milk store)"),
        parse_atoms("(holding milk)"),
    )


def _simulate(problem: Problem, steps) -> tuple[frozenset, float]:
    """Run a plan in our own STRIPS model: the final state and the summed cost."""
    state, cost = problem.init, 0.0
    for name, *args in steps:
        sig = problem.domain.action(name)
        precond, effect = sig.grounded(args)
        assert not holds(state, precond), f"{name} {args}: {holds(state, precond)}"
        state, cost = apply(state, effect), cost + sig.cost
    return state, cost


def _reference(domain: str, problem: str) -> tuple[list[tuple[str, ...]], float] | None:
    path = PDDL / domain / f"{problem}.plan"
    if not path.exists():
        return None
    text = path.read_text().lower()
    steps = [tuple(m.split()) for m in re.findall(r"^\(([^)]*)\)", text, re.MULTILINE)]
    return steps, float(re.search(r"; cost = ([\d.]+)", text).group(1))


@pytest.mark.parametrize(("domain", "name"), PROBLEMS)
def test_every_shared_problem_plans_and_validates(shared, domain, name):
    problem = shared[(domain, name)]
    result = solve(problem)
    assert result.valid and result.planner == "fast-downward"
    final, cost = _simulate(problem, result.steps)  # our own model agrees with the validator
    assert not holds(final, problem.goal)
    assert result.cost == pytest.approx(cost)
    reference = _reference(domain, name)
    if reference is not None:
        # the .plan files are good plans, not always optimal ones (see the test below)
        assert result.cost <= 1.25 * reference[1]


@pytest.mark.parametrize(
    ("domain", "name"), [p for p in PROBLEMS if (PDDL / p[0] / f"{p[1]}.plan").exists()]
)
def test_reference_plans_replay_with_their_stated_cost(shared, domain, name):
    problem = shared[(domain, name)]
    steps, stated = _reference(domain, name)
    final, cost = _simulate(problem, steps)
    assert not holds(final, problem.goal)
    assert cost == stated


@pytest.mark.parametrize(
    ("domain", "name", "optimum"),
    [("childsnack", "p01", 4), ("blocksworld", "problem-3", 10), ("sokoban", "p01", 9)],
)
def test_optimal_planner_on_small_problems(shared, domain, name, optimum):
    problem = shared[(domain, name)]
    best = solve(problem, planner="fast-downward-opt")
    assert best.valid and best.cost == optimum
    assert solve(problem).cost >= best.cost
    reference = _reference(domain, name)
    if reference is not None:
        # childsnack's reference is optimal; sokoban p01's (cost 13) is not: 9 is
        assert best.cost <= reference[1]
        assert (best.cost == reference[1]) == (domain == "childsnack")


def test_storage_either_types_plan(shared):
    result = solve(shared[("storage", "p01")])
    assert result.valid
    # the hoist leaves its depot, lifts the crate from the container, drops it in the depot:
    # (in ?x - (either storearea crate) ?p - place) both holds of areas and becomes of crates
    assert [s[0] for s in result.steps] == ["go-out", "lift", "drop"]


def test_cheaper_alternative_is_planned_and_flips_with_the_costs(home):
    # skill refinement: penalise "go to store" and the milk comes from the kitchen
    store_dear = _with_costs(home, go_to_store=5)
    assert solve(_milk(store_dear)).steps == [
        ("go-to-kitchen", "office"),
        ("take", "milk", "kitchen"),
    ]
    kitchen_dear = _with_costs(home, go_to_kitchen=5)
    assert solve(_milk(kitchen_dear)).steps == [
        ("go-to-store", "office"),
        ("take", "milk", "store"),
    ]


@pytest.mark.parametrize("planner", ["fast-downward", "fast-downward-opt"])
def test_small_fractional_cost_differences_count(home, planner):
    dearer = _with_costs(home, go_to_store=1.25, go_to_kitchen=1.2)
    result = solve(_milk(dearer), planner=planner)
    assert result.steps[0] == ("go-to-kitchen", "office")
    assert result.cost == pytest.approx(2.2)


def test_plan_result_json(home):
    result = solve(_milk(_with_costs(home, go_to_store=5)))
    data = result.to_json()
    assert data["plan"] == [["go-to-kitchen", "office"], ["take", "milk", "kitchen"]]
    assert data["valid"] is True and data["cost"] == 2.0 and data["planner"] == "fast-downward"
    assert data["seconds"] >= 0
    assert isinstance(result, PlanResult)


def test_goal_that_holds_gives_an_empty_valid_plan(home):
    problem = replace(_milk(home), goal=(Atom("at", ("office",)),))
    result = solve(problem)
    assert result.steps == [] and result.valid and result.cost == 0


def test_goal_no_behavior_produces_is_named(home):
    no_take = replace(home, actions=[s for s in home.actions if s.name != "take"])
    with pytest.raises(PlanningError) as err:
        solve(_milk(no_take))
    assert "(holding milk)" in str(err.value) and "\n" not in str(err.value)


def test_only_the_unreachable_goal_fact_is_named(home):
    # bread is nowhere: (at kitchen) can be reached, (holding bread) cannot
    problem = problem_from_facts(
        home,
        parse_atoms("(at office) (in milk kitchen)"),
        parse_atoms("(at kitchen) (holding bread)"),
    )
    with pytest.raises(PlanningError, match=r"to \(holding bread\) \(it does not"):
        solve(problem)


DOORS = """
(define (domain doors)
  (:requirements :strips :typing :equality)
  (:types door)
  (:predicates (has-key) (open ?d - door) (paired ?a ?b - door))
  (:action unlock :parameters (?d - door) :precondition (has-key)
     :effect (and (not (has-key)) (open ?d)))
  (:action pair :parameters (?a ?b - door) :precondition (and (open ?a) (= ?a ?b))
     :effect (paired ?a ?b)))
"""


@pytest.fixture(scope="module")
def doors(tmp_path_factory) -> Domain:
    path = tmp_path_factory.mktemp("doors") / "doors.pddl"
    path.write_text(DOORS)
    return read_domain(path)


def test_exhausted_search_space_is_reported(doors):
    # one key opens one door: each door can be opened, not both
    problem = problem_from_facts(doors, parse_atoms("(has-key)"), parse_atoms("(open a) (open b)"))
    with pytest.raises(PlanningError, match="exhausted the search space"):
        solve(problem)


def test_equality_preconditions(doors):
    same = problem_from_facts(doors, parse_atoms("(has-key)"), parse_atoms("(paired a a)"))
    assert solve(same).steps == [("unlock", "a"), ("pair", "a", "a")]
    other = problem_from_facts(doors, parse_atoms("(has-key)"), parse_atoms("(paired a b)"))
    with pytest.raises(PlanningError, match=r"\(paired a b\)"):
        solve(other)  # (= ?a ?b) never holds for a and b: unreachable, not just unfound


def test_negative_preconditions(home):
    # already in the kitchen: (not (at kitchen)) forbids going there again
    problem = problem_from_facts(
        home, parse_atoms("(at kitchen) (in milk kitchen)"), parse_atoms("(holding milk)")
    )
    assert solve(problem).steps == [("take", "milk", "kitchen")]
    stuck = replace(
        problem,
        init=frozenset(parse_atoms("(at kitchen) (at store)")),
        goal=(Atom("at", ("kitchen",), positive=False),),
    )
    with pytest.raises(PlanningError, match=r"\(not \(at kitchen\)\)"):
        solve(stuck)  # leaving needs going somewhere one is not: nowhere


def test_pyperplan_plans_what_it_supports(shared):
    result = solve(shared[("storage", "p02")], planner="pyperplan")
    assert result.planner == "pyperplan" and result.valid


def test_pyperplan_refuses_negative_preconditions_and_equality(shared):
    with pytest.raises(PlanningError, match="pyperplan does not support equality, negative"):
        solve(shared[("blocksworld", "problem-1")], planner="pyperplan")


def test_auto_falls_back_to_pyperplan_without_fast_downward(shared, monkeypatch):
    monkeypatch.setattr(planner_module, "fast_downward_available", lambda: False)
    assert solve(shared[("storage", "p01")]).planner == "pyperplan"
    with pytest.raises(PlanningError, match="negative preconditions"):
        solve(shared[("childsnack", "p01")])


def test_unknown_planner_is_refused(home):
    with pytest.raises(PlanningError, match="unknown planner 'lama'"):
        solve(_milk(home), planner="lama")


def test_object_types_are_inferred_from_facts(shared):
    storage = shared[("storage", "p01")].domain
    problem = problem_from_facts(
        storage,
        parse_atoms(
            "(in crate0 container0) (on crate0 area0) (at hoist0 area0) (available hoist0)"
        ),
        parse_atoms("(in crate0 depot0)"),
    )
    types = {o.name: o.type for o in problem.objects}
    # in: surface, on: crate -> crate; area0 is an area in (at ...), a storearea in (on ...)
    assert types == {
        "crate0": "crate",
        "container0": "place",
        "area0": "storearea",
        "hoist0": "hoist",
        "depot0": "place",
    }
    with pytest.raises(PlanningError, match="object crate0 is a hoist"):
        problem_from_facts(storage, parse_atoms("(on crate0 area0) (available crate0)"), [])


def test_to_up_carries_types_and_costs(home, shared):
    upp = to_up(_milk(_with_costs(home, go_to_store=5)))
    assert upp.kind.has_actions_cost()
    assert {o.name for o in upp.all_objects} == {"kitchen", "store", "office", "milk"}
    storage = to_up(shared[("storage", "p01")])
    crate = next(t for t in storage.user_types if t.name == "crate")
    assert crate.father.name == "surface"
    assert not storage.kind.has_actions_cost()  # unit costs: plan length
