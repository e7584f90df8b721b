"""The documentation's result tables are the committed results, rendered (docs/readme_tables.py)."""

from __future__ import annotations

import importlib.util
import json
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
SPEC = importlib.util.spec_from_file_location("readme_tables", ROOT / "docs" / "readme_tables.py")
assert SPEC is not None and SPEC.loader is not None
tables = importlib.util.module_from_spec(SPEC)
SPEC.loader.exec_module(tables)


def marked_files(text: str) -> set[str]:
    return {name for m in tables.MARKER.finditer(text) for name in m["files"].split()}


def test_every_table_of_the_readme_and_results_page_matches_its_results_file():
    assert tables.stale(ROOT) == [], "run python docs/readme_tables.py --write"


def test_the_readme_and_the_results_page_show_tables_made_from_results():
    for doc in tables.DOCUMENTS:
        text = (ROOT / doc).read_text()
        assert tables.MARKER.search(text), f"{doc} has no generated table"
        # a generated table says which command, software and commit made it
        assert re.search(r"From `results/[\w.-]+\.json` \(`repertoire ", text)


def test_every_committed_results_file_says_what_made_it_and_is_shown():
    shown = set()
    for doc in tables.DOCUMENTS:
        shown |= marked_files((ROOT / doc).read_text())
    committed = sorted(ROOT.glob("results/*.json"))
    assert committed
    for path in committed:
        made = json.loads(path.read_text())["provenance"]
        assert made["software"].startswith("robot-repertoire ") and made["command"]
        assert f"results/{path.name}" in shown, f"{path.name} is in no table"


def write_results(root: Path, name: str, offset: float) -> None:
    (root / "results").mkdir(exist_ok=True)
    row = {"policy": "keep-left", "test": "t-junction (left or right)", "seeds": 1, "runs": 10}
    row |= {"runs_with_collision": 0, "turn_left": 10, "turn_right": 0, "turn_straight": 0}
    made = {"software": "robot-repertoire 0.1.0", "commit": "a" * 40, "command": "repertoire x"}
    results = {"tests": [row | {"median_offset_m": offset}], "provenance": made}
    (root / "results" / name).write_text(json.dumps(results))


def test_a_table_that_no_longer_matches_its_results_is_found_and_rewritten(tmp_path):
    write_results(tmp_path, "s2.json", 0.4)
    (tmp_path / "README.md").write_text(
        "# x\n\n<!-- table: scenario2 results/s2.json -->\n<!-- /table -->\n\ntail\n"
    )
    assert tables.stale(tmp_path) == ["README.md"]  # empty: not rendered yet
    assert tables.write(tmp_path) == ["README.md"]
    text = (tmp_path / "README.md").read_text()
    assert "| keep-left | t-junction (left or right) | 1 | 10 | 0 | 10 | 0 | 0 | 0.400 |" in text
    assert "commit aaaaaaaaaaaa)" in text and text.endswith("<!-- /table -->\n\ntail\n")
    assert tables.stale(tmp_path) == []
    write_results(tmp_path, "s2.json", 0.5)  # a new run: the table is stale
    assert tables.stale(tmp_path) == ["README.md"]


@pytest.mark.parametrize(
    ("marker", "message"),
    [
        (
            "<!-- table: scenario2 results/none.json -->",
            "results file results/none.json is missing",
        ),
        ("<!-- table: scenario9 results/s2.json -->", "unknown table kind 'scenario9'"),
        ("<!-- table: sort results/s2.json -->", "lacks the field 'summary'"),
    ],
)
def test_a_marker_naming_a_missing_file_or_an_unknown_kind_is_one_clear_error(
    tmp_path, marker, message
):
    write_results(tmp_path, "s2.json", 0.4)
    (tmp_path / "README.md").write_text(f"{marker}\n<!-- /table -->\n")
    with pytest.raises(tables.TableError, match=re.escape(message)):
        tables.stale(tmp_path)


def test_a_results_file_without_provenance_is_refused(tmp_path):
    write_results(tmp_path, "s2.json", 0.4)
    path = tmp_path / "results" / "s2.json"
    path.write_text(
        json.dumps({k: v for k, v in json.loads(path.read_text()).items() if k != "provenance"})
    )
    (tmp_path / "README.md").write_text(
        "<!-- table: scenario2 results/s2.json -->\n<!-- /table -->\n"
    )
    with pytest.raises(tables.TableError, match="has no provenance"):
        tables.stale(tmp_path)


def test_the_recognition_methods_read_as_prose():
    assert tables.method_name("svm rbf") == "SVM rbf (defaults)"
    assert tables.method_name("svm crammer-singer, vote 30/26") == "SVM Crammer-Singer, vote 30/26"
    assert tables.method_name("forest + vote") == "random forest + vote"
