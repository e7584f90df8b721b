"""Short contexts get enough filter steps to leave the prior (``FusionEstimator.min_steps``)."""

from __future__ import annotations

import logging

import numpy as np
import pytest

from repertoire.errors import ParameterError
from repertoire.learning.fusion_estimator import MAX_SWEEPS, MIN_STEPS, FusionEstimator
from repertoire.learning.synthetic import demonstration_from_votes

NAMES = ["wander-left", "wander-right", "wall-attract-left", "wall-attract-right"]
WEIGHTS = np.array([0.2, 1.5, 1.4, 0.9])


def short_context(rows: int = 76, seed: int = 0):
    """One context of ``rows`` rows whose votes swing slowly, as a corridor's do: a teacher
    fusing them with WEIGHTS (scenario 3's 76-row context of a keep-right tour, in miniature)."""
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, 1.0, rows)[:, None]
    bearing = np.radians([50.0, -70.0, 80.0, -30.0]) + np.radians(25.0) * np.sin(
        2 * np.pi * (1.5 * t + np.arange(4) / 4)
    )
    bearing += rng.normal(0.0, 0.05, bearing.shape)
    votes = np.stack((np.cos(bearing), np.sin(bearing)), axis=-1)
    fused = np.einsum("n,tnd->td", WEIGHTS, votes)
    heading = np.arctan2(fused[:, 1], fused[:, 0]) + rng.normal(0.0, 0.03, rows)
    return demonstration_from_votes(
        votes, np.stack((np.cos(heading), np.sin(heading)), axis=-1), NAMES
    )


def spread_over_filter_seeds(min_steps: int) -> np.ndarray:
    demo = short_context()
    fits = []
    for seed in range(4):
        estimator = FusionEstimator(random_state=seed, min_steps=min_steps, holdout_margin=None)
        (fit,) = estimator.fit([demo]).contexts_.values()
        fits.append([fit.weights[n] for n in NAMES])
    return np.std(fits, axis=0)


def test_a_short_contexts_weights_follow_its_rows_not_the_filters_seed(caplog) -> None:
    caplog.set_level(logging.ERROR)
    # two passes over 76 rows: the random walk has not left where the first rows put it
    assert spread_over_filter_seeds(min_steps=0).max() > 0.04
    assert spread_over_filter_seeds(min_steps=MIN_STEPS).max() < 0.04


def test_sweeps_for_gives_short_contexts_min_steps_filter_steps() -> None:
    estimator = FusionEstimator()
    assert estimator.sweeps_for(76) == 7  # ceil(500 / 76)
    assert estimator.sweeps_for(1000) == estimator.sweeps == 2  # long contexts: sweeps
    assert estimator.sweeps_for(1) == MAX_SWEEPS  # capped
    assert FusionEstimator(min_steps=0).sweeps_for(76) == 2  # off: every context sweeps twice
    assert FusionEstimator().get_params()["min_steps"] == MIN_STEPS


@pytest.mark.parametrize("bad", [-1, 2.5, True])
def test_a_bad_min_steps_names_itself(bad) -> None:
    with pytest.raises(ParameterError, match="min_steps"):
        FusionEstimator(min_steps=bad).fit([short_context()])
