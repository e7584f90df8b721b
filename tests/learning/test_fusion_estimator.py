"""The fusion estimator recovers known weights, from synthetic votes and from a simulated robot."""

from __future__ import annotations

import dataclasses
import itertools
import json
import logging
import pickle

import numpy as np
import pytest
import sklearn.exceptions
from fusion_data import WEIGHTS, arrays
from sklearn.base import clone
from sklearn.utils.estimator_checks import (
    check_do_not_raise_errors_in_init_or_set_params,
    check_estimator_cloneable,
    check_estimator_repr,
    check_estimators_unfitted,
    check_get_params_invariance,
    check_no_attributes_set_in_init,
    check_parameters_default_constructible,
    check_set_params,
)
from sklearn.utils.validation import check_is_fitted

from repertoire.behaviors.policy import HAND_TUNED_PARAMS, FusionPolicy
from repertoire.behaviors.primitive import make
from repertoire.demonstration.dataset import Demonstration
from repertoire.demonstration.record import NavLog, Recorder
from repertoire.demonstration.teachers import make_teacher
from repertoire.errors import DemonstrationError, NotFittedError, ParameterError, RepertoireError
from repertoire.learning.coverage import COVERAGE_MARGIN
from repertoire.learning.fusion_estimator import FusionEstimator, weight_cosine
from repertoire.learning.synthetic import (
    demonstration_from_votes,
    synthetic_demonstration,
)
from repertoire.world.mobile import DiffDriveRobot
from repertoire.world.worlds import load_world


def only_context(estimator: FusionEstimator) -> dict[str, float]:
    """The weights of a fit that saw a single context."""
    (fit,) = estimator.contexts_.values()
    return fit.weights


# -- the estimator on synthetic data -------------------------------------------------------------
@pytest.mark.parametrize("likelihood", ["paper", "von-mises"])
def test_fit_recovers_weights_and_predicts_held_out_headings(synthetic, likelihood):
    train, held_out = synthetic
    estimator = FusionEstimator(likelihood=likelihood, random_state=0).fit([train])
    weights = only_context(estimator)
    assert weight_cosine(weights, WEIGHTS) >= 0.95
    assert sum(weights.values()) == pytest.approx(3.0)  # mean-one scale
    assert estimator.score(held_out) >= 0.97
    predicted = estimator.predict(held_out)
    assert predicted.shape == (300, 2)
    np.testing.assert_allclose(np.linalg.norm(predicted, axis=1), 1.0)
    (posterior,) = estimator.posterior_.values()
    assert posterior.estimates.shape == (300, 3) and posterior.row.tolist() == list(range(300))


def test_random_state_makes_fit_deterministic(synthetic):
    fits = [
        only_context(FusionEstimator(random_state=seed).fit([synthetic[0]]))
        for seed in (11, 11, 12)
    ]
    assert fits[0] == fits[1]
    assert fits[0] != fits[2]


# -- the scikit-learn contract -------------------------------------------------------------------
@pytest.mark.parametrize(
    "check",
    [
        check_no_attributes_set_in_init,
        check_get_params_invariance,
        check_set_params,
        check_parameters_default_constructible,
        check_estimators_unfitted,
        check_estimator_repr,
        check_estimator_cloneable,
        check_do_not_raise_errors_in_init_or_set_params,
    ],
    ids=lambda check: check.__name__,
)
def test_scikit_learn_checks_that_need_no_array_data_pass(check):
    check("FusionEstimator", FusionEstimator())


def test_params_follow_scikit_learn_conventions(synthetic):
    estimator = FusionEstimator(n_particles=200, method="nnls")
    assert estimator.get_params()["n_particles"] == 200
    assert estimator.set_params(method="pf", diffusion=0.05) is estimator
    assert estimator.get_params()["diffusion"] == 0.05
    assert repr(estimator) == "FusionEstimator(diffusion=0.05, n_particles=200)"
    assert not hasattr(estimator, "policy_")  # nothing learned before fit
    with pytest.raises(ValueError, match="Invalid parameter 'particles'"):
        estimator.set_params(particles=10)
    for bad in (
        {"method": "ransac"},
        {"n_particles": 0},
        {"diffusion": -1.0},
        {"min_samples": 2.5},
        {"outlier": float("nan")},
        {"sweeps": 0},
    ):
        with pytest.raises(ParameterError, match=next(iter(bad))):
            FusionEstimator(**bad).fit([synthetic[0]])


