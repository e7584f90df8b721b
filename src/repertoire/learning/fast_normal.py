"""Standard normal draws inside compiled loops, many streams side by side so the loop vectorises.

The fusion filter needs N Gaussian numbers per particle and step (eq. 6), and that used to be
half of its work. Here every lane (one per particle) owns a xoshiro128++ stream (Blackman and
Vigna, "Scrambled linear pseudorandom number generators", ACM TOMS 47(4), 2021): four uint32
state words, period 2^128 - 1, kept in a (4, lanes) array. Two 32-bit draws of a lane become two
float32 normals by the Box-Muller transform (Box and Muller 1958): 31 bits for the radius,
sqrt(-2 ln u1) with u1 in (0, 1], and 24 bits for the angle. Everything is 32-bit, so a vector
register holds 8 lanes with AVX2 and 16 with AVX-512, and the loop over lanes has no branch
and no table, so LLVM vectorises it with ``vector_math``'s log and sin/cos: about 0.7 ns a
normal with AVX-512 and 1 ns with AVX2, against 2.5 ns for a scalar ziggurat. The radius reaches
6.66 (u1 >= 2^-32): the draws miss the mass beyond 6.66 standard deviations, 2.7e-11 of it.
Each lane's state words are drawn from a NumPy Generator; two lanes' stretches of a filter run
overlap with a probability like that of two 128-bit random numbers colliding.

    >>> streams = seed_streams(np.random.default_rng(0), lanes=1000)
    >>> draws = np.empty((4, 1000), dtype=np.float32); fill_normal(streams, draws)  # 4 per lane
"""

from __future__ import annotations

import math

import numba
import numpy as np

from repertoire.learning.vector_math import log_positive, sin_cos

F = np.float32
U = np.uint32  # numba widens uint32 arithmetic to int64: every result is cast back
_RADIUS_SCALE = F(0.5**31)  # the top 31 bits, plus one half, times this give u1 in (0, 1]
_ANGLE_SCALE = F(math.pi * 0.5**24)  # the top 24 bits times this give the half angle + pi/2
_HALF_PI, _HALF, _ONE, _TWO, _MINUS_TWO = F(0.5 * math.pi), F(0.5), F(1.0), F(2.0), F(-2.0)


def seed_streams(rng: np.random.Generator, lanes: int) -> np.ndarray:
    """(4, lanes) uint32 xoshiro128++ states drawn from ``rng``; no word is zero."""
    return rng.integers(1, 2**32, size=(4, int(lanes)), dtype=np.int64).astype(np.uint32)


@numba.njit(inline="always")
def _rotl(x: np.uint32, k: int) -> np.uint32:
    return U(U(x << U(k)) | U(x >> U(32 - k)))


@numba.njit(inline="always", fastmath=True, error_model="numpy")
def _next(s0: np.ndarray, s1: np.ndarray, s2: np.ndarray, s3: np.ndarray, lane: int) -> np.uint32:
    """The next 32 bits of stream ``lane`` of the state words (s0, s1, s2, s3), advanced."""
    a, b, c, d = s0[lane], s1[lane], s2[lane], s3[lane]
    result = U(_rotl(U(a + d), 7) + a)
    shifted = U(b << U(9))
    c = U(c ^ a)
    d = U(d ^ b)
    b = U(b ^ c)
    a = U(a ^ d)
    c = U(c ^ shifted)
    s0[lane], s1[lane], s2[lane], s3[lane] = a, b, c, _rotl(d, 11)
    return result


@numba.njit(inline="always", fastmath=True, error_model="numpy")
def normal_pair(
    s0: np.ndarray, s1: np.ndarray, s2: np.ndarray, s3: np.ndarray, lane: int
) -> tuple[np.float32, np.float32]:
    """Two independent float32 N(0, 1) draws from stream ``lane`` of the state words."""
    radius_bits = _next(s0, s1, s2, s3, lane)
    angle_bits = _next(s0, s1, s2, s3, lane)
    # int32 -> float32 rounds to 24 bits, so the top of the range may round up to 1: clip
    u1 = min((F(np.int32(radius_bits >> U(1))) + _HALF) * _RADIUS_SCALE, _ONE)
    radius = math.sqrt(_MINUS_TWO * log_positive(u1))
    # the angle 2 pi u2 - pi through its half h = pi u2 - pi/2 in [-pi/2, pi/2): cos 2h, sin 2h
    sine, cosine = sin_cos(F(np.int32(angle_bits >> U(8))) * _ANGLE_SCALE - _HALF_PI)
    return radius * (cosine * cosine - sine * sine), radius * (_TWO * sine * cosine)


@numba.njit(cache=True, fastmath=True, error_model="numpy")
def _fill(streams: np.ndarray, out: np.ndarray) -> None:
    s0, s1, s2, s3 = streams[0], streams[1], streams[2], streams[3]
    lanes = s0.size
    for pair in range(0, out.shape[0] - 1, 2):
        first = out[pair]
        second = out[pair + 1]
        for lane in range(lanes):
            first[lane], second[lane] = normal_pair(s0, s1, s2, s3, lane)
    if out.shape[0] % 2:
        last = out[out.shape[0] - 1]
        for lane in range(lanes):
            last[lane], _ = normal_pair(s0, s1, s2, s3, lane)


def fill_normal(streams: np.ndarray, out: np.ndarray) -> None:
    """Fill the C-contiguous float32 array ``out`` (rows, lanes) with N(0, 1) draws.

    Row pairs (0, 1), (2, 3), ... share one pair of draws of each lane's stream; an odd last row
    uses half a pair. ``streams`` (4, lanes) is advanced in place, so the next call continues.
    """
    if out.dtype != np.float32 or not out.flags.c_contiguous:
        raise ValueError("out must be a C-contiguous float32 array")
    if streams.dtype != np.uint32 or streams.ndim != 2 or streams.shape[0] != 4:
        raise ValueError(
            f"streams must be a (4, lanes) uint32 array, got {streams.dtype} {streams.shape}"
        )
    lanes = streams.shape[1]
    if out.size % lanes:
        raise ValueError(f"out has {out.size} elements, not a multiple of the {lanes} lanes")
    _fill(streams, out.reshape(-1, lanes))
