"""Planning inside a run: a behavior whose preconditions do not hold gets a plan first (the
paper's FETCH_MILK from POUR_MILK), planned behaviors learn once, feedback reorders the plan,
added behaviors are considered next time, and a failed behavior is replanned."""

from pathlib import Path

import numpy as np
import pytest

import repertoire as rp
from repertoire.programs.database import Behavior, BehaviorDatabase, Program
from repertoire.programs.executor import ProgramRun
from repertoire.programs.graph import Graph, Input, Node
from repertoire.programs.strips import Atom, PlanningError, Signature
from repertoire.world.mobile import DiffDriveRobot

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "programs"


def robot():
    return DiffDriveRobot(rp.load_world("two-corridors"))


@pytest.fixture
def kitchen(tmp_path) -> tuple[Program, BehaviorDatabase]:
    for name in ("kitchen.xml", "pour.xml"):
        (tmp_path / name).write_bytes((EXAMPLES / name).read_bytes())
    return Program.read(tmp_path / "pour.xml"), BehaviorDatabase.read(tmp_path / "kitchen.xml")


def plans(events):
    return [[step[0] for step in e["plan"]] for e in events if e["event"] == "plan"]


def test_pour_plans_how_to_get_the_milk_and_the_planned_drive_is_taught_once(kitchen, drives):
    program, db = kitchen
    events = []
    run = ProgramRun(program, robot(), database=db, seed=1, snapshots=False, on_event=events.append)
    assert run.start() == "paused"
    assert plans(events) == [["GO_TO_KITCHEN", "FETCH_MILK_IN_KITCHEN"]]
    assert run.request.node == "pour@plan/1-GO_TO_KITCHEN/drive"
    run.train(run.request.node, drives["near"])
    assert run.resume() == "succeeded"
    assert run.facts == {Atom("at", ("kitchen",)), Atom("poured")}
    # the planned behavior learned where the kitchen is, for every later plan
    assert "drive" in db.get("GO_TO_KITCHEN").training
    events.clear()
    again = ProgramRun(
        program, robot(), database=db, seed=2, snapshots=False, on_event=events.append
    )
    assert again.start() == "succeeded"
    assert not any(e["event"] == "training_requested" for e in events)
    end = rp.Demonstration.read(drives["near"]).poses()[-1, :2]
    assert np.hypot(*(again.obs.pose[:2] - end)) < 1.0


def test_a_penalty_makes_the_alternative_the_first_choice_and_a_reward_brings_it_back(kitchen):
    _, db = kitchen
    first = rp.plan(db, state="(at office)", goal="(holding milk)")
    chosen = first.steps[0][0]
    other = "GO_TO_STORE" if chosen == "GO_TO_KITCHEN" else "GO_TO_KITCHEN"
    rp.feedback(db, chosen, penalty=1)
    assert rp.plan(db, state="(at office)", goal="(holding milk)").steps[0][0] == other
    rp.feedback(db, chosen, reward=2)
    assert rp.plan(db, state="(at office)", goal="(holding milk)").steps[0][0] == chosen
    # the database file holds the refined preference
    assert BehaviorDatabase.read(db.path).get(chosen).signature.cost == 0.5


def test_the_kitchen_is_preferred_after_the_store_is_penalised(kitchen):
    _, db = kitchen
    rp.feedback(db, "GO_TO_STORE", penalty=1)
    result = rp.plan(db, state="(at office)", goal="(holding milk)")
    assert [s[0] for s in result.steps] == ["GO_TO_KITCHEN", "FETCH_MILK_IN_KITCHEN"]
    assert result.valid


def test_a_behavior_the_user_adds_is_considered_next_time(kitchen):
    _, db = kitchen
    with pytest.raises(PlanningError, match="dropped"):
        rp.plan(db, state="(at office) (holding milk)", goal="(dropped milk)")
    from repertoire.programs.strips import Predicate, TypedName

    db.predicates["dropped"] = Predicate("dropped", (TypedName("?x", "item"),))
    db.add(
        Behavior(
            Signature(
                "DROP_OBJECT",
                (TypedName("?x", "item"),),
                (Atom("holding", ("?x",)),),
                (Atom("holding", ("?x",), False), Atom("dropped", ("?x",))),
            )
        )
    )
    result = rp.plan(db, state="(at office) (holding milk)", goal="(dropped milk)")
    assert result.steps == [("DROP_OBJECT", "milk")] or [list(s) for s in result.steps] == [
        ["DROP_OBJECT", "milk"]
    ]


def test_a_failed_behavior_is_replanned_by_another_way_to_its_effects(tmp_path, kitchen, drives):
    _, db = kitchen
    # the store's shelf cannot be reached (its body drives into a wall), so fetching the milk
    # there fails; the planner finds the other way to (holding milk): via the kitchen
    db.get("FETCH_MILK_IN_STORE").body = Graph(
        "reach",
        {
            "reach": Node(
                "reach", primitive="MOVE_TO", inputs={"place": Input("place", value="-5,5,0")}
            )
        },
    )
    teach = Program(
        "t", Graph("drive", {"drive": Node("drive", primitive="MOVE_TO")}), path=tmp_path / "t.xml"
    )
    db.get("GO_TO_KITCHEN").training["drive"] = rp.train_program(teach, "drive", drives["near"])
    body = Graph("fetch", {"fetch": Node("fetch", behavior="FETCH_MILK_IN_STORE")})
    program = Program("fetch", body, state=(Atom("at", ("store",)),), path=tmp_path / "fetch.xml")
    events = []
    run = ProgramRun(
        program,
        robot(),
        database=db,
        seed=1,
        snapshots=False,
        on_event=events.append,
        max_seconds=500,
    )
    assert run.start() == "succeeded", run.summary()
    replans = [e for e in events if e["event"] == "plan"]
    assert [e["purpose"] for e in replans] == ["replan"]
    assert [s[0] for s in replans[0]["plan"]] == ["GO_TO_KITCHEN", "FETCH_MILK_IN_KITCHEN"]
    assert Atom("holding", ("milk",)) in run.facts and Atom("at", ("kitchen",)) in run.facts