def test_an_unfitted_estimator_raises_not_fitted_error_in_one_line(synthetic):
    for use in (FusionEstimator().predict, FusionEstimator().score):
        with pytest.raises(sklearn.exceptions.NotFittedError, match="call fit") as error:
            use(synthetic[1])
        assert isinstance(error.value, NotFittedError)
        assert isinstance(error.value, RepertoireError) and "\n" not in str(error.value)  # CLI


def test_fit_leaves_its_parameters_alone_and_clones_and_pickles(synthetic):
    estimator = FusionEstimator(n_particles=200, random_state=0)
    before = estimator.get_params()
    estimator.fit(synthetic[0])
    assert estimator.get_params() == before
    check_is_fitted(estimator)
    fresh = clone(estimator)
    assert fresh.get_params() == before and not hasattr(fresh, "policy_")
    back = pickle.loads(pickle.dumps(estimator))
    np.testing.assert_array_equal(back.predict(synthetic[1]), estimator.predict(synthetic[1]))


def test_fit_predict_and_score_take_one_demonstration_or_a_sequence(synthetic):
    train, held_out = synthetic
    one = FusionEstimator(n_particles=200, random_state=0).fit(train)
    listed = FusionEstimator(n_particles=200, random_state=0).fit([train])
    assert one.policy_.contexts == listed.policy_.contexts
    both = one.predict((train, held_out))
    np.testing.assert_array_equal(
        both, np.concatenate([one.predict(train), one.predict([held_out])])
    )
    assert one.score(held_out) == one.score([held_out])
    # one score over all the rows: a row-weighted mean of the per-demonstration scores
    short = Demonstration(held_out.table.slice(0, 100), dict(held_out.meta))
    expected = (300 * one.score(train) + 100 * one.score(short)) / 400
    assert one.score([train, short]) == pytest.approx(expected, rel=1e-12)
    with pytest.raises(DemonstrationError, match="expected demonstrations, got a ndarray"):
        one.predict(np.zeros((3, 2)))


# -- contexts, confidence and the policy's metadata ----------------------------------------------
def two_context_demo(rows: int = 400, seed: int = 0, split: float = 0.5) -> Demonstration:
    """avoid and wander always active; attract active after the first ``split`` of the rows
    (a second context)."""
    rng = np.random.default_rng(seed)
    angle = rng.uniform(-np.pi, np.pi, (rows, 1)) + 0.6 * rng.uniform(-np.pi, np.pi, (rows, 3))
    votes = np.stack((np.cos(angle), np.sin(angle)), axis=-1)
    active = np.ones((rows, 3), dtype=bool)
    active[: int(rows * split), 2] = False
    votes[~active] = 0.0
    first, second = np.array([1.0, 0.5, 0.0]), np.array([0.3, 0.3, 1.0])
    weights = np.where(active[:, 2:], second, first)
    targets = np.einsum("tn,tnd->td", weights, votes)
    return demonstration_from_votes(votes, targets, ["avoid", "wander", "attract"], active=active)


def test_each_context_gets_its_own_weights_and_unseen_ones_a_default():
    demo = two_context_demo()
    estimator = FusionEstimator(random_state=0).fit([demo])
    policy = estimator.policy_
    two, three = frozenset({"avoid", "wander"}), frozenset({"avoid", "wander", "attract"})
    assert set(estimator.contexts_) == set(policy.contexts) == {two, three}
    assert weight_cosine(policy.contexts[two], {"avoid": 1.0, "wander": 0.5}) >= 0.97
    assert (
        weight_cosine(policy.contexts[three], {"avoid": 0.3, "wander": 0.3, "attract": 1.0}) >= 0.97
    )
    # default: sample-weighted mean weight over the contexts where each primitive was active
    fits = estimator.contexts_
    expected = (
        fits[two].weights["avoid"] * fits[two].n_samples
        + fits[three].weights["avoid"] * fits[three].n_samples
    ) / 400
    assert policy.default["avoid"] == pytest.approx(expected)
    assert policy.default["attract"] == pytest.approx(fits[three].weights["attract"])
    assert estimator.score(two_context_demo(seed=1)) >= 0.97


