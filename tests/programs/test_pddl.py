"""Reading and writing PDDL: the shared IPC domains come in whole, go out and come back equal."""

from pathlib import Path

import pytest

from repertoire.programs.pddl import domain_pddl, problem_pddl, read_domain, read_problem
from repertoire.programs.strips import Atom, PlanningError

PDDL = Path(__file__).resolve().parents[2].parent / "shared" / "data" / "pddl"
DOMAINS = ["barman", "blocksworld", "childsnack", "sokoban", "storage"]


@pytest.fixture
def pddl_dir() -> Path:
    """../shared/data/pddl beside the clone; the tests that need it skip where it is absent."""
    if not PDDL.is_dir():
        pytest.fail("../shared/data/pddl is not beside the clone (CI lays it out there)")
    return PDDL


def _write(folder: Path, name: str, text: str) -> Path:
    path = folder / name
    path.write_text(text)
    return path


@pytest.mark.parametrize("name", DOMAINS)
def test_every_shared_domain_imports(pddl_dir, name):
    domain = read_domain(pddl_dir / name / "domain.pddl")
    assert domain.actions and domain.predicates
    for sig in domain.actions:
        assert sig.name == sig.name.lower()
        assert sig.effect
        used = {a for lit in (*sig.precond, *sig.effect) for a in lit.args if a.startswith("?")}
        assert used <= {v.name for v in sig.variables}
    assert domain.types["object"] is None


def test_costs_come_from_increase_total_cost(pddl_dir):
    barman = read_domain(pddl_dir / "barman" / "domain.pddl")
    assert barman.action("fill-shot").cost == 10
    assert barman.action("grasp").cost == 1
    sokoban = read_domain(pddl_dir / "sokoban" / "domain.pddl")
    assert sokoban.action("move").cost == 0  # no (increase (total-cost) ...): free, as in PDDL
    assert sokoban.action("push-to-goal").cost == 1
    assert "is-goal" in sokoban.predicates  # IS-GOAL: names are lower-case
    blocks = read_domain(pddl_dir / "blocksworld" / "domain.pddl")
    assert {s.cost for s in blocks.actions} == {1.0}  # no :action-costs: unit costs


def test_types_constants_and_negative_literals(pddl_dir):
    snack = read_domain(pddl_dir / "childsnack" / "domain.pddl")
    assert [(c.name, c.type) for c in snack.constants] == [("kitchen", "place")]
    move = snack.action("move_tray")
    assert Atom("at", ("?t", "?p2"), positive=False) in move.precond
    assert Atom("at", ("?t", "?p1"), positive=False) in move.effect
    sokoban = read_domain(pddl_dir / "sokoban" / "domain.pddl")
    assert sokoban.types["stone"] == "thing" and sokoban.types["thing"] == "object"


def test_equality_preconditions(pddl_dir):
    blocks = read_domain(pddl_dir / "blocksworld" / "domain.pddl")
    assert Atom("=", ("?x", "?y"), positive=False) in blocks.action("stack").precond


def test_storage_either_types_become_the_common_supertype(pddl_dir):
    storage = read_domain(pddl_dir / "storage" / "domain.pddl")
    # (in ?x - (either storearea crate) ?p - place): storearea and crate are both surfaces
    assert [p.type for p in storage.predicates["in"].params] == ["surface", "place"]
    problem = read_problem(pddl_dir / "storage" / "p01.pddl", pddl_dir / "storage" / "domain.pddl")
    types = {o.name: o.type for o in problem.objects}
    assert types["crate0"] == "crate" and types["depot0-1-1"] == "storearea"
    assert Atom("in", ("crate0", "container0")) in problem.init
    assert problem.goal == (Atom("in", ("crate0", "depot0")),)


