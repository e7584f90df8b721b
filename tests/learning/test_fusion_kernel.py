"""The compiled filter rows: resampling, degenerate rows and estimators behave as specified."""

from __future__ import annotations

import numpy as np

from repertoire.learning import fusion_kernel
from repertoire.learning.fast_normal import seed_streams
from repertoire.learning.particle_filter import run_filter


def _frames(votes: np.ndarray, targets: np.ndarray) -> np.ndarray:
    """Votes (T, N, 2) in the frames of unit targets (T, 2), as run_filter builds them."""
    across = targets @ np.array([[0.0, 1.0], [-1.0, 0.0]])
    return np.einsum("tnd,tde->ten", votes, np.stack((targets, across), axis=2))


def test_without_diffusion_resampling_keeps_only_particles_that_explain_the_rows():
    # two primitives voting east and north; the teacher steers east: only s = (1, 0)-like
    # particles explain it, and with no diffusion they take over the population
    steps = 30
    votes = np.tile(np.array([[1.0, 0.0], [0.0, 1.0]]), (steps, 1, 1))
    targets = np.tile(np.array([1.0, 0.0]), (steps, 1))
    start = np.array([[0.05, 0.5, 0.95, 0.5], [0.95, 0.5, 0.05, 0.5]])  # columns are particles
    estimates, spread = fusion_kernel.filter_rows(
        _frames(votes, targets),
        start,
        1.0 - np.zeros(steps),
        seed_streams(np.random.default_rng(0), start.shape[1]),
        diffusion=0.0,
        paper=False,
        kappa=50.0,
        estimator=fusion_kernel.MEAN,
        total_steps=steps,
    )
    np.testing.assert_allclose(estimates[-1], [0.95, 0.05], atol=1e-7)  # float32 particles
    np.testing.assert_allclose(spread[-1], 0.0, atol=1e-6)


def test_a_row_no_particle_explains_falls_back_to_equal_weights():
    # a vote of length zero: every particle's fused vote has no direction; paper kernel at
    # cos 0 is still positive, so use von Mises with a huge kappa to underflow every weight
    votes = np.zeros((3, 2, 2))
    votes[:, 0] = [-1.0, 0.0]
    votes[:, 1] = [-1.0, 0.0]
    targets = np.tile(np.array([1.0, 0.0]), (3, 1))
    start = np.array([[0.2, 0.8], [0.8, 0.2]])
    estimates, _ = fusion_kernel.filter_rows(
        _frames(votes, targets),
        start,
        np.ones(3),
        seed_streams(np.random.default_rng(0), start.shape[1]),
        diffusion=0.0,
        paper=False,
        kappa=1e6,
        estimator=fusion_kernel.MEAN,
        total_steps=3,
    )
    assert np.all(np.isfinite(estimates))
    np.testing.assert_allclose(estimates[0], [0.5, 0.5])


def test_estimators_agree_on_a_sharp_posterior():
    rng = np.random.default_rng(1)
    weights = np.array([0.6, 0.3, 0.1])
    votes = rng.normal(size=(400, 3, 2))
    targets = np.einsum("n,tnd->td", weights, votes)
    found = {
        name: run_filter(votes, targets, n_particles=2000, diffusion=0.01, estimator=name, rng=2)
        .estimates[200:]
        .mean(axis=0)
        for name in ("mean", "max", "robust-mean")
    }
    for estimate in found.values():
        np.testing.assert_allclose(estimate, weights, atol=0.03)


def test_resampling_gives_each_particle_its_systematic_share_of_offspring():
    # weights 0.5, 0.3, 0.2 over M = 10 particles and offset u: particle i gets floor or ceil of
    # 10 w_i copies, in order, and ancestors never go backwards
    weights = np.array([0.5, 0.3, 0.2] + [0.0] * 7, dtype=np.float32)
    m = weights.size
    for offset in (1e-6, 0.25, 0.5, 0.999):  # (at exactly 0 the boundary points tie)
        ancestor = np.empty(m, dtype=np.int64)
        fusion_kernel._ancestors(
            weights,
            float(weights.sum()),
            offset,
            np.empty(m),
            np.empty(m, dtype=np.int64),
            np.zeros(m + 1, dtype=np.int64),
            ancestor,
        )
        assert np.all(np.diff(ancestor) >= 0)
        counts = np.bincount(ancestor, minlength=m)
        np.testing.assert_array_equal(counts, [5, 3, 2, 0, 0, 0, 0, 0, 0, 0])
    uneven = np.array([0.15, 0.25, 0.6], dtype=np.float32)
    for offset in np.linspace(0.0, 0.99, 12):
        ancestor = np.empty(3, dtype=np.int64)
        fusion_kernel._ancestors(
            uneven,
            1.0,
            offset,
            np.empty(3),
            np.empty(3, dtype=np.int64),
            np.zeros(4, dtype=np.int64),
            ancestor,
        )
        counts = np.bincount(ancestor, minlength=3)
        assert np.all(np.abs(counts - 3 * uneven) < 1.0) and counts.sum() == 3


def test_prefix_sum_matches_numpy_for_every_remainder_of_eight():
    rng = np.random.default_rng(0)
    for m in (1, 7, 8, 9, 255, 2003):
        values = rng.random(m).astype(np.float32)
        out = np.empty(m)
        fusion_kernel._prefix_sum(values, out)
        np.testing.assert_allclose(out, np.cumsum(values.astype(np.float64)), rtol=1e-12)


def test_odd_primitive_counts_use_the_spare_normal_and_still_diffuse():
    # with N = 3 the rows alternate between drawing 2 pairs and 1 pair plus the spare; either
    # way every weight keeps diffusing: the posterior spread stays near the diffusion scale
    steps, m = 60, 4000
    votes = np.tile(np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0]]), (steps, 1, 1))
    targets = np.tile(np.array([1.0, 1.0]) / np.sqrt(2.0), (steps, 1))
    start = np.random.default_rng(0).dirichlet(np.ones(3), size=m).T
    _, spread = fusion_kernel.filter_rows(
        _frames(votes, targets),
        start,
        np.random.default_rng(1).random(steps) + 1e-9,
        seed_streams(np.random.default_rng(2), m),
        diffusion=0.02,
        paper=False,
        kappa=1.0,
        estimator=fusion_kernel.MEAN,
        total_steps=steps,
    )
    assert np.all(spread[-20:] > 0.02)
