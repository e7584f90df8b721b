"""The recognition experiment's metrics, and a very small run of the whole report."""

import json

import numpy as np
import pytest

from repertoire.evaluation.recognition_report import boundary_errors, score


def test_boundary_error_pairs_the_same_transition():
    t = np.arange(10) * 0.5
    truth = np.array(["a"] * 4 + ["b"] * 6)
    found = np.array(["a"] * 6 + ["b"] * 4)
    errors, unmatched = boundary_errors(t, truth, found)
    assert errors == [pytest.approx(1.0)] and unmatched == 0
    errors, unmatched = boundary_errors(t, truth, np.array(["a"] * 10))
    assert errors == [] and unmatched == 1


def test_score_counts_frames_and_sequences():
    t = np.arange(6.0)
    truth = np.array(list("aabbcc"))
    s = score(t, truth, raw=np.array(list("abbbcc")), final=np.array(list("aabbcc")))
    assert s["frame_accuracy_raw"] == pytest.approx(5 / 6)
    assert s["frame_accuracy_final"] == 1.0 and s["exact_sequence"] and s["edit_distance"] == 0


def test_a_small_experiment_writes_its_report(tmp_path):
    pytest.importorskip("mujoco")
    from repertoire.evaluation.recognition_report import run_recognition

    result = run_recognition(
        tmp_path, train_per_task=1, test_per_task=1, household_tests=1, runs=1, svms=("linear",)
    )
    assert (tmp_path / "report.html").is_file() and (tmp_path / "confusion.png").is_file()
    methods = {r["method"] for r in result.rows}
    assert {"svm linear", "forest", "hmm"} <= methods
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary == json.loads((tmp_path / "results.json").read_text())  # as every experiment
    assert summary["execution"] and "door_opened" in summary


def test_a_small_widened_experiment_writes_its_per_rate_table(tmp_path):
    pytest.importorskip("mujoco")
    from repertoire.evaluation.recognition_report import run_widened

    result = run_widened(
        tmp_path,
        rates=(50.0, 400.0),
        train_per_task=1,
        household_tests=1,
        test_per_task=0,
        copies=1,
    )
    saved = json.loads((tmp_path / "results.json").read_text())
    assert saved == json.loads((tmp_path / "summary.json").read_text())
    # the vote's rows at every rate, then the diagram decoder's (beyond the paper)
    found = [(r["decoder"], r["rate_hz"]) for r in saved["per_rate"]]
    assert found == [("vote", 50.0), ("vote", 400.0), ("diagram", 50.0), ("diagram", 400.0)]
    assert saved["evaluated_on"] == "held-out" and saved["tests"] == ["household seed 100"]
    assert saved["tuned_on"]["training recordings"] == ["door seed 0", "window seed 0"]
    assert set(saved["target_met"]) == {"50 Hz", "400 Hz"} and saved["wall_time_s"]["record"] > 0
    for row in result.rows:
        assert 0.0 <= row["frame_accuracy_final"] <= 1.0 and row["demos"] == 1
    assert (tmp_path / "recordings" / "household-100-wide.parquet").is_file()  # cached