def test_either_typed_action_variable_splits_the_action(tmp_path):
    path = _write(
        tmp_path,
        "load.pddl",
        """(define (domain load) (:requirements :strips :typing)
          (:types crate pallet - surface truck)
          (:predicates (at ?x - (either crate pallet) ?t - truck) (clear ?s - surface))
          (:action load :parameters (?x - (either crate pallet) ?t - truck)
             :precondition (clear ?x) :effect (at ?x ?t)))""",
    )
    domain = read_domain(path)
    assert [(s.name, s.variables[0].type) for s in domain.actions] == [
        ("load-crate", "crate"),
        ("load-pallet", "pallet"),
    ]
    assert domain.predicates["at"].params[0].type == "surface"


@pytest.mark.parametrize("name", DOMAINS)
def test_domain_text_round_trip(pddl_dir, tmp_path, name):
    domain = read_domain(pddl_dir / name / "domain.pddl")
    again = read_domain(_write(tmp_path, "domain.pddl", domain_pddl(domain)))
    assert again.actions == domain.actions
    assert again.predicates == domain.predicates
    assert again.types == domain.types
    assert again.constants == domain.constants
    assert again.name == domain.name


@pytest.mark.parametrize(("name", "problem"), [("childsnack", "p02"), ("sokoban", "p01")])
def test_problem_text_round_trip(pddl_dir, tmp_path, name, problem):
    original = read_problem(pddl_dir / name / f"{problem}.pddl", pddl_dir / name / "domain.pddl")
    domain_file = _write(tmp_path, "domain.pddl", domain_pddl(original.domain))
    again = read_problem(_write(tmp_path, "problem.pddl", problem_pddl(original)), domain_file)
    assert again.init == original.init
    assert again.goal == original.goal
    assert set(again.objects) == set(original.objects)


def _one_line_error(path: Path) -> str:
    with pytest.raises(PlanningError) as err:
        read_domain(path)
    message = str(err.value)
    assert "\n" not in message
    assert str(path) in message
    return message


def test_malformed_domain_gives_one_line(tmp_path):
    path = _write(
        tmp_path,
        "broken.pddl",
        "(define (domain d) (:requirements :strips)\n (:predicates (p ?x) (q))\n"
        " (:action a :parameters (?x) :precondition (and (p ?x) :effect (q)))\n",
    )
    assert "syntax error" in _one_line_error(path)


def test_unbalanced_either_domain_gives_one_line(tmp_path):
    path = _write(tmp_path, "open.pddl", "(define (domain d) (:predicates (p ?x - (either a b)))")
    assert "parentheses" in _one_line_error(path)


@pytest.mark.parametrize(
    ("feature", "body", "said"),
    [
        (
            ":conditional-effects",
            "(:action a :parameters (?x) :precondition (p ?x) :effect (when (q) (not (p ?x))))",
            "conditional effects",
        ),
        (
            ":disjunctive-preconditions",
            "(:action a :parameters (?x) :precondition (or (p ?x) (q)) :effect (not (q)))",
            "disjunctive",
        ),
        (
            ":durative-actions",
            "(:durative-action a :parameters (?x) :duration (= ?duration 1)"
            " :condition (at start (p ?x)) :effect (at end (not (p ?x))))",
            "durative",
        ),
        (
            ":numeric-fluents",
            "(:functions (fuel) - number)"
            " (:action a :parameters (?x) :precondition (p ?x) :effect (decrease (fuel) 1))",
            "numeric fluent (fuel)",
        ),
    ],
)
def test_unsupported_features_are_named(tmp_path, feature, body, said):
    text = f"(define (domain d) (:requirements :strips {feature}) (:predicates (p ?x) (q)) {body})"
    assert said in _one_line_error(_write(tmp_path, "domain.pddl", text))


def test_missing_file_names_the_path(tmp_path):
    assert "no such PDDL file" in _one_line_error(tmp_path / "nowhere.pddl")


def test_malformed_problem_names_the_problem_file(pddl_dir, tmp_path):
    path = _write(tmp_path, "p.pddl", "(define (problem p) (:domain blocksworld) (:init (on a b)")
    with pytest.raises(PlanningError) as err:
        read_problem(path, pddl_dir / "blocksworld" / "domain.pddl")
    assert str(err.value).startswith(str(path)) and "\n" not in str(err.value)
