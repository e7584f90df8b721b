"""The particle filter recovers known weights from synthetic votes, with every estimator."""

from __future__ import annotations

import numpy as np
import pytest
from fusion_data import WEIGHTS, arrays

from repertoire.errors import ParameterError
from repertoire.learning.fusion_estimator import weight_cosine
from repertoire.learning.particle_filter import ESTIMATORS, FilterResult, run_filter


# -- the filter kernel ---------------------------------------------------------------------------
@pytest.mark.parametrize("likelihood", ["paper", "von-mises"])
def test_run_filter_recovers_known_weights(synthetic, likelihood):
    votes, targets = arrays(synthetic[0])
    result = run_filter(
        votes,
        targets,
        n_particles=1000,
        diffusion=0.05,
        likelihood=likelihood,
        estimator="mean",
        rng=1,
    )
    assert isinstance(result, FilterResult)
    assert result.estimates.shape == result.spread.shape == (300, 3)
    # on the simplex, to float32 precision: the kernel's particles are float32 (fusion_kernel)
    np.testing.assert_allclose(result.estimates.sum(axis=1), 1.0, atol=1e-6)
    assert (result.estimates >= 0).all() and (result.spread >= 0).all()
    late = result.estimates[100:].mean(axis=0)
    assert weight_cosine(dict(zip(WEIGHTS, late, strict=True)), WEIGHTS) >= 0.95


def test_the_posterior_narrows_as_rows_accumulate(synthetic):
    votes, targets = arrays(synthetic[0])
    result = run_filter(
        votes,
        targets,
        n_particles=1000,
        diffusion=0.01,
        likelihood="von-mises",
        estimator="mean",
        rng=2,
    )
    assert result.spread[-50:].mean() < 0.5 * result.spread[:3].mean()


def test_all_estimators_recover_and_max_differs_from_mean_on_a_ridge(synthetic):
    votes, targets = arrays(synthetic[0])
    for estimator in ESTIMATORS:
        result = run_filter(
            votes,
            targets,
            n_particles=1000,
            diffusion=0.05,
            likelihood="von-mises",
            estimator=estimator,
            rng=3,
        )
        late = result.estimates[100:].mean(axis=0)
        assert weight_cosine(dict(zip(WEIGHTS, late, strict=True)), WEIGHTS) >= 0.95, estimator
    # votes east, west and north, demonstrated north: every s with s_east = s_west fits, so the
    # posterior is a ridge across the simplex; its mean sits mid-ridge whatever the seed, its
    # maximum lands anywhere on it
    votes = np.tile([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0]], (5, 1, 1))
    targets = np.tile([0.0, 1.0], (5, 1))
    found = {
        estimator: np.array(
            [
                run_filter(
                    votes,
                    targets,
                    n_particles=2000,
                    diffusion=0.02,
                    likelihood="von-mises",
                    estimator=estimator,
                    rng=seed,
                ).estimates[-1]
                for seed in range(8)
            ]
        )
        for estimator in ESTIMATORS
    }
    north = {estimator: estimates[:, 2] for estimator, estimates in found.items()}
    assert np.std(north["max"]) > 3 * np.std(north["mean"])
    assert np.mean(np.abs(north["max"] - north["mean"])) > 0.05
    assert np.mean(np.abs(north["robust-mean"] - north["mean"])) > 0.03
    for estimates in found.values():  # all of them on the ridge s_east = s_west
        assert np.all(np.abs(estimates[:, 0] - estimates[:, 1]) < 0.15)


def test_run_filter_is_deterministic_for_a_seed_and_rejects_unknown_names(synthetic):
    votes, targets = arrays(synthetic[0])
    first, again = (run_filter(votes[:50], targets[:50], rng=7).estimates for _ in range(2))
    np.testing.assert_array_equal(first, again)
    assert not np.array_equal(first, run_filter(votes[:50], targets[:50], rng=8).estimates)
    with pytest.raises(ParameterError, match="likelihood must be one of"):
        run_filter(votes, targets, likelihood="gaussian")
    with pytest.raises(ParameterError, match="estimator must be one of"):
        run_filter(votes, targets, estimator="median")
