"""The scripts in examples/ run as a user copies them, on small settings."""

import importlib.util
from pathlib import Path

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _main(name: str):
    spec = importlib.util.spec_from_file_location(f"example_{name}", EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.main


def test_navigation_example(tmp_path):
    summary = _main("navigation")(["--out", str(tmp_path), "--steps", "2500"])
    assert summary["demonstration"]["reached_goal"]
    assert summary["drive"]["collisions"] == 0
    assert (tmp_path / "keep-left.json").is_file() and (tmp_path / "t-junction.png").is_file()


def test_recognition_example(tmp_path):
    summary = _main("recognition")(["--out", str(tmp_path), "--train", "1"])
    recognition = summary["recognition"]
    assert recognition["frame_accuracy_final"] > 0.7
    assert recognition["sequence"][0] == "stand-still"
    assert (tmp_path / "household.xml").is_file()


def test_scenario2_example(tmp_path):
    rows = _main("scenario2")(["--out", str(tmp_path), "--runs", "1"])
    assert rows and all(r["runs"] == 1 for r in rows)
    assert (tmp_path / "report.html").is_file()


def test_pour_milk_example(tmp_path):
    summary = _main("pour_milk")(["--out", str(tmp_path)])
    first, refined = summary["first"], summary["after_penalty"]
    assert first["status"] == refined["status"] == "succeeded"
    assert first["plans"] == [["GO_TO_KITCHEN", "FETCH_MILK_IN_KITCHEN"]]
    assert first["taught"] == ["GO_TO_KITCHEN"]
    assert refined["plans"] == [["GO_TO_STORE", "FETCH_MILK_IN_STORE"]]
    assert refined["taught"] == ["GO_TO_STORE"]
    assert (tmp_path / "tree.xml").is_file()
