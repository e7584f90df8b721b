"""The program, plan and db commands as a user runs them: exit codes, one-line errors naming
the place, a run that pauses for training and is resumed by `program train`."""

import json
import shutil
from pathlib import Path

import pytest

import repertoire as rp

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples" / "programs"
PDDL = ROOT.parent / "shared" / "data" / "pddl"

GOOD = """<PROGRAM name="good">
  <BODY start="a">
    <NODE id="a" primitive="MOVE_TO"/>
    <NODE id="b" primitive="AT_PLACE"><WIRE port="place" from="a.reached"/></NODE>
    <NEXT from="a" to="b"/>
  </BODY>
</PROGRAM>
"""

BAD = {
    "mismatch": (
        '<PROGRAM><BODY start="a">\n<NODE id="a" primitive="MOVE_TO"/>\n'
        '<NODE id="w" primitive="WAIT">\n<WIRE port="seconds" from="a.reached"/></NODE>\n'
        '<NEXT from="a" to="w"/></BODY></PROGRAM>',
        r"line 4: .*/w\.seconds: type mismatch: w\.seconds is a Number but a\.reached is a Place",
    ),
    "cycle": (
        '<PROGRAM><BODY start="a">\n<NODE id="a" primitive="WAIT"/>\n'
        '<NODE id="b" primitive="WAIT"/>\n'
        '<NEXT from="a" to="b"/><NEXT from="b" to="a"/></BODY></PROGRAM>',
        r"line 3: .*/b: control cycle a -> b -> a",
    ),
    "unknown": (
        '<PROGRAM><BODY>\n<NODE id="a" primitive="MOVE_T0"/></BODY></PROGRAM>',
        r"line 2: .*/a: unknown primitive 'MOVE_T0' \(did you mean MOVE_TO",
    ),
    "missing": (
        '<PROGRAM><BODY>\n<NODE id="a" primitive="AT_PLACE"/></BODY></PROGRAM>',
        r"line 2: .*/a\.place: mandatory input place \(Place\) is not wired",
    ),
    "malformed": ("<PROGRAM><BODY>\n<NODE id='a'>\n</PROGRAM>", r"line 3: malformed XML"),
    "entities": (
        '<?xml version="1.0"?>\n<!DOCTYPE p [<!ENTITY a "aaaaaaaaaa"><!ENTITY b "&a;&a;&a;&a;">]>\n'
        "<PROGRAM>&b;</PROGRAM>",
        r"line 2: refused DTDForbidden",
    ),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_a_bad_program_exits_2_with_one_line_naming_the_place(cli, tmp_path, case):
    text, pattern = BAD[case]
    (tmp_path / "p.xml").write_text(text)
    result = cli("program", "check", "p.xml")
    assert result.code == 2, result.err
    assert len(result.err.strip().splitlines()) == 1
    import re

    assert re.search(pattern, result.err), result.err
    assert "Traceback" not in result.err


def test_check_passes_a_good_program(cli, tmp_path):
    (tmp_path / "good.xml").write_text(GOOD)
    result = cli("program", "check", "good.xml")
    assert result.code == 0 and "ok" in result.out


def test_run_pauses_with_exit_3_and_train_resumes_to_the_end(cli, tmp_path, drives):
    (tmp_path / "good.xml").write_text(GOOD)
    run = cli("program", "run", "good.xml", "--world", "two-corridors", "--seed", "1", "--json")
    assert run.code == 3, run.err
    events = [json.loads(line) for line in run.out.splitlines()]
    request = next(e for e in events if e["event"] == "training_requested")
    assert (
        request["node"] == "a" and request["primitive"] == "MOVE_TO" and request["kind"] == "drive"
    )
    assert (tmp_path / ".runs" / "good.json").is_file()
    trained = cli("program", "train", "good.xml", "--node", "a", "--from", drives["near"], "--json")
    assert trained.code == 0, trained.err
    last = json.loads(trained.out.splitlines()[-1])
    assert last["event"] == "run_finished" and last["status"] == "succeeded"
    assert not (tmp_path / ".runs" / "good.json").exists()
    program = rp.load_program(tmp_path / "good.xml")
    assert (tmp_path / program.training["a"].source).is_file()
    again = cli("program", "run", "good.xml", "--world", "two-corridors", "--seed", "2")
    assert again.code == 0 and "done" in again.out


def test_train_from_a_folder_answers_every_request(cli, tmp_path, drives):
    (tmp_path / "good.xml").write_text(GOOD)
    demos = tmp_path / "demos"
    demos.mkdir()
    shutil.copy(drives["far"], demos / "a.parquet")
    result = cli("program", "run", "good.xml", "--world", "two-corridors", "--train-from", demos)
    assert result.code == 0, result.err


def test_a_failing_program_exits_1_naming_the_node(cli, tmp_path):
    (tmp_path / "f.xml").write_text(
        '<PROGRAM><BODY><NODE id="wall" primitive="MOVE_TO"><VALUE port="place">-5,5</VALUE>'
        "</NODE></BODY></PROGRAM>"
    )
    result = cli("program", "run", "f.xml", "--world", "two-corridors", "--max-seconds", "30")
    assert result.code == 1
    assert "failed at wall" in result.err


def test_run_needs_the_right_robot(cli, tmp_path):
    (tmp_path / "arm.xml").write_text(
        '<PROGRAM><BODY><NODE id="a" primitive="MOVE_ARM"/></BODY></PROGRAM>'
    )
    result = cli("program", "run", "arm.xml", "--world", "two-corridors")
    assert result.code == 2 and "needs the manipulator robot" in result.err


def test_train_names_an_unknown_node(cli, tmp_path, drives):
    (tmp_path / "good.xml").write_text(GOOD)
    result = cli("program", "train", "good.xml", "--node", "aa", "--from", drives["near"])
    assert result.code == 2 and "no node 'aa'" in result.err


def test_feedback_changes_the_cost_in_the_database(cli, tmp_path):
    shutil.copy(EXAMPLES / "kitchen.xml", tmp_path / "kitchen.xml")
    result = cli(
        "program", "feedback", "--db", "kitchen.xml", "--behavior", "GO_TO_STORE", "--penalty", "1"
    )
    assert result.code == 0, result.err
    assert json.loads(result.out)["cost"] == 2.0
    assert rp.load_database(tmp_path / "kitchen.xml").get("GO_TO_STORE").signature.cost == 2.0
    bad = cli(
        "program", "feedback", "--db", "kitchen.xml", "--behavior", "GO_TO_STOR", "--reward", "1"
    )
    assert bad.code == 2 and "did you mean GO_TO_STORE" in bad.err


# the first problem of each shared domain through the CLI (tests/programs plans every one)
SHARED = sorted(
    (domain.name, min(p.stem for p in domain.glob("*.pddl") if p.stem != "domain"))
    for domain in (PDDL.iterdir() if PDDL.is_dir() else [])
    if domain.is_dir()
)


def test_the_shared_pddl_data_is_beside_the_clone():
    assert PDDL.is_dir() and len(SHARED) >= 5, "../shared/data/pddl is missing"


@pytest.mark.parametrize(("domain", "problem"), SHARED)
def test_every_shared_problem_imports_plans_and_validates_through_the_cli(
    cli, tmp_path, domain, problem
):
    imported = cli("db", "import-pddl", PDDL / domain / "domain.pddl", "--out", "db.xml")
    assert imported.code == 0, imported.err
    result = cli("plan", "--db", "db.xml", "--problem", PDDL / domain / f"{problem}.pddl", "--json")
    assert result.code == 0, result.err
    plan = json.loads(result.out)
    assert plan["valid"] is True and plan["plan"] and plan["planner"].startswith("fast-downward")
    reference = PDDL / domain / f"{problem}.plan"
    if (
        reference.is_file()
    ):  # the reference plans are not all optimal; a satisficing plan may cost more
        stated = float(reference.read_text().split("cost =")[1].split()[0])
        assert plan["cost"] <= 1.25 * stated


def test_import_then_export_gives_a_domain_that_imports_again(cli, tmp_path):
    assert cli("db", "import-pddl", PDDL / "storage" / "domain.pddl", "--out", "db.xml").code == 0
    exported = cli("db", "export-pddl", "db.xml", "--out", "out")
    assert exported.code == 0, exported.err
    again = cli("db", "import-pddl", "out/domain.pddl", "--out", "again.xml")
    assert again.code == 0, again.err
    first, second = rp.load_database(tmp_path / "db.xml"), rp.load_database(tmp_path / "again.xml")
    assert [b.signature for b in first.behaviors.values()] == [
        b.signature for b in second.behaviors.values()
    ]


def test_plan_from_facts_and_an_unreachable_goal(cli, tmp_path):
    shutil.copy(EXAMPLES / "kitchen.xml", tmp_path / "kitchen.xml")
    ok = cli(
        "plan", "--db", "kitchen.xml", "--state", "(at office)", "--goal", "(poured)", "--json"
    )
    assert ok.code == 0, ok.err
    assert [s[0] for s in json.loads(ok.out)["plan"]][-1] == "POUR_MILK"
    # nothing puts the milk back in the fridge: no behavior's effect reaches the goal
    shutil.copy(EXAMPLES / "kitchen.xml", tmp_path / "k2.xml")
    db = rp.load_database(tmp_path / "k2.xml")
    from repertoire.programs.strips import Predicate, TypedName

    db.predicates["in-fridge"] = Predicate("in-fridge", (TypedName("?x", "item"),))
    db.write(tmp_path / "k2.xml")
    bad = cli("plan", "--db", "k2.xml", "--state", "(at office)", "--goal", "(in-fridge milk)")
    assert bad.code == 2
    assert len(bad.err.strip().splitlines()) == 1 and "(in-fridge milk)" in bad.err
    typo = cli("plan", "--db", "kitchen.xml", "--state", "(at office)", "--goal", "(pored)")
    assert typo.code == 2 and "did you mean poured" in typo.err


def test_a_malformed_pddl_domain_is_one_line(cli, tmp_path):
    (tmp_path / "d.pddl").write_text("(define (domain x) (:action a :parameters (?x) ")
    result = cli("db", "import-pddl", "d.pddl", "--out", "db.xml")
    assert result.code == 2 and len(result.err.strip().splitlines()) == 1
    assert "d.pddl" in result.err and not (tmp_path / "db.xml").exists()


def test_export_btcpp_writes_a_tree_py_trees_reads(cli, tmp_path):
    from repertoire.programs.btcpp import check_btcpp

    (tmp_path / "good.xml").write_text(GOOD)
    result = cli("program", "export-btcpp", "good.xml", "--out", "tree.xml")
    assert result.code == 0, result.err
    text = (tmp_path / "tree.xml").read_text()
    assert '<root BTCPP_format="4"' in text and "<TreeNodesModel>" in text
    assert check_btcpp(text) == []


def test_store_a_trained_behavior_under_a_new_name(cli, tmp_path, drives):
    shutil.copy(EXAMPLES / "kitchen.xml", tmp_path / "kitchen.xml")
    (tmp_path / "go.xml").write_text(
        "<PROGRAM><STATE>(at office)</STATE><BODY>"
        '<NODE id="go" behavior="GO_TO_STORE" args="office"/></BODY></PROGRAM>'
    )
    demos = tmp_path / "demos"
    demos.mkdir()
    shutil.copy(drives["far"], demos / "drive.parquet")
    run = cli(
        "program",
        "run",
        "go.xml",
        "--db",
        "kitchen.xml",
        "--world",
        "two-corridors",
        "--train-from",
        demos,
    )
    assert run.code == 0, run.err
    stored = cli(
        "program",
        "store",
        "go.xml",
        "--db",
        "kitchen.xml",
        "--node",
        "go",
        "--as",
        "GO_TO_STORE.TAUGHT",
    )
    assert stored.code == 0, stored.err
    behavior = rp.load_database(tmp_path / "kitchen.xml").get("GO_TO_STORE.TAUGHT")
    assert behavior.trained and behavior.signature.effect
    twice = cli(
        "program",
        "store",
        "go.xml",
        "--db",
        "kitchen.xml",
        "--node",
        "go",
        "--as",
        "GO_TO_STORE.TAUGHT",
    )
    assert twice.code == 2 and "exists already" in twice.err


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("--max-seconds", "0"), "--max-seconds: max_seconds must be in"),
        (("--max-seconds", "1e9"), "--max-seconds: max_seconds must be in"),
        (("--seed", "-1"), "--seed"),
        (("--world", "nowhere"), "nowhere"),
        (("--state", "(at"), "--state: state: cannot read"),
    ],
)
def test_bad_run_parameters_are_one_line_and_leave_nothing(cli, tmp_path, args, message):
    (tmp_path / "good.xml").write_text(GOOD)
    world = () if "--world" in args else ("--world", "two-corridors")
    result = cli("program", "run", "good.xml", *world, *args)
    assert result.code == 2, result.err
    assert message in result.err and len(result.err.strip().splitlines()) == 1
    assert not (tmp_path / ".runs").exists()


