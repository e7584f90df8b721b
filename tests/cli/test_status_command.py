"""`repertoire experiment status-check` through the command line."""

import json

import pytest


def test_status_check_prints_one_json_line_of_correct_runs(cli, tmp_path):
    result = cli(
        "experiment", "status-check", "--runs", "2", "--fixture", "button", "--json",
        "--out", "out",
    )  # fmt: skip
    if result.code and "OpenGL" in result.err:
        pytest.skip(result.err)
    assert result.code == 0, result.err
    summary = json.loads(result.out.strip().splitlines()[-1])
    assert summary["runs"] == 2 and summary["taught_pauses"] == 4
    assert summary["fixture"] == "button" and 0 <= summary["correct"] <= 2
    assert (tmp_path / "out" / "report.html").is_file()


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--fixture", "lamp"], "invalid choice"),
        (["--runs", "0"], "runs must be at least 1"),
        (["--object", "rice=coffee"], "no parameter 'objects'"),
    ],
)
def test_bad_input_is_one_line_and_leaves_nothing(cli, tmp_path, args, message):
    result = cli("experiment", "status-check", "--out", "out", *args)
    assert result.code == 2
    assert len(result.err.strip().splitlines()) == 1 and message in result.err
    assert not (tmp_path / "out").exists()


def test_a_place_that_names_no_coordinates_is_refused_in_one_line(cli, tmp_path):
    (tmp_path / "go.xml").write_text(
        '<?xml version="1.0" encoding="UTF-8"?>\n<PROGRAM name="go" version="1">\n'
        '  <BODY start="go">\n    <NODE id="go" primitive="MOVE_TO">\n'
        '      <VALUE port="place">door</VALUE>\n    </NODE>\n  </BODY>\n</PROGRAM>\n'
    )
    result = cli("program", "check", "go.xml")
    assert result.code == 2
    assert len(result.err.strip().splitlines()) == 1 and "door" in result.err
