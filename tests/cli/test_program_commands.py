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
