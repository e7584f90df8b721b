"""Synthetic demonstrations follow the demonstration format and show exactly the known fusion."""

from __future__ import annotations

import numpy as np
import pytest

from repertoire.behaviors.controller import command_vector
from repertoire.behaviors.primitive import names as primitive_names
from repertoire.demonstration.dataset import Demonstration
from repertoire.errors import ParameterError
from repertoire.learning.fusion_estimator import FusionEstimator, weight_cosine
from repertoire.learning.synthetic import compare_methods, synthetic_demonstration
from repertoire.world.geometry import unit_rows
from repertoire.world.observation import Command


def test_columns_follow_the_demonstration_format(tmp_path):
    demo = synthetic_demonstration({"avoid": 1.0, "wander": 0.4}, 50, rng=0)
    for column in (
        "t",
        "pose.x",
        "pose.y",
        "pose.theta",
        "cmd.v",
        "cmd.omega",
        "cmd.x",
        "cmd.y",
        "vote.avoid.x",
        "vote.avoid.y",
        "active.avoid",
        "vote.wander.x",
    ):
        assert demo.has(column), column
    assert demo.primitives == ["avoid", "wander"] and demo.active("wander").all()
    np.testing.assert_array_equal(demo.poses(), 0.0)
    # cmd.x/cmd.y is what command_vector makes of (cmd.v, cmd.omega)
    directions = np.array(
        [command_vector(Command(v, w), demo.meta["heading_gain"]) for v, w in demo.commands()]
    )
    np.testing.assert_allclose(directions[:, 0], demo.column("cmd.x"), atol=1e-12)
    np.testing.assert_allclose(directions[:, 1], demo.column("cmd.y"), atol=1e-12)
    assert (demo.column("cmd.v") >= 0).all()
    back = Demonstration.read(demo.write(tmp_path / "synthetic.parquet"))
    assert back.meta["weights"] == {"avoid": 1.0, "wander": 0.4}
    np.testing.assert_array_equal(back.votes("avoid"), demo.votes("avoid"))


def test_noise_free_directions_are_exactly_the_weighted_vote():
    weights = np.array([1.0, 0.5, 0.2, 0.7])
    demo = synthetic_demonstration(weights, 200, noise=0.0, rng=1)
    assert demo.primitives == primitive_names()[:4]
    votes = np.stack([demo.votes(n) for n in demo.primitives], axis=1)
    np.testing.assert_allclose(np.linalg.norm(votes, axis=2), 1.0)
    expected = unit_rows(np.einsum("n,tnd->td", weights, votes))
    found = np.column_stack((demo.column("cmd.x"), demo.column("cmd.y")))
    np.testing.assert_allclose(found, expected, atol=1e-9)


def test_noise_is_the_heading_error_in_radians():
    demo = synthetic_demonstration([1.0, 1.0], 4000, noise=0.1, rng=2)
    votes = np.stack([demo.votes(n) for n in demo.primitives], axis=1)
    clean = unit_rows(votes.sum(axis=1))
    found = np.column_stack((demo.column("cmd.x"), demo.column("cmd.y")))
    cross = clean[:, 0] * found[:, 1] - clean[:, 1] * found[:, 0]
    error = np.arctan2(cross, np.sum(clean * found, axis=1))
    assert np.std(error) == pytest.approx(0.1, rel=0.05)


def test_ambiguity_sets_how_alike_the_votes_of_a_row_are():
    def spread(ambiguity: float) -> float:
        demo = synthetic_demonstration([1.0, 1.0, 1.0], 2000, ambiguity=ambiguity, rng=3)
        votes = np.stack([demo.votes(n) for n in demo.primitives], axis=1)
        return float(1.0 - np.linalg.norm(votes.mean(axis=1), axis=1).mean())

    assert spread(1.0) == pytest.approx(0.0, abs=1e-12)  # all votes the same direction
    assert spread(0.0) > 0.4  # independent uniform directions: short mean of three unit votes
    assert spread(1.0) < spread(0.8) < spread(0.5) < spread(0.0)


def test_bad_arguments_say_what_is_allowed():
    with pytest.raises(ParameterError, match="ambiguity must be in"):
        synthetic_demonstration([1.0, 1.0], 10, ambiguity=1.5)
    with pytest.raises(ParameterError, match="pass a mapping"):
        synthetic_demonstration(np.ones(len(primitive_names()) + 1), 10)


def test_an_ambiguous_demonstration_is_harder_to_learn_from():
    rng = np.random.default_rng(4)
    weights = {"avoid": 1.0, "attract": 0.3, "wander": 0.6, "wander-left": 0.1}
    cosines = []
    for ambiguity in (0.2, 0.95):
        demo = synthetic_demonstration(weights, 200, ambiguity=ambiguity, noise=0.1, rng=rng)
        (fit,) = FusionEstimator(random_state=0).fit([demo]).contexts_.values()
        cosines.append(weight_cosine(fit.weights, weights))
    assert cosines[0] >= 0.97 and cosines[1] < cosines[0]


def test_compare_methods_reports_every_method_for_every_size():
    rows = compare_methods(range(2, 4), n_steps=150, seeds=1, n_particles=300, seed=5)
    assert [(r["n_primitives"], r["method"]) for r in rows] == [
        (n, m) for n in (2, 3) for m in ("pf-paper", "pf-von-mises", "lsq", "nnls")
    ]
    for row in rows:
        assert 0.9 <= row["weight_cosine"] <= 1.0 + 1e-9, row
        assert 0.9 <= row["agreement"] <= 1.0 + 1e-9, row
        assert row["fit_s"] >= 0.0
    again = compare_methods(range(2, 4), n_steps=150, seeds=1, n_particles=300, seed=5)
    untimed = [[{k: v for k, v in r.items() if k != "fit_s"} for r in run] for run in (rows, again)]
    assert untimed[0] == untimed[1]  # the seed fixes everything but the timings
