"""FusionPolicy: weights per context, coverage, fusion of votes, and the hand-tuned policy."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from repertoire.behaviors.policy import FusionPolicy, hand_tuned_policy
from repertoire.behaviors.primitive import make
from repertoire.errors import PolicyError
from repertoire.world.observation import Blob, Command

THREE = ["avoid", "attract", "wander"]


def three_policy() -> FusionPolicy:
    """avoid/attract/wander with a default and one listed context."""
    return FusionPolicy(
        [make(n) for n in THREE],
        contexts={frozenset({"avoid", "attract"}): {"avoid": 2.0, "attract": 0.5, "wander": 9.0}},
        default={"avoid": 1.0, "attract": 3.0},  # no wander: it weighs 0 by default
    )


VOTES = np.array([[-1.0, 0.0], [0.0, 1.0], [0.6, 0.8]])


# -- fusion arithmetic ---------------------------------------------------------------------------
def covered_policy(margin: float | None = math.radians(20.0)) -> FusionPolicy:
    """three_policy whose listed context saw avoid's vote only straight behind (+-10 deg)."""
    policy = three_policy()
    return FusionPolicy(
        policy.primitives,
        contexts=policy.contexts,
        default=policy.default,
        coverage={frozenset({"avoid", "attract"}): {"avoid": (math.pi, math.radians(10.0))}},
        coverage_margin=margin,
    )


@pytest.mark.parametrize(
    "bearing, listed",
    [(180.0, True), (155.0, True), (145.0, False), (-150.0, True), (-140.0, False), (0.0, False)],
)
def test_a_vote_outside_its_demonstrated_cone_gets_the_default_weights(bearing, listed):
    policy = covered_policy()
    votes = VOTES.copy()
    votes[0] = [math.cos(math.radians(bearing)), math.sin(math.radians(bearing))]
    active = np.array([True, True, False])
    weights = [2.0, 0.5] if listed else [1.0, 3.0]  # the context's own, or the default
    np.testing.assert_allclose(
        policy.fuse_votes(active, votes), weights[0] * votes[0] + weights[1] * votes[1]
    )
    table = policy.weights_table(np.stack([active, active]), np.stack([VOTES, votes]))
    np.testing.assert_allclose(table, [[2.0, 0.5, 0.0], [*weights, 0.0]])


def test_coverage_ignores_votes_without_direction_and_can_be_switched_off():
    votes = VOTES.copy()
    votes[0] = [0.0, 0.0]  # a slack spring points nowhere
    active = np.array([True, True, False])
    np.testing.assert_allclose(covered_policy().fuse_votes(active, votes), 0.5 * votes[1])
    votes[0] = [1.0, 0.0]  # far outside, but no margin: own weights
    np.testing.assert_allclose(
        covered_policy(None).fuse_votes(active, votes), 2.0 * votes[0] + 0.5 * votes[1]
    )


def test_coverage_round_trips_through_the_file(tmp_path):
    policy = covered_policy()
    loaded = FusionPolicy.load(policy.save(tmp_path / "p.json"))
    assert loaded.coverage_margin == pytest.approx(policy.coverage_margin)
    cone = loaded.coverage[frozenset({"avoid", "attract"})]["avoid"]
    assert cone == pytest.approx((math.pi, math.radians(10.0)))
    raw = json.loads((tmp_path / "p.json").read_text())
    assert raw["coverage"] == {"margin_deg": 20.0}
    assert raw["contexts"][0]["votes"] == {"avoid": {"bearing_deg": 180.0, "half_width_deg": 10.0}}


def test_default_weights_apply_to_unlisted_contexts():
    policy = three_policy()
    fused = policy.fuse_votes(np.array([True, True, True]), VOTES)
    np.testing.assert_allclose(fused, 1.0 * VOTES[0] + 3.0 * VOTES[1] + 0.0 * VOTES[2])


def test_listed_context_overrides_the_default():
    policy = three_policy()
    fused = policy.fuse_votes(np.array([True, True, False]), VOTES)
    np.testing.assert_allclose(fused, 2.0 * VOTES[0] + 0.5 * VOTES[1])


def test_inactive_primitives_never_count_even_with_a_weight():
    policy = three_policy()
    np.testing.assert_allclose(policy.weights_for({"avoid", "attract"}), [2.0, 0.5, 0.0])
    np.testing.assert_allclose(policy.weights_for({"attract"}), [0.0, 3.0, 0.0])
    np.testing.assert_allclose(policy.weights_for(set()), [0.0, 0.0, 0.0])
    fused = policy.fuse_votes(np.array([False, True, False]), VOTES)
    np.testing.assert_allclose(fused, 3.0 * VOTES[1])


def test_context_is_the_set_of_active_names():
    assert three_policy().context([True, False, True]) == frozenset({"avoid", "wander"})


def test_fuse_sums_the_weighted_votes_of_a_real_observation(scenes):
    policy = three_policy()
    obs = scenes.observe(scenes.corridor(0.5, 1.0), blobs=[Blob("green", 0.3, 4.0)])
    active, votes = policy.evaluate(obs)
    assert active.shape == (3,) and votes.shape == (3, 2)
    assert active.tolist() == [True, True, True]
    np.testing.assert_allclose(policy.fuse(obs), 1.0 * votes[0] + 3.0 * votes[1])


def test_uniform_gives_every_primitive_the_same_default_weight():
    policy = FusionPolicy.uniform(THREE, weight=0.5)
    assert policy.names == THREE
    assert policy.default == {"avoid": 0.5, "attract": 0.5, "wander": 0.5}
    assert policy.contexts == {}


def test_a_policy_is_a_command_source(scenes):
    policy = hand_tuned_policy()
    obs = scenes.observe(scenes.corridor(1.0, 1.0))
    assert policy(obs) == policy.command(obs)
    assert isinstance(policy(obs), Command)
    assert policy.reset(seed=3) is None


# -- the hand-tuned demo policy ------------------------------------------------------------------
def test_hand_tuned_policy_drives_forward_and_a_little_right_in_a_corridor(scenes):
    policy = hand_tuned_policy()
    centred = policy(scenes.observe(scenes.corridor(1.0, 1.0)))
    assert centred.v > 0.3
    assert -1.0 < centred.omega < 0.0


def test_hand_tuned_policy_turns_away_from_a_close_right_wall(scenes):
    policy = hand_tuned_policy()
    close = policy(scenes.observe(scenes.corridor(left=1.6, right=0.4)))
    assert close.omega > 0.0


def test_hand_tuned_policy_heads_for_a_visible_goal(scenes):
    policy = hand_tuned_policy()
    command = policy(scenes.observe(scenes.corridor(1.0, 1.0), blobs=[Blob("green", 0.4, 3.0)]))
    assert command.omega > 0.0
    assert command.v > 0.2


# -- building a policy in code ------------------------------------------------------------------
def test_building_an_inconsistent_policy_in_code_fails_early():
    with pytest.raises(PolicyError, match="attract"):
        FusionPolicy([make("avoid")], default={"attract": 1.0})
    with pytest.raises(PolicyError, match="attract"):
        FusionPolicy([make("avoid")], contexts={frozenset({"attract"}): {}})