def test_metadata_says_how_and_from_what_the_policy_was_learned(synthetic):
    estimator = FusionEstimator(random_state=0, min_samples=50).fit([synthetic[0]])
    meta = estimator.policy_.metadata
    assert meta["method"] == "pf" and meta["params"]["likelihood"] == "von-mises"
    (context,) = meta["contexts"]
    assert context["active"] == list(WEIGHTS) and context["n_samples"] == 300
    assert set(context["spread"]) == set(WEIGHTS) and context["agreement"] > 0.97
    assert context["low_confidence"] is False
    (source,) = meta["demonstrations"]
    assert source["teacher"] == "synthetic" and source["rows"] == 300
    assert meta["software"].startswith("robot-repertoire")
    json.dumps(meta, allow_nan=False)


def test_a_context_with_few_rows_is_kept_but_flagged_low_confidence():
    demo = two_context_demo()
    few = FusionEstimator(random_state=0, min_samples=250).fit([demo])
    assert all(fit.low_confidence for fit in few.contexts_.values())
    assert all(c["low_confidence"] for c in few.policy_.metadata["contexts"])
    assert np.isfinite(list(few.policy_.default.values())).all()


def test_the_policy_gives_a_low_confidence_context_the_default_weights():
    demo = two_context_demo(split=0.9)
    small, large = frozenset({"avoid", "wander", "attract"}), frozenset({"avoid", "wander"})
    estimator = FusionEstimator(random_state=0, min_samples=50).fit([demo])
    policy = estimator.policy_
    assert (
        estimator.contexts_[small].low_confidence and not estimator.contexts_[large].low_confidence
    )
    assert policy.contexts[small] == {name: policy.default[name] for name in small}
    assert policy.contexts[small] != estimator.contexts_[small].weights  # its own estimate is kept
    assert policy.contexts[large] == estimator.contexts_[large].weights


