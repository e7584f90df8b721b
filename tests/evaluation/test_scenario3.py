"""Scenario 3's middle-of-the-T tests: where they start, and that rows count the first turn."""

from __future__ import annotations

import dataclasses

import numpy as np

from repertoire.behaviors.policy import hand_tuned_policy
from repertoire.evaluation.scenarios import run_test, scenario
from repertoire.world.worlds import load_world

SCENARIO = scenario("scenario3")
MIDDLE = [t for t in SCENARIO.tests if t.name.startswith("middle of the T")]


def test_the_middle_of_the_t_tests_start_in_the_crossbar_facing_its_far_wall() -> None:
    assert {t.world for t in MIDDLE} == {"t-junction", "t-junction-mirrored"}
    for spec in MIDDLE:
        x, y, theta = spec.start
        grid = load_world(spec.world).grid
        assert abs(x - spec.junction[0]) < 0.1  # on the stem's axis
        assert 8.2 < y < 10.2  # inside the crossbar
        assert abs(theta - np.pi / 2) < 0.4  # facing (about) north
        assert bool(grid.is_free([x, y]))


def test_a_junction_row_counts_the_first_turn_of_every_run() -> None:
    spec = dataclasses.replace(MIDDLE[0], runs=2, steps=120)
    result = run_test(hand_tuned_policy(), "hand-tuned", spec, seed=0)
    assert all(s["first_turn"] in ("left", "right", "none") for s in result.scores)
    row = result.row()
    firsts = [s["first_turn"] for s in result.scores]
    assert row["first_turn_left"] == firsts.count("left")
    assert row["first_turn_right"] == firsts.count("right")
    assert row["turn_left"] + row["turn_right"] + row["turn_straight"] <= 2
