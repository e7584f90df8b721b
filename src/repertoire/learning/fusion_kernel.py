"""The compiled inner loop of the fusion particle filter, one row after the other.

``fusion_pf.run_filter`` prepares the rows and calls ``filter_rows``; the maths is in the
``fusion_pf`` module docstring. Per row: systematic resampling as a merge (the ancestor pointer
only moves forward over the cumulative weights while the points (j + 1 - u) / M are visited),
diffusion, renormalisation, fused votes, weights, posterior sums. The particles are stored one
per column, (N, M), so every loop over them runs over contiguous memory and vectorises, and
nothing is allocated inside the loop over rows. The Gaussian diffusion noise, N draws per
particle and row, comes from ``fast_normal`` and is about half of the time.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from repertoire.learning.fast_normal import FN, KN, WN, fill

MEAN, MAX, ROBUST_MEAN = 0, 1, 2  # estimator codes of ``filter_rows``
_TINY = 1e-12  # vectors shorter than this have no direction; as fusion_pf._NO_DIRECTION


@numba.njit(cache=True, fastmath=True)
def _rows(frames, start, shifts, state, diffusion, paper, kappa, estimator, total_steps,
          kn, wn, fn):
    steps, _, n = frames.shape
    m = start.shape[1]
    current = start.copy()  # (N, M): one particle per column, so the loops over j vectorise
    following = np.empty_like(current)
    weights = np.empty(m)
    previous = np.empty(m)  # the last row's weights, which the resampling reads
    ancestor = np.empty(m, dtype=np.int64)
    noise = np.empty(n * m)
    scratch = np.empty(m)
    along = np.empty(m)
    across = np.empty(m)
    best = np.empty(n)
    estimates = np.empty((steps, n))
    spread = np.empty((steps, n))
    total = 1.0
    for step in range(total_steps):
        t = step % steps
        if step > 0:
            weights, previous = previous, weights
            # systematic resampling: new particle j descends from the first i whose scaled
            # cumulative weight reaches j + 1 - u; the pointer i only moves forward
            scale = m / total
            point_offset = 1.0 - shifts[step]
            i = 0
            cumulative = previous[0] * scale
            for j in range(m):
                point = j + point_offset
                while cumulative < point and i < m - 1:
                    i += 1
                    cumulative += previous[i] * scale
                ancestor[j] = i
            fill(state, noise, kn, wn, fn)
            scratch[:] = 0.0
            for k in range(n):
                row = k * m
                for j in range(m):
                    value = abs(current[k, ancestor[j]] + diffusion * noise[row + j])
                    following[k, j] = value
                    scratch[j] += value
            for j in range(m):
                scratch[j] = 1.0 / (scratch[j] + _TINY)
            for k in range(n):
                for j in range(m):
                    following[k, j] *= scratch[j]
        else:
            following[:, :] = current
        current, following = following, current
        along[:] = 0.0
        across[:] = 0.0
        for k in range(n):
            along_k = frames[t, 0, k]
            across_k = frames[t, 1, k]
            for j in range(m):
                along[j] += along_k * current[k, j]
                across[j] += across_k * current[k, j]
        new_total = 0.0
        for j in range(m):
            cosine = along[j] / max(math.sqrt(along[j] * along[j] + across[j] * across[j]),
                                    _TINY)
            if paper:
                alpha = 1.0 - 0.5 * math.sqrt(max(2.0 - 2.0 * cosine, 0.0))
            else:
                alpha = math.exp(kappa * (cosine - 1.0))
            weights[j] = alpha
            new_total += alpha
        if not (new_total > 0.0 and math.isfinite(new_total)):
            weights[:] = 1.0  # no particle explains the row: every particle counts the same
            new_total = float(m)
        total = new_total
        radius = 0.0
        for k in range(n):
            first = 0.0
            second = 0.0
            for j in range(m):
                value = current[k, j]
                first += weights[j] * value
                second += weights[j] * value * value
            mean = first / total
            spread[t, k] = math.sqrt(max(second / total - mean * mean, 0.0))
            estimates[t, k] = mean
            radius += spread[t, k] * spread[t, k]
        if estimator != MEAN:
            top = int(np.argmax(weights))
            best[:] = current[:, top]
            if estimator == MAX:
                estimates[t] = best
            else:  # the weighted mean of the particles within |spread| of the best one
                scratch[:] = 0.0
                for k in range(n):
                    for j in range(m):
                        gap = current[k, j] - best[k]
                        scratch[j] += gap * gap
                near_total = 0.0
                for j in range(m):
                    if scratch[j] <= radius:
                        near_total += weights[j]
                for k in range(n):
                    first = 0.0
                    for j in range(m):
                        if scratch[j] <= radius:
                            first += weights[j] * current[k, j]
                    estimates[t, k] = first / near_total
    return estimates, spread


def filter_rows(frames: np.ndarray, start: np.ndarray, shifts: np.ndarray, state: np.ndarray, *,
                diffusion: float, paper: bool, kappa: float, estimator: int,
                total_steps: int) -> tuple[np.ndarray, np.ndarray]:
    """Per-row posterior estimates and spreads (T, N) of the filter over ``total_steps`` rows.

    ``frames`` (T, 2, N): each vote in its row's target frame (along, across); ``start`` (N, M):
    the initial particles, one per column; ``shifts`` (total_steps,): systematic-resampling offsets in (0, 1];
    ``state``: the ``fast_normal`` stream of the diffusion noise (advanced in place); row t of
    step s is s mod T, and a row's outputs are those of its last pass.
    """
    return _rows(np.ascontiguousarray(frames, dtype=np.float64),
                 np.ascontiguousarray(start, dtype=np.float64),
                 np.ascontiguousarray(shifts, dtype=np.float64), state, float(diffusion),
                 bool(paper), float(kappa), int(estimator), int(total_steps), KN, WN, FN)
