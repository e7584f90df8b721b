"""Known fusion weights and the arrays a filter reads, shared by the fusion-learning tests."""

import numpy as np

from repertoire.demonstration.dataset import Demonstration

#: the fusion weights the synthetic demonstrations are generated with
WEIGHTS = {"avoid": 1.0, "attract": 0.5, "wander": 0.2}


def arrays(demo: Demonstration) -> tuple[np.ndarray, np.ndarray]:
    """Votes (T, N, 2) and demonstrated directions (T, 2) of a demonstration."""
    votes = np.stack([demo.votes(n) for n in demo.primitives], axis=1)
    return votes, np.column_stack((demo.column("cmd.x"), demo.column("cmd.y")))
