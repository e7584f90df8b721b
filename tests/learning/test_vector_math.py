"""The vectorisable float32 exp, log and sin/cos agree with NumPy to float32 precision."""

from __future__ import annotations

import numba
import numpy as np

from repertoire.learning.vector_math import EXP_FLOOR, exp_neg, log_positive, sin_cos


@numba.njit(fastmath=True, error_model="numpy")
def _apply(kind: int, x: np.ndarray) -> np.ndarray:
    out = np.empty((2, x.size), dtype=np.float32)
    for i in range(x.size):
        if kind == 0:
            out[0, i] = exp_neg(x[i])
        elif kind == 1:
            out[0, i] = log_positive(x[i])
        else:
            out[0, i], out[1, i] = sin_cos(x[i])
    return out


def test_exp_neg_is_float32_exact_down_to_its_floor():
    x = np.linspace(-87.0, 0.0, 200_001, dtype=np.float32)
    exact = np.exp(x.astype(np.float64))
    assert np.max(np.abs(_apply(0, x)[0] - exact) / exact) < 4e-7
    assert _apply(0, np.array([0.0], dtype=np.float32))[0, 0] == 1.0
    below = _apply(0, np.array([-200.0, -1e30], dtype=np.float32))[0]
    np.testing.assert_allclose(below, np.exp(float(EXP_FLOOR)), rtol=1e-6)


def test_log_positive_over_every_binade_of_the_uniforms():
    x = np.geomspace(2.0**-34, 1.0, 200_001).astype(np.float32)
    exact = np.log(x.astype(np.float64))
    assert np.max(np.abs(_apply(1, x)[0] - exact)) < 1e-6 * np.maximum(1.0, np.abs(exact)).max()
    assert np.max(np.abs(_apply(1, x)[0] - exact) / np.maximum(np.abs(exact), 1e-3)) < 1e-5


def test_sin_cos_on_the_half_turn():
    h = np.linspace(-np.pi / 2, np.pi / 2, 100_001).astype(np.float32)
    sine, cosine = _apply(2, h)
    np.testing.assert_allclose(sine, np.sin(h.astype(np.float64)), atol=3e-7)
    np.testing.assert_allclose(cosine, np.cos(h.astype(np.float64)), atol=3e-7)
