"""The lane-parallel Box-Muller generator draws N(0, 1), independently per lane, repeatably."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.stats

from repertoire.learning.fast_normal import fill_normal, seed_streams

LANES = 1000


@pytest.fixture(scope="module")
def draws() -> np.ndarray:
    """A million draws from seed 0: 1000 rows of 1000 lanes (an odd row count on purpose)."""
    out = np.empty((999, LANES), dtype=np.float32)
    fill_normal(seed_streams(np.random.default_rng(0), LANES), out)
    return out


def test_draws_are_standard_normal(draws):
    flat = draws.ravel().astype(np.float64)
    assert abs(flat.mean()) < 0.005
    assert abs(flat.std() - 1.0) < 0.005
    assert abs(scipy.stats.skew(flat)) < 0.01
    assert abs(scipy.stats.kurtosis(flat)) < 0.03
    assert scipy.stats.kstest(flat[:100_000], "norm").pvalue > 1e-3


def test_tails_have_the_normal_mass(draws):
    flat = draws.ravel()
    for edge, expected in ((1.0, 0.3173), (2.0, 0.0455), (3.0, 0.0027), (4.0, 6.33e-5)):
        seen = np.mean(np.abs(flat) > edge)
        assert seen == pytest.approx(expected, rel=5 * np.sqrt(1 / (expected * flat.size)) + 0.01)
    assert np.mean(flat > 0) == pytest.approx(0.5, abs=0.003)
    counts, _ = np.histogram(flat, bins=np.linspace(-4, 4, 41))
    probabilities = np.diff(scipy.stats.norm.cdf(np.linspace(-4, 4, 41)))
    chi2 = np.sum((counts - probabilities * flat.size) ** 2 / (probabilities * flat.size))
    assert chi2 < scipy.stats.chi2.ppf(0.999, df=39)


def test_lanes_rows_and_the_two_halves_of_a_pair_are_uncorrelated(draws):
    # lanes side by side, a lane's successive rows, and the pair (row 0, row 1) of one draw
    assert abs(np.corrcoef(draws[:, :-1].ravel(), draws[:, 1:].ravel())[0, 1]) < 0.005
    assert abs(np.corrcoef(draws[:-1].ravel(), draws[1:].ravel())[0, 1]) < 0.005
    assert abs(np.corrcoef(draws[0::2][:499].ravel() ** 2, draws[1::2].ravel() ** 2)[0, 1]) < 0.005


def test_a_seed_repeats_and_the_streams_advance():
    first, again, later = (np.empty((3, 8), dtype=np.float32) for _ in range(3))
    streams = seed_streams(np.random.default_rng(3), 8)
    fill_normal(streams.copy(), first)
    fill_normal(streams, again)
    fill_normal(streams, later)
    np.testing.assert_array_equal(first, again)
    assert not np.array_equal(again, later)


def test_fill_normal_rejects_arrays_it_cannot_fill():
    streams = seed_streams(np.random.default_rng(0), 4)
    with pytest.raises(ValueError, match="float32"):
        fill_normal(streams, np.empty((2, 4)))
    with pytest.raises(ValueError, match="multiple of the 4 lanes"):
        fill_normal(streams, np.empty(6, dtype=np.float32))
    with pytest.raises(ValueError, match="uint32"):
        fill_normal(streams.astype(np.int64), np.empty((2, 4), dtype=np.float32))
