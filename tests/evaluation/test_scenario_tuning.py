"""Tuning kept apart from evaluation, held-out maps, and ablation rows of the scenarios."""

from __future__ import annotations

import dataclasses
import json

import pytest

from repertoire.behaviors.policy import hand_tuned_policy
from repertoire.errors import ParameterError
from repertoire.evaluation import scenarios
from repertoire.evaluation.scenarios import (
    HELD_OUT_SEEDS,
    TUNED_ON,
    DemoSpec,
    check_ablations,
    evaluated_on,
    map_tour_tests,
    pooled_rows,
    run_scenario,
    world_label,
)


def test_the_tuning_seeds_are_the_readmes_and_the_evaluation_seeds_are_others() -> None:
    assert TUNED_ON["scenario2"].seeds == (0, 1, 2)
    assert TUNED_ON["scenario3"].seeds == (0, 1, 5)  # seed 5 chose min_steps
    for tuning in TUNED_ON.values():
        assert not set(tuning.seeds) & set(HELD_OUT_SEEDS)
    for name in scenarios.SCENARIOS:
        assert name in TUNED_ON  # every scenario says what tuned it


def test_evaluated_on_names_the_held_out_seeds_and_worlds() -> None:
    spec = scenarios.scenario("scenario3")
    tour = scenarios.TestSpec("depot tour", "/x/maps/nav2_depot/depot.yaml", None, 10)
    got = evaluated_on(spec, [0, 6], [*spec.tests, tour])
    assert got["seeds"] == [0, 6] and got["held_out_seeds"] == [6]
    assert got["held_out_worlds"] == ["nav2_depot"]  # corridor-floor and the Ts tuned it
    assert "corridor-floor" in got["worlds"]
    assert world_label("t-junction") == "t-junction"


def test_a_missing_held_out_map_is_skipped_with_a_note() -> None:
    tests, notes = map_tour_tests(["no_such_map/none.yaml"])
    assert tests == [] and "no_such_map" in notes[0] and "skipped" in notes[0]


def test_a_found_held_out_map_gets_a_tour_from_random_starts() -> None:
    if scenarios.shared_maps() is None:
        pytest.skip("../shared/data/maps is not beside the clone")
    tests, notes = map_tour_tests(scenarios.HELD_OUT_MAPS, runs=3)
    assert not notes and len(tests) == len(scenarios.HELD_OUT_MAPS)
    assert all(t.start is None and t.runs == 3 and "held-out" in t.name for t in tests)


def test_unknown_ablations_fail_and_none_always_comes_first() -> None:
    assert check_ablations(["least-squares", "reflex-off", "least-squares"]) == [
        "none",
        "least-squares",
        "reflex-off",
    ]
    with pytest.raises(ParameterError, match="unknown ablation 'no-reflex'"):
        check_ablations(["no-reflex"])


def test_reflex_off_drives_without_the_reflex_and_leaves_the_policy_alone() -> None:
    policy = hand_tuned_policy()
    off = scenarios._ablated_policy(policy, "reflex-off")
    assert off.controller.horizon == 0.0 and policy.controller.horizon > 0.0
    assert off.contexts == policy.contexts
    assert scenarios._ablated_policy(policy, "coverage-off") is policy


def test_pooled_rows_keep_ablations_apart() -> None:
    def result(ablation: str, turn: str) -> scenarios.TestResult:
        return scenarios.TestResult("p", "T", [{"turn": turn}], ablation=ablation)

    rows = pooled_rows([[result("none", "right"), result("reflex-off", "left")]])
    assert [(r["ablation"], r["turn_right"], r["turn_left"]) for r in rows] == [
        ("none", 1, 0),
        ("reflex-off", 0, 1),
    ]
    assert list(rows[0])[:4] == ["ablation", "policy", "test", "seeds"]


def test_a_scenario_run_records_tuning_evaluation_and_one_row_per_ablation(tmp_path) -> None:
    base = scenarios.scenario("scenario2")
    tiny = dataclasses.replace(
        base,
        demos=(
            DemoSpec("lower keep-right", "keep-right", "two-corridors", (4.0, 2.5, 0.0), None, 150),
        ),
        tests=(
            scenarios.TestSpec(
                "t-junction (left or right)", "t-junction", (8.0, 1.5, 1.5708), 40, runs=1
            ),
        ),
        map_tours=("no_such_map/none.yaml",),
    )
    result = run_scenario(
        tiny, tmp_path, seed=5, ablations=["reflex-off", "least-squares"], held_out_maps=True
    )
    saved = json.loads((tmp_path / "results.json").read_text())
    assert saved["tuned_on"]["seeds"] == [0, 1, 2]
    assert saved["evaluated_on"]["held_out_seeds"] == [5]
    assert saved["ablations"] == ["none", "reflex-off", "least-squares"]
    assert [r["ablation"] for r in saved["tests"]] == ["none", "reflex-off", "least-squares"]
    assert {r["ablation"] for r in saved["training"]} == {"none", "reflex-off", "least-squares"}
    assert "no_such_map" in saved["notes"][0]
    assert (tmp_path / "policies" / "least-squares" / "lower-keep-right.json").is_file()
    assert result.policies["lower keep-right"].metadata["method"] == "pf"
    assert "ablation" in (tmp_path / "report.html").read_text()


def test_without_ablations_the_rows_have_no_ablation_column(tmp_path) -> None:
    base = scenarios.scenario("scenario2")
    tiny = dataclasses.replace(
        base,
        demos=(
            DemoSpec("lower keep-right", "keep-right", "two-corridors", (4.0, 2.5, 0.0), None, 120),
        ),
        tests=(
            scenarios.TestSpec(
                "t-junction (left or right)", "t-junction", (8.0, 1.5, 1.5708), 20, runs=1
            ),
        ),
        map_tours=(),
    )
    result = run_scenario(tiny, tmp_path, seed=0)
    assert "ablation" not in result.rows[0]
    saved = json.loads((tmp_path / "results.json").read_text())
    assert saved["evaluated_on"]["held_out_seeds"] == []  # seed 0 tuned scenario 2
    assert saved["ablations"] == ["none"] and saved["notes"] == []


def test_the_experiment_command_takes_a_list_of_ablations_and_held_out_maps() -> None:
    from repertoire.cli.parser import build_parser

    parser = build_parser()
    args = parser.parse_args(
        ["experiment", "scenario2", "--ablation", "reflex-off,least-squares", "--held-out-maps"]
    )
    assert args.ablations == ["reflex-off", "least-squares"] and args.held_out_maps is True
    plain = parser.parse_args(["experiment", "scenario2"])
    assert not hasattr(plain, "ablations") and not hasattr(plain, "held_out_maps")
    with pytest.raises(SystemExit):
        parser.parse_args(["experiment", "scenario2", "--ablation", "reflex-of"])


def test_run_experiment_refuses_an_unknown_ablation_before_any_work(tmp_path) -> None:
    from repertoire import api

    with pytest.raises(ParameterError, match="unknown ablation"):
        api.run_experiment("scenario2", tmp_path / "x", ablations=["none", "planner"])
    assert not (tmp_path / "x").exists()
