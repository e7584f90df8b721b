"""The compiled inner loop of the fusion particle filter, one row after the other.

``particle_filter.run_filter`` prepares the rows and calls ``filter_rows``; the maths is in
``docs/fusion-estimation.md``. The particles are float32 and stored one per column, (N, M),
so the loops over them run over contiguous memory, and every loop but the resampling's is free
of branches and library calls: LLVM vectorises them, 16 particles an instruction with AVX-512.
Per row:

1. systematic resampling, without a data-dependent branch: particle i's scaled cumulative
   weight c_i gives g_i = floor(c_i - u) + 1, the first new particle that descends from a later
   one; writing i + 1 at g_i and taking the running maximum gives every new particle's ancestor;
2. then, one tile of particles at a time so the tile stays in the L1 cache: the diffusion noise
   (``fast_normal``, one stream per particle), eq. 6, renormalisation, the fused votes, the
   weights (``vector_math.exp_neg`` for the von Mises kernel) and the posterior sums.

Nothing is allocated inside the loop over rows. float32 is ample here: a weight on the simplex
is known to about 1e-7 against posterior spreads of 1e-3 and more; the posterior sums are
added up per tile in float32 and across tiles in float64. The von Mises weights have a floor,
e^-87 (``vector_math.EXP_FLOOR``): particles more than acos(1 - 87/kappa) off the demonstrated
heading (137 deg at kappa 50) all weigh the same tiny amount, and a row that no particle
explains weighs them all equally.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from repertoire.learning.fast_normal import normal_pair
from repertoire.learning.vector_math import exp_neg

MEAN, MAX, ROBUST_MEAN = 0, 1, 2  # estimator codes of ``filter_rows``
F = np.float32
_TINY = F(1e-12)  # vectors shorter than this have no direction; as geometry.unit_rows
_ZERO, _HALF, _ONE, _TWO = F(0.0), F(0.5), F(1.0), F(2.0)
TILE = 256  # particles per tile: N x TILE particles, noise and sums fit in the L1 cache


@numba.njit(cache=True, fastmath=True, error_model="numpy")
def _ancestors(weights, total, offset, cumulative, first_later, last, ancestor):
    """Systematic resampling: ancestor[j] = the first i whose scaled cumulative weight reaches
    j + offset, for the points j + offset, offset in [0, 1), j = 0 .. M - 1."""
    m = weights.size
    scale = m / total
    _prefix_sum(weights, cumulative)
    for i in range(m):  # new particles from first_later[i] on descend from later ones than i
        first_later[i] = min(max(np.int64(math.floor(cumulative[i] * scale - offset)) + 1, 0), m)
    last[:] = 0
    for i in range(m - 1):  # the last particle takes every point past the others
        last[first_later[i]] = i + 1
    running = 0
    for j in range(m):
        running = max(running, last[j])
        ancestor[j] = running


@numba.njit(cache=True, fastmath=True, error_model="numpy")
def _prefix_sum(values, out):
    """out[i] = values[0] + ... + values[i]. Eight blocks are summed side by side, so eight
    chains of additions overlap instead of each addition waiting for the one before."""
    m = values.size
    chains = 8
    block = m // chains
    running = np.zeros(chains)
    for i in range(block):
        for c in range(chains):
            running[c] += values[c * block + i]
            out[c * block + i] = running[c]
    offset = 0.0
    for c in range(chains):
        if c > 0:
            for k in range(c * block, (c + 1) * block):
                out[k] += offset
        offset += running[c]
    for k in range(chains * block, m):  # the last m mod 8 values
        offset += values[k]
        out[k] = offset


@numba.njit(cache=True, fastmath=True, error_model="numpy")
def _tile(
    current,
    following,
    ancestor,
    lo,
    hi,
    diffusion,
    s0,
    s1,
    s2,
    s3,
    noise,
    along_k,
    across_k,
    paper,
    kappa,
    weights,
    sums,
    moved,
    spare,
    use_spare,
):
    """Particles lo:hi of one row: diffuse (if ``moved``), fuse, weigh; add to the sums.

    ``sums`` (2N + 1,): the weighted first and second moments of every weight, and the total.
    With N odd, a row's N normals of a particle take (N + 1)/2 pairs, and the one left over waits
    in ``spare`` (M,) for the next row (``use_spare``), which then draws one pair fewer.
    Every loop indexes 1-D slices from 0: with an offset index numba's negative-index
    wraparound cannot be proven away, and that alone keeps LLVM from vectorising.
    """
    n = current.shape[0]
    width = hi - lo
    norm = noise[noise.shape[0] - 1][:width]  # the row past the noise rows: tile scratch
    tile_weights = weights[lo:hi]
    if moved:
        lane0, lane1, lane2, lane3 = s0[lo:hi], s1[lo:hi], s2[lo:hi], s3[lo:hi]
        waiting = spare[lo:hi]
        drawn = n - 1 if use_spare else n  # rows drawn in pairs; with N odd and no spare, N + 1
        for pair in range(0, drawn, 2):
            first = noise[pair]
            second = noise[pair + 1]
            for j in range(width):
                first[j], second[j] = normal_pair(lane0, lane1, lane2, lane3, j)
        if n % 2:
            if use_spare:
                noise[n - 1][:width] = waiting
            else:
                waiting[:] = noise[n][:width]
        parents = ancestor[lo:hi]
        norm[:] = _ZERO
        for k in range(n):
            source = current[k]
            target = following[k, lo:hi]
            row = noise[k]
            for j in range(width):
                value = abs(source[parents[j]] + diffusion * row[j])
                target[j] = value
                norm[j] += value
        for j in range(width):
            norm[j] = _ONE / (norm[j] + _TINY)
        for k in range(n):
            target = following[k, lo:hi]
            for j in range(width):
                target[j] *= norm[j]
    along = noise[0][:width]  # the noise is used up: its rows become the fused votes
    across = noise[1][:width]
    along[:] = _ZERO
    across[:] = _ZERO
    for k in range(n):
        a = along_k[k]
        c = across_k[k]
        values = following[k, lo:hi]
        for j in range(width):
            along[j] += a * values[j]
            across[j] += c * values[j]
    for j in range(width):  # along becomes the cosine of the fused vote and the target
        length = math.sqrt(along[j] * along[j] + across[j] * across[j])
        along[j] = along[j] / max(length, _TINY)
    if paper:
        for j in range(width):
            tile_weights[j] = _ONE - _HALF * math.sqrt(max(_TWO - _TWO * along[j], _ZERO))
    else:
        for j in range(width):
            tile_weights[j] = exp_neg(kappa * (along[j] - _ONE))
    total = _ZERO
    for j in range(width):
        total += tile_weights[j]
    sums[2 * n] += total
    for k in range(n):
        values = following[k, lo:hi]
        first = _ZERO
        second = _ZERO
        for j in range(width):
            w = tile_weights[j]
            first += w * values[j]
            second += w * values[j] * values[j]
        sums[k] += first
        sums[n + k] += second


@numba.njit(cache=True, fastmath=True, error_model="numpy")
def _rows(frames, start, shifts, streams, diffusion, paper, kappa, estimator, total_steps):
    steps, _, n = frames.shape
    m = start.shape[1]
    s0, s1, s2, s3 = streams[0], streams[1], streams[2], streams[3]
    current = start.copy()
    following = start.copy()
    weights = np.ones(m, dtype=np.float32)
    last = np.zeros(m + 1, dtype=np.int64)
    cumulative = np.empty(m)
    first_later = np.empty(m, dtype=np.int64)
    ancestor = np.arange(m)
    spare = np.empty(m, dtype=np.float32)
    use_spare = False
    # N noise rows (one more when N is odd, the spare), at least the 2 of along and across,
    # and the tile scratch
    noise = np.empty((max(n + n % 2, 2) + 1, TILE), dtype=np.float32)
    sums = np.empty(2 * n + 1)
    scratch = np.empty(m)
    best = np.empty(n)
    estimates = np.empty((steps, n))
    spread = np.empty((steps, n))
    total = float(m)
    for step in range(total_steps):
        t = step % steps
        moved = step > 0
        if moved:
            _ancestors(weights, total, 1.0 - shifts[step], cumulative, first_later, last, ancestor)
        sums[:] = 0.0
        for lo in range(0, m, TILE):
            _tile(
                current,
                following,
                ancestor,
                lo,
                min(lo + TILE, m),
                diffusion,
                s0,
                s1,
                s2,
                s3,
                noise,
                frames[t, 0],
                frames[t, 1],
                paper,
                kappa,
                weights,
                sums,
                moved,
                spare,
                use_spare,
            )
        if moved and n % 2:
            use_spare = not use_spare
        current, following = following, current
        total = sums[2 * n]
        if not (total > 0.0 and math.isfinite(total)):
            weights[:] = _ONE  # no particle explains the row: every particle counts the same
            total = float(m)
            for k in range(n):
                sums[k] = current[k].astype(np.float64).sum()
                sums[n + k] = (current[k].astype(np.float64) ** 2).sum()
        radius = 0.0
        for k in range(n):
            mean = sums[k] / total
            spread[t, k] = math.sqrt(max(sums[n + k] / total - mean * mean, 0.0))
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


def filter_rows(
    frames: np.ndarray,
    start: np.ndarray,
    shifts: np.ndarray,
    streams: np.ndarray,
    *,
    diffusion: float,
    paper: bool,
    kappa: float,
    estimator: int,
    total_steps: int,
) -> tuple[np.ndarray, np.ndarray]:
    """Per-row posterior estimates and spreads (T, N) of the filter over ``total_steps`` rows.

    ``frames`` (T, 2, N): each vote in its row's target frame (along, across); ``start`` (N, M):
    the initial particles, one per column; ``shifts`` (total_steps,): systematic-resampling
    offsets in (0, 1]; ``streams`` (4, M): ``fast_normal.seed_streams`` states of the diffusion
    noise, one per particle (advanced in place); row t of step s is s mod T, and a row's
    outputs are those of its last pass.
    """
    start = np.ascontiguousarray(start, dtype=np.float32)
    if streams.dtype != np.uint32 or streams.shape != (4, start.shape[1]):
        raise ValueError(
            f"streams must be (4, {start.shape[1]}) uint32 (one per particle), got "
            f"{streams.dtype} {streams.shape}"
        )
    return _rows(
        np.ascontiguousarray(frames, dtype=np.float32),
        start,
        np.ascontiguousarray(shifts, dtype=np.float64),
        streams,
        F(diffusion),
        bool(paper),
        F(kappa),
        int(estimator),
        int(total_steps),
    )
