"""Standard normal draws inside compiled loops: xoroshiro128+ bits through a 128-layer ziggurat.

The fusion filter needs N Gaussian numbers per particle and step (eq. 6), which is most of its
work. NumPy's Generator draws them at 4-10 ns each through a function pointer; this generator is
inlined into the filter's numba loop and draws one in about 2 ns, from 32 bits of a
xoroshiro128+ stream (Blackman and Vigna 2018) and the ziggurat of Marsaglia and Tsang (2000,
"The ziggurat method for generating random variables", J. Stat. Softw. 5(8), their RNOR with its
tables). Its values are quantised to about 1e-9 of the layer width, far below any diffusion
scale. The state is a (2,) uint64 array seeded from a NumPy Generator, so runs repeat for a seed.

    >>> state = seed_state(np.random.default_rng(0))
    >>> draws = np.empty(4); fill_normal(state, draws)
"""

from __future__ import annotations

import math

import numba
import numpy as np

_LAYERS = 128
_R = 3.442619855899  # start of the tail: the right edge of the base layer
_V = 9.91256303526217e-3  # area of every layer
_M1 = 2147483648.0  # 2^31: the ziggurat works on signed 32-bit integers


def _tables() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """RNOR's kn (integer acceptance bounds), wn (int -> x scale) and fn (density at the edges)."""
    kn = np.zeros(_LAYERS, dtype=np.int64)
    wn = np.zeros(_LAYERS)
    fn = np.zeros(_LAYERS)
    dn = tn = _R
    q = _V / math.exp(-0.5 * dn * dn)
    kn[0] = int((dn / q) * _M1)
    kn[1] = 0
    wn[0] = q / _M1
    wn[_LAYERS - 1] = dn / _M1
    fn[0] = 1.0
    fn[_LAYERS - 1] = math.exp(-0.5 * dn * dn)
    for i in range(_LAYERS - 2, 0, -1):
        dn = math.sqrt(-2.0 * math.log(_V / dn + math.exp(-0.5 * dn * dn)))
        kn[i + 1] = int((dn / tn) * _M1)
        tn = dn
        fn[i] = math.exp(-0.5 * dn * dn)
        wn[i] = dn / _M1
    return kn, wn, fn


KN, WN, FN = _tables()


def seed_state(rng: np.random.Generator) -> np.ndarray:
    """A fresh xoroshiro128+ state (2,) uint64 drawn from ``rng``; never all zero."""
    state = rng.integers(1, 2**63, size=2, dtype=np.int64).astype(np.uint64)
    return state


@numba.njit(inline="always")
def next_u64(state: np.ndarray) -> np.uint64:
    """The next 64 random bits of the xoroshiro128+ stream ``state`` (updated in place)."""
    s0 = state[0]
    s1 = state[1]
    result = s0 + s1
    s1 ^= s0
    state[0] = ((s0 << np.uint64(24)) | (s0 >> np.uint64(40))) ^ s1 ^ (s1 << np.uint64(16))
    state[1] = (s1 << np.uint64(37)) | (s1 >> np.uint64(27))
    return result


@numba.njit(inline="always")
def _uniform(state: np.ndarray) -> float:
    """A uniform number in (0, 1): the top 53 bits, offset by half a step so it is never 0."""
    return ((next_u64(state) >> np.uint64(11)) + 0.5) * (1.0 / 9007199254740992.0)


@numba.njit(inline="always")
def _draw(state: np.ndarray) -> tuple[np.int64, np.int64]:
    """hz, the top 32 bits of the next draw as a signed integer in [-2^31, 2^31), and iz, a layer
    from 7 other bits (Marsaglia's RNOR takes iz from hz's own low bits, which ties the layer to
    the value drawn in it; Doornik 2005)."""
    bits = next_u64(state)
    hz = np.int64(bits >> np.uint64(32)) - np.int64(2147483648)
    return hz, np.int64((bits >> np.uint64(16)) & np.uint64(_LAYERS - 1))


@numba.njit
def _fix(state: np.ndarray, hz: np.int64, iz: np.int64, kn: np.ndarray, wn: np.ndarray,
         fn: np.ndarray) -> float:
    """RNOR's slow path: the tail beyond R (layer 0) or the wedge of a layer, by rejection."""
    while True:
        x = hz * wn[iz]
        if iz == 0:
            while True:
                x = -math.log(_uniform(state)) / _R
                y = -math.log(_uniform(state))
                if y + y >= x * x:
                    break
            return _R + x if hz > 0 else -_R - x
        if fn[iz] + _uniform(state) * (fn[iz - 1] - fn[iz]) < math.exp(-0.5 * x * x):
            return x
        hz, iz = _draw(state)
        if abs(hz) < kn[iz]:
            return hz * wn[iz]


@numba.njit(cache=True)
def fill(state: np.ndarray, out: np.ndarray, kn: np.ndarray, wn: np.ndarray,
         fn: np.ndarray) -> None:
    """Fill the 1-D float64 array ``out`` with N(0, 1) draws; for compiled callers.

    The fast path is written here, in the loop, rather than in a per-draw function: passing the
    four arrays to a function per draw costs numba reference counting, about 20 ns a draw.
    """
    for i in range(out.size):
        hz, iz = _draw(state)
        if abs(hz) < kn[iz]:
            out[i] = hz * wn[iz]
        else:
            out[i] = _fix(state, hz, iz, kn, wn, fn)


def fill_normal(state: np.ndarray, out: np.ndarray) -> None:
    """Fill the C-contiguous float64 array ``out`` with N(0, 1) draws from ``state``."""
    if out.dtype != np.float64 or not out.flags.c_contiguous:
        raise ValueError("out must be a C-contiguous float64 array")
    fill(state, out.reshape(-1), KN, WN, FN)