def alternating_demo(rows: int = 400, seed: int = 0, block: int = 50) -> Demonstration:
    """Like ``two_context_demo``, but attract switches on and off every ``block`` rows, so
    each context recurs in several segments, with the same true weights each time."""
    rng = np.random.default_rng(seed)
    angle = rng.uniform(-np.pi, np.pi, (rows, 1)) + 0.6 * rng.uniform(-np.pi, np.pi, (rows, 3))
    votes = np.stack((np.cos(angle), np.sin(angle)), axis=-1)
    active = np.ones((rows, 3), dtype=bool)
    active[:, 2] = (np.arange(rows) // block) % 2 == 1
    votes[~active] = 0.0
    weights = np.where(active[:, 2:], np.array([0.3, 0.3, 1.0]), np.array([1.0, 0.5, 0.0]))
    targets = np.einsum("tn,tnd->td", weights, votes)
    return demonstration_from_votes(votes, targets, ["avoid", "wander", "attract"], active=active)


def test_weights_that_carry_to_the_contexts_other_segments_are_kept():
    estimator = FusionEstimator(random_state=0).fit([alternating_demo()])
    for context, fit in estimator.contexts_.items():
        assert fit.holdout_agreement is not None and fit.holdout_agreement > 0.97
        assert fit.holdout_agreement > fit.pooled_holdout_agreement
        assert not fit.uses_default
        assert estimator.policy_.contexts[context] == fit.weights
    meta = estimator.policy_.metadata["contexts"]
    assert all(c["uses_default"] is False and c["holdout_agreement"] > 0.97 for c in meta)


def test_the_margin_decides_when_a_context_is_pooled_and_none_skips_the_check():
    demo = alternating_demo()
    pooled = FusionEstimator(random_state=0, holdout_margin=-2.0).fit([demo])
    assert all(fit.pooled and fit.uses_default for fit in pooled.contexts_.values())
    policy = pooled.policy_
    assert all(
        weights == {n: policy.default[n] for n in context}
        for context, weights in policy.contexts.items()
    )
    unchecked = FusionEstimator(random_state=0, holdout_margin=None).fit([demo])
    assert all(
        fit.holdout_agreement is None and not fit.pooled for fit in unchecked.contexts_.values()
    )
    with pytest.raises(ParameterError, match="holdout_margin"):
        FusionEstimator(holdout_margin="wide").fit([demo])


def test_stopped_rows_are_dropped_and_logged(synthetic, caplog):
    votes, targets = arrays(synthetic[0])
    targets[:40] = 0.0  # a zero direction is written as a stopped row, cmd.v = cmd.omega = 0
    demo = demonstration_from_votes(votes, targets, list(WEIGHTS))
    assert (demo.column("cmd.v")[:40] == 0).all() and (demo.column("cmd.omega")[:40] == 0).all()
    with caplog.at_level(logging.INFO, logger="repertoire.learning.fusion_estimator"):
        estimator = FusionEstimator(random_state=0).fit([demo])
    assert "dropping 40 of 300 rows where the robot stood still" in caplog.text
    (fit,) = estimator.contexts_.values()
    assert fit.n_samples == 260


def test_a_primitive_never_active_is_warned_about_and_weighs_one(synthetic, caplog):
    votes, targets = arrays(synthetic[0])
    active = np.ones((300, 4), dtype=bool)
    active[:, 3] = False
    votes = np.concatenate((votes, np.zeros((300, 1, 2))), axis=1)
    demo = demonstration_from_votes(votes, targets, [*WEIGHTS, "sonar-avoid"], active=active)
    with caplog.at_level(logging.WARNING):
        estimator = FusionEstimator(random_state=0).fit([demo])
    assert "'sonar-avoid' was never active" in caplog.text
    assert estimator.policy_.default["sonar-avoid"] == 1.0


# -- bad input -----------------------------------------------------------------------------------
def test_a_requested_primitive_without_columns_names_the_column(synthetic):
    with pytest.raises(
        DemonstrationError,
        match=r"no column 'vote\.sonar-avoid\.x'.*record the "
        r"demonstration with 'sonar-avoid' in the repertoire",
    ):
        FusionEstimator(primitives=["avoid", "sonar-avoid"]).fit([synthetic[0]])
    other = synthetic_demonstration({"avoid": 1.0, "wander": 1.0}, 50, rng=1)
    with pytest.raises(DemonstrationError, match="'vote.attract.x'"):
        FusionEstimator().fit([synthetic[0], other])  # primitives come from the first demo


def test_single_row_and_empty_input_are_errors(synthetic):
    one = synthetic_demonstration(WEIGHTS, 1, rng=0)
    with pytest.raises(DemonstrationError, match="has 1 rows, at least 2 needed"):
        FusionEstimator().fit([one])
    with pytest.raises(DemonstrationError, match="no demonstrations given"):
        FusionEstimator().fit([])


def test_a_nan_names_the_column(synthetic):
    _, targets = arrays(synthetic[0])
    targets[17, 0] = np.nan
    table = synthetic[0].table
    bad = Demonstration(
        table.set_column(table.column_names.index("cmd.x"), "cmd.x", [targets[:, 0]]),
        dict(synthetic[0].meta),
    )
    with pytest.raises(DemonstrationError, match="'cmd.x' holds a non-finite value at row 17"):
        FusionEstimator().fit([bad])


def test_nothing_usable_is_an_error_not_a_nan_policy(synthetic):
    votes, targets = arrays(synthetic[0])
    stopped = demonstration_from_votes(votes, np.zeros_like(targets), list(WEIGHTS))
    with pytest.raises(DemonstrationError, match="no usable rows"):
        FusionEstimator().fit([stopped])
    idle = demonstration_from_votes(
        votes, targets, list(WEIGHTS), active=np.zeros((300, 3), dtype=bool)
    )
    with pytest.raises(DemonstrationError, match="no primitive was active"):
        FusionEstimator().fit([idle])


def test_demonstrations_recorded_with_different_parameters_are_refused(synthetic):
    meta = dict(synthetic[1].meta)
    meta["primitives"] = [{"name": "avoid", "params": {"distance": 0.5}}]
    changed = Demonstration(synthetic[1].table, meta)
    with pytest.raises(DemonstrationError, match="different parameters"):
        FusionEstimator().fit([synthetic[0], changed])


# -- the real thing: a robot driven by a known policy ---------------------------------------------
KNOWN_WEIGHTS = {
    "avoid": 2.0,
    "wander": 2.0,
    "wall-attract-right": 0.6,
    "attract": 2.0,
    "sonar-avoid": 0.5,
}
GOAL_IN_VIEW = KNOWN_WEIGHTS | {"attract": 4.0, "wall-attract-right": 0.2}


def known_policy() -> FusionPolicy:
    """Keep right, and head harder for the goal once it is seen (a context of its own)."""
    primitives = [make(name, **HAND_TUNED_PARAMS.get(name, {})) for name in KNOWN_WEIGHTS]
    others = [name for name in KNOWN_WEIGHTS if name != "attract"]
    contexts = {
        frozenset(subset) | {"attract"}: GOAL_IN_VIEW
        for size in range(len(others) + 1)
        for subset in itertools.combinations(others, size)
    }
    return FusionPolicy(primitives, contexts=contexts, default=dict(KNOWN_WEIGHTS))


def record(policy_path, world: str, seed: int, steps: int = 1500) -> Demonstration:
    """A noise-free demonstration driven by the policy file, from the world's start moved by a
    seeded jitter, so that the run sees the goal (contexts with attract) in training too."""
    policy = FusionPolicy.load(policy_path)
    built = load_world(world)
    rng = np.random.default_rng(seed)
    start = built.start + rng.uniform(-1.0, 1.0, 3) * (0.3, 0.3, 0.2)
    robot = DiffDriveRobot(built, sensor_noise=0.0)
    run = Recorder(robot, NavLog(policy.primitives)).record(
        make_teacher(f"fusion:{policy_path}"), steps=steps, seed=seed, start=start
    )
    return run.demonstration


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    """The known policy's file, training demonstrations in two worlds, and fresh ones."""
    path = known_policy().save(tmp_path_factory.mktemp("known") / "known.json")
    # two-corridors seeds 2 and 3 reach the goal (seed 1 circles the west hall): attract contexts
    train = [record(path, "corridor-floor", seed=1), record(path, "two-corridors", seed=2)]
    fresh = [record(path, "corridor-floor", seed=2), record(path, "two-corridors", seed=3)]
    return FusionPolicy.load(path), train, fresh


@pytest.fixture(scope="module")
def learned(recorded):
    """The estimator fitted to the training demonstrations."""
    _, train, _ = recorded
    return FusionEstimator(random_state=0).fit(train)


def test_learned_policy_agrees_with_the_teacher_on_fresh_demonstrations(recorded, learned):
    _, _, fresh = recorded
    for demo in fresh:
        assert learned.score(demo) >= 0.97, demo.meta["world"]


def test_learned_weights_point_like_the_known_ones_in_every_confident_context(recorded, learned):
    known, _, _ = recorded
    confident = {c: f for c, f in learned.contexts_.items() if f.n_samples >= learned.min_samples}
    assert len(confident) >= 3  # wall following, near obstacles, goal in view
    assert any("attract" in c for c in confident)
    for context, fit in confident.items():
        truth = dict(zip(known.names, known.weights_for(context), strict=True))
        truth = {name: truth[name] for name in context}
        assert weight_cosine(fit.weights, truth) >= 0.9, sorted(context)


def test_the_learned_policy_keeps_the_recorded_primitives_and_drives(recorded, learned, tmp_path):
    known, _, _ = recorded
    policy = learned.policy_
    assert policy.names == known.names  # the repertoire the demonstrations recorded
    assert policy.primitives[0].params() == known.primitives[0].params()  # as the metadata says
    back = FusionPolicy.load(policy.save(tmp_path / "learned.json"))
    assert back.contexts == policy.contexts and back.default == policy.default
    assert back.metadata["demonstrations"][0]["world"] == "corridor-floor"
    robot = DiffDriveRobot(load_world("two-corridors"), sensor_noise=0.0)
    command = back(robot.reset(seed=2, start="random"))
    assert np.isfinite(command).all() and command.v > 0
    run = Recorder(robot, NavLog(back.primitives)).record(back, steps=600, seed=2, start="random")
    assert run.collisions == 0 and run.reached_goal


def test_fit_reports_progress_once_per_context(recorded):
    _, train, _ = recorded
    calls = []
    estimator = FusionEstimator(n_particles=200, random_state=0).fit(
        train, progress=lambda done, total: calls.append((done, total))
    )
    total = calls[-1][1]
    assert calls == [(k, total) for k in range(1, total + 1)]
    assert total >= len(estimator.contexts_)


def test_the_policy_drives_a_context_with_its_weights_only_where_its_votes_were_shown():
    # avoid votes only from behind-left (150..170 deg) in training; the teacher fuses 3:1
    rng = np.random.default_rng(4)
    bearing = np.radians(rng.uniform(150.0, 170.0, 300))
    votes = np.zeros((300, 2, 2))
    votes[:, 0] = np.column_stack((np.cos(bearing), np.sin(bearing)))
    votes[:, 1] = [1.0, 0.0]  # wander: straight ahead
    truth = np.array([3.0, 1.0])
    demo = demonstration_from_votes(
        votes, np.einsum("n,tnk->tk", truth, votes), ["avoid", "wander"]
    )
    estimator = FusionEstimator(random_state=0).fit([demo])  # on by default
    policy = estimator.policy_
    context = frozenset({"avoid", "wander"})
    centre, half = policy.coverage[context]["avoid"]
    assert centre - half <= bearing.min() + 1e-9 and bearing.max() <= centre + half + 1e-9
    assert np.degrees(half) < 12.0  # and no wider than needed
    assert policy.coverage[context]["wander"] == pytest.approx((0.0, 0.0))
    assert policy.coverage_margin == pytest.approx(np.radians(20.0))
    assert estimator.score(demo) > 0.99  # every training row is covered
    # one context, so its weights are the default; give the default other weights to tell
    policy = dataclasses.replace(policy, default={"avoid": 1.0, "wander": 1.0})
    active = np.array([True, True])
    inside = np.array([[-0.94, 0.34], [1.0, 0.0]])  # avoid at 160 deg: as shown
    np.testing.assert_allclose(
        policy.fuse_votes(active, inside), policy.weights_for(context) @ inside
    )
    outside = np.array([[0.0, -1.0], [1.0, 0.0]])  # avoid from the right: unseen
    np.testing.assert_allclose(policy.fuse_votes(active, outside), [1.0, -1.0])
    assert policy.coverage_margin == COVERAGE_MARGIN
    off = FusionEstimator(random_state=0, coverage_margin=None).fit([demo]).policy_
    assert off.coverage == {} and off.coverage_margin is None
    np.testing.assert_allclose(off.fuse_votes(active, outside), off.weights_for(context) @ outside)
    with pytest.raises(ParameterError, match="coverage_margin"):
        FusionEstimator(coverage_margin=4.0).fit([demo])


def test_coverage_leaves_contexts_that_see_the_goal_unchecked_by_default():
    # a teacher heading for the goal keeps it ahead, and the wall beside it is wherever the goal
    # happened to be seen: a goal seen elsewhere must still get the context's attract weight
    rng = np.random.default_rng(5)
    bearing = np.radians(rng.uniform(-10.0, 10.0, 300))
    votes = np.zeros((300, 2, 2))
    votes[:, 0] = np.column_stack((np.cos(bearing), np.sin(bearing)))  # attract: the goal
    votes[:, 1] = [0.0, -1.0]  # wall-attract: right
    demo = demonstration_from_votes(
        votes, np.einsum("n,tnk->tk", [3.0, 1.0], votes), ["attract", "wall-attract"]
    )
    context = frozenset({"attract", "wall-attract"})
    policy = FusionEstimator(random_state=0).fit([demo]).policy_
    assert context not in policy.coverage and policy.coverage_margin == COVERAGE_MARGIN
    checked = FusionEstimator(random_state=0, coverage_skip=()).fit([demo]).policy_
    assert set(checked.coverage[context]) == {"attract", "wall-attract"}
    with pytest.raises(ParameterError, match="coverage_skip"):
        FusionEstimator(coverage_skip="attract").fit([demo])


def test_a_demonstration_too_short_for_its_contexts_warns_once(caplog):
    """54 rows (the old random start of seed 3, 1 m from the goal) teach almost no context."""
    import repertoire as rp

    short = rp.record_nav("two-corridors", "keep-left", start="random", seed=3).demonstration
    assert len(short) == 54
    with caplog.at_level(logging.WARNING, logger="repertoire.learning.fusion_estimator"):
        FusionEstimator(n_particles=100, random_state=0).fit(short)
    warnings = [r for r in caplog.records if "min_samples" in r.getMessage()]
    assert len(warnings) == 1
    assert "record a longer demonstration" in warnings[0].getMessage()


def test_a_full_tour_does_not_warn(caplog):
    import repertoire as rp

    tour = rp.record_nav(
        "two-corridors", "keep-left", goal=(18.0, 5.0), steps=2500, seed=1
    ).demonstration
    with caplog.at_level(logging.WARNING, logger="repertoire.learning.fusion_estimator"):
        FusionEstimator(n_particles=100, random_state=0).fit(tour)
    assert not [r for r in caplog.records if "min_samples" in r.getMessage()]
