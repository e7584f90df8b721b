"""Pooling the runs of several seeds into one row per policy and test."""

from __future__ import annotations

import pytest

from repertoire.errors import ParameterError
from repertoire.evaluation import scenarios
from repertoire.evaluation.scenarios import pooled_rows, run_scenario_seeds


def _result(policy: str, test: str, turns: list[str], offsets: list[float]) -> scenarios.TestResult:
    scores = [
        {"turn": t, "median_lateral_offset_m": o, "collisions": 0} for t, o in zip(turns, offsets)
    ]
    return scenarios.TestResult(policy, test, scores)


def test_counts_add_up_and_medians_are_over_all_runs() -> None:
    seed0 = [
        _result("keep-right", "T", ["right", "right", "straight"], [-0.4, -0.5, -0.1]),
        _result("keep-left", "T", ["left"], [0.4]),
    ]
    seed1 = [_result("keep-right", "T", ["right", "right"], [-0.3, -0.6])]
    rows = pooled_rows([seed0, seed1])
    assert [(r["policy"], r["seeds"]) for r in rows] == [("keep-right", 2), ("keep-left", 1)]
    right = rows[0]
    assert right["runs"] == 5 and right["turn_right"] == 4 and right["turn_straight"] == 1
    assert right["median_offset_m"] == pytest.approx(-0.4)  # of the 5 runs, not of 2 medians
    assert right["right_of_centre"] == 5 and right["collisions"] == 0
    assert list(right)[:3] == ["policy", "test", "seeds"]


def test_no_seeds_is_a_clear_error(tmp_path) -> None:
    with pytest.raises(ParameterError, match="at least one seed"):
        run_scenario_seeds("scenario2", tmp_path, [])