def test_a_stored_behavior_needs_a_proper_name(cli, tmp_path):
    shutil.copy(EXAMPLES / "kitchen.xml", tmp_path / "kitchen.xml")
    (tmp_path / "p.xml").write_text(
        '<PROGRAM><BODY><NODE id="w" primitive="WAIT"/></BODY></PROGRAM>'
    )
    result = cli("program", "store", "p.xml", "--db", "kitchen.xml", "--as", "two words")
    assert result.code == 2 and result.err.count("\n") == 1 and "--as" in result.err


def test_a_program_with_an_unsatisfiable_goal_exits_2_naming_the_node(cli, tmp_path):
    shutil.copy(EXAMPLES / "kitchen.xml", tmp_path / "kitchen.xml")
    (tmp_path / "p.xml").write_text(
        "<PROGRAM><STATE>(at office)</STATE><BODY>\n"
        '<NODE id="pour" behavior="POUR_MILK"/>\n<NODE id="again" behavior="POUR_MILK"/>\n'
        '<NEXT from="pour" to="again"/></BODY></PROGRAM>'
    )
    assert cli("program", "check", "p.xml", "--db", "kitchen.xml").code == 0
    # nobody holds the milk and no behavior fetches it once the fetching behaviors are gone
    db = rp.load_database(tmp_path / "kitchen.xml")
    for name in ("FETCH_MILK_IN_KITCHEN", "FETCH_MILK_IN_STORE"):
        del db.behaviors[name]
    db.write(tmp_path / "kitchen.xml")
    for command in (("check", "p.xml"), ("run", "p.xml", "--world", "two-corridors")):
        result = cli("program", *command, "--db", "kitchen.xml")
        assert result.code == 2, result.err
        assert len(result.err.strip().splitlines()) == 1
        assert "line 2: p/pour: unsatisfiable goal" in result.err and "(holding milk)" in result.err
