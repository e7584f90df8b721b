"""Scenario 2's demonstrations: a corridor of two-corridors kept left or right, with no goal.

Each test records one demonstration exactly as ``run_scenario`` does (same spec, same seed) and
checks what the learner is given: the teacher's side in every row of the corridor, the corridor's
exit driven too, and attract never active.
"""

from __future__ import annotations

import numpy as np
import pytest

from repertoire.evaluation import metrics
from repertoire.evaluation.scenarios import record_demonstration, scenario
from repertoire.world.worlds import load_world

SCENARIO = scenario("scenario2")


@pytest.mark.parametrize("k", range(len(SCENARIO.demos)), ids=[d.label for d in SCENARIO.demos])
def test_every_demonstration_keeps_its_side_through_the_corridor_and_out(k: int) -> None:
    spec = SCENARIO.demos[k]
    demo = record_demonstration(spec, SCENARIO.primitives, seed=k)
    assert spec.goal is None and len(demo) == spec.steps  # no goal: it drives the whole time
    assert not np.asarray(demo.column("active.attract"), dtype=bool).any()
    assert metrics.collisions(demo) == 0
    poses = demo.poses()
    assert poses[-1, 0] > 15.5  # out of the corridor, in the east hall
    side = metrics.side_preference(load_world(spec.world).grid, poses)
    assert side["side"] == spec.teacher.removeprefix("keep-")


def test_one_demonstration_per_corridor_and_side() -> None:
    assert [d.label for d in SCENARIO.demos] == [
        "upper keep-left",
        "upper keep-right",
        "lower keep-left",
        "lower keep-right",
    ]
    assert {d.start[1] for d in SCENARIO.demos} == {7.75, 2.5}  # the two corridors' centres
