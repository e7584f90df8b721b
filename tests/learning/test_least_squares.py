"""The least-squares baselines: exact on noise-free data, non-negative when asked."""

from __future__ import annotations

import numpy as np
import pytest

from repertoire.learning.fusion_estimator import FusionEstimator, weight_cosine
from repertoire.learning.least_squares import least_squares
from repertoire.learning.synthetic import demonstration_from_votes


def only_context(estimator: FusionEstimator) -> dict[str, float]:
    """The weights of a fit that saw a single context."""
    (fit,) = estimator.contexts_.values()
    return fit.weights


# -- least-squares baselines ---------------------------------------------------------------------
def test_lsq_and_nnls_are_exact_on_noise_free_data():
    # orthogonal unit votes keep |sum_k s_k v_k| constant, so V_r = sum_k s_k v_k / |s| exactly
    angle = np.random.default_rng(5).uniform(-np.pi, np.pi, 200)
    first = np.column_stack((np.cos(angle), np.sin(angle)))
    votes = np.stack((first, first @ np.array([[0.0, 1.0], [-1.0, 0.0]])), axis=1)
    truth = np.array([0.8, 0.3])
    targets = votes.transpose(0, 2, 1) @ truth / np.linalg.norm(truth)
    for nonnegative in (False, True):
        weights, spread = least_squares(votes, targets, nonnegative=nonnegative)
        np.testing.assert_allclose(weights, truth / np.linalg.norm(truth), atol=1e-9)
        np.testing.assert_allclose(spread, 0.0, atol=1e-6)
    demo = demonstration_from_votes(votes, targets, ["avoid", "wander"])
    for method in ("lsq", "nnls"):
        fit = only_context(FusionEstimator(method=method).fit([demo]))
        assert weight_cosine(fit, {"avoid": 0.8, "wander": 0.3}) == pytest.approx(1.0, abs=1e-12)


def test_nnls_stays_non_negative_where_lsq_goes_negative():
    # the teacher steers away from what the second primitive votes for
    rng = np.random.default_rng(6)
    angle = rng.uniform(-np.pi, np.pi, (100, 2))
    votes = np.stack((np.cos(angle), np.sin(angle)), axis=-1)
    targets = votes[:, 0] - 0.5 * votes[:, 1]
    demo = demonstration_from_votes(votes, targets, ["avoid", "wander"])
    assert only_context(FusionEstimator(method="lsq").fit([demo]))["wander"] < 0
    assert only_context(FusionEstimator(method="nnls").fit([demo]))["wander"] >= 0
