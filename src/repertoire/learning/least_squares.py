"""The least-squares baselines of fusion estimation: one weight vector from all of a context's rows.

The paper compares its particle filter with least squares; ``FusionEstimator(method="lsq")``
and ``method="nnls"`` (non-negative) use these. They fit the unit demonstrated directions with a
linear mix of the votes in one solve; how they compare with the filter is measured in
``docs/fusion-estimation.md``.

    >>> import numpy as np
    >>> from repertoire.learning.least_squares import least_squares
    >>> votes = np.tile([[1.0, 0.0], [0.0, 1.0]], (50, 1, 1))      # (T, N, 2): east and north
    >>> weights, spread = least_squares(votes, np.tile([0.6, 0.8], (50, 1)), nonnegative=True)
    >>> weights.round(3), spread.round(3)
    (array([0.6, 0.8]), array([0., 0.]))
"""

from __future__ import annotations

import numpy as np
import scipy.linalg
import scipy.optimize

from repertoire.world.geometry import unit_rows


def least_squares(
    votes: np.ndarray, targets: np.ndarray, *, nonnegative: bool
) -> tuple[np.ndarray, np.ndarray]:
    """Weights s (N,) minimising sum_t |V_r^t - sum_k s_k v_k^t|^2, and their standard errors.

    The x and y rows of every step are stacked into A (2T, N), b (2T,); ``nonnegative`` solves
    with scipy.optimize.nnls, else scipy.linalg.lstsq. Standard errors: sqrt(diag(sigma^2
    pinv(A^T A))) with sigma^2 the residual variance.
    """
    votes = np.asarray(votes, dtype=float)
    a = votes.transpose(0, 2, 1).reshape(-1, votes.shape[1])
    b = unit_rows(targets).reshape(-1)
    if nonnegative:
        weights, _ = scipy.optimize.nnls(a, b)
    else:
        weights = scipy.linalg.lstsq(a, b)[0]
    residual = a @ weights - b
    sigma2 = float(residual @ residual) / max(len(b) - len(weights), 1)
    spread = np.sqrt(np.maximum(np.diag(sigma2 * np.linalg.pinv(a.T @ a)), 0.0))
    return weights, spread
