"""Scenario 1's demonstrations end at the goal, as the paper's did, so attract gets trained.

Each test records one demonstration of the ``scenario1`` experiment exactly as
``run_scenario`` does (same spec, same seed) and checks it with the world's grid and the goal.
"""

from __future__ import annotations

import numpy as np
import pytest

from repertoire.evaluation import metrics
from repertoire.evaluation.scenarios import record_demonstration, scenario

SCENARIO = scenario("scenario1")


@pytest.mark.parametrize("k", range(len(SCENARIO.demos)), ids=[d.label for d in SCENARIO.demos])
def test_every_demonstration_ends_at_the_goal_with_attract_trained(k: int) -> None:
    spec = SCENARIO.demos[k]
    demo = record_demonstration(spec, SCENARIO.primitives, seed=k)
    assert spec.goal is not None
    assert metrics.goal_reached(demo.poses()[-1:], spec.goal, radius=0.6)
    assert len(demo) < spec.steps  # stopped at the goal, not by the step cap
    assert metrics.collisions(demo) == 0
    attract = np.asarray(demo.column("active.attract"), dtype=bool)
    assert attract.mean() > 0.05  # a good share of rows sees the goal
    assert attract[-20:].all()  # ...and it is in view to the end


def test_every_style_is_demonstrated_once() -> None:
    assert [d.teacher for d in SCENARIO.demos] == ["keep-right", "center", "keep-left", "slalom"]
    assert all(d.world == "corridor-floor" and d.goal == (34.0, 12.5) for d in SCENARIO.demos)


def test_a_controlled_goal_test_drives_each_run_again_without_the_goal() -> None:
    from repertoire.behaviors.policy import hand_tuned_policy
    from repertoire.evaluation.scenarios import TestSpec, run_test

    spec = TestSpec(
        "goal ahead", "goal-corridor", (15.2, 2.6, 0.0), 150, runs=2, goal=(25.6, 3.0), control=True
    )
    result = run_test(hand_tuned_policy(), "hand-tuned", spec, seed=0)
    pulls = [s["goal_pull_over_control"] for s in result.scores]
    assert all(p["detected"] and p["paired"] for p in pulls)
    assert all(p["clearance_without_goal_m"] is not None for p in pulls)
    row = result.row()
    assert row["goal_seen_runs"] == 2
    assert row["median_pull_m"] == np.median([p["pull_m"] for p in pulls])
    names = [t.name for t in SCENARIO.tests if t.control]
    assert names == ["goal ahead, wide corridor"]
