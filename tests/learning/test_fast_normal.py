"""The ziggurat normal generator draws N(0, 1), repeatably for a seed."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.stats

from repertoire.learning.fast_normal import fill_normal, seed_state


@pytest.fixture(scope="module")
def draws() -> np.ndarray:
    """A million draws from seed 0."""
    out = np.empty(1_000_000)
    fill_normal(seed_state(np.random.default_rng(0)), out)
    return out


def test_draws_are_standard_normal(draws):
    assert abs(draws.mean()) < 0.005
    assert abs(draws.std() - 1.0) < 0.005
    assert abs(scipy.stats.skew(draws)) < 0.01
    assert abs(scipy.stats.kurtosis(draws)) < 0.03
    assert scipy.stats.kstest(draws[:100_000], "norm").pvalue > 1e-3


def test_tails_and_layers_have_the_normal_mass(draws):
    # the tail beyond R = 3.44 and the wedges come from the slow path: check their mass too
    for edge, expected in ((1.0, 0.3173), (2.0, 0.0455), (3.0, 0.0027), (3.5, 4.65e-4)):
        seen = np.mean(np.abs(draws) > edge)
        assert seen == pytest.approx(expected, rel=5 * np.sqrt(1 / (expected * draws.size)) + 0.01)
    assert np.mean(draws > 0) == pytest.approx(0.5, abs=0.003)
    counts, _ = np.histogram(draws, bins=np.linspace(-4, 4, 41))
    probabilities = np.diff(scipy.stats.norm.cdf(np.linspace(-4, 4, 41)))
    chi2 = np.sum((counts - probabilities * draws.size) ** 2 / (probabilities * draws.size))
    assert chi2 < scipy.stats.chi2.ppf(0.999, df=39)


def test_successive_draws_are_uncorrelated(draws):
    assert abs(np.corrcoef(draws[:-1], draws[1:])[0, 1]) < 0.005
    assert abs(np.corrcoef(draws[:-1] ** 2, draws[1:] ** 2)[0, 1]) < 0.005


def test_a_seed_repeats_and_the_state_advances():
    first, again, later = np.empty(100), np.empty(100), np.empty(100)
    state = seed_state(np.random.default_rng(3))
    fill_normal(state.copy(), first)
    fill_normal(state, again)
    fill_normal(state, later)
    np.testing.assert_array_equal(first, again)
    assert not np.array_equal(again, later)


def test_fill_normal_rejects_arrays_it_cannot_fill():
    with pytest.raises(ValueError, match="float64"):
        fill_normal(seed_state(np.random.default_rng(0)), np.empty(4, dtype=np.float32))
