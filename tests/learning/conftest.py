"""Fixtures shared by the fusion-learning tests: a synthetic demonstration pair of known weights."""

import numpy as np
import pytest
from fusion_data import WEIGHTS

from repertoire.demonstration.dataset import Demonstration
from repertoire.learning.synthetic import synthetic_demonstration


@pytest.fixture(scope="module")
def synthetic() -> tuple[Demonstration, Demonstration]:
    """A training and a held-out demonstration of WEIGHTS, moderate ambiguity and noise."""
    rng = np.random.default_rng(0)
    return tuple(
        synthetic_demonstration(WEIGHTS, 300, ambiguity=0.5, noise=0.05, rng=rng) for _ in range(2)
    )
