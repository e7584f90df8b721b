"""float32 exp, log and sin/cos that LLVM can vectorise inside numba loops.

Numba compiles ``math.exp`` and ``math.log`` to calls into the C library, one element at a
time, and a loop that calls them runs scalar: about 5 ns an element on our machine. These
versions are range reduction through the float's bits plus a polynomial: plain arithmetic the
loop vectoriser turns into AVX2/AVX-512 code, 16 float32 lanes an instruction. Accuracy is that
of float32 (relative errors below 1e-6 on the documented ranges), which is what the fusion
filter needs: its particles, noise and weights are float32 (see ``fusion_kernel``).
``tests/learning/test_vector_math.py`` checks them against NumPy.

Two rules for callers. Compile with ``error_model="numpy"``: under numba's default Python
error model every division carries a ZeroDivisionError branch, and that branch alone keeps a
loop scalar. And keep every constant float32 (the module-level ``np.float32`` values here): a
Python float literal makes numba promote the expression to float64.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from llvmlite import ir
from numba.core import types
from numba.extending import intrinsic

F = np.float32
_LN2 = F(math.log(2.0))
_LOG2E = F(1.0 / math.log(2.0))
_SQRT2 = F(math.sqrt(2.0))
_ONE, _HALF, _TWO = F(1.0), F(0.5), F(2.0)
_MANTISSA = np.uint32(0x007FFFFF)
_ONE_BITS = np.uint32(0x3F800000)
EXP_FLOOR = F(-87.0)  # exp_neg clamps below this: e^-87 ~ 1.6e-38, still a normal float32
# Taylor coefficients 1/k!, float32
_E = tuple(F(1.0 / math.factorial(k)) for k in range(8))
_L = tuple(F(1.0 / k) for k in (3, 5, 7, 9))  # 2 atanh(s) = 2 s (1 + s^2/3 + s^4/5 + ...)
_S = tuple(F((-1.0) ** k / math.factorial(2 * k + 1)) for k in range(1, 6))
_C = tuple(F((-1.0) ** k / math.factorial(2 * k)) for k in range(1, 7))


@intrinsic
def as_float(typingctx, bits):
    """The float32 whose IEEE-754 bits are the uint32 ``bits`` (a bit cast, no conversion)."""
    if bits != types.uint32:
        return None

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.FloatType())

    return types.float32(bits), codegen


@intrinsic
def as_bits(typingctx, value):
    """The uint32 IEEE-754 bits of the float32 ``value`` (a bit cast, no conversion)."""
    if value != types.float32:
        return None

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.IntType(32))

    return types.uint32(value), codegen


@numba.njit(inline="always", fastmath=True, error_model="numpy")
def exp_neg(x: np.float32) -> np.float32:
    """e^x for float32 x <= 0; below EXP_FLOOR it returns e^EXP_FLOOR. Relative error < 4e-7.

    x = n ln 2 + r with |r| <= ln 2 / 2; e^r by its Taylor series to r^7; 2^n by writing n into
    the exponent bits.
    """
    x = max(x, EXP_FLOOR)
    n = np.int32(x * _LOG2E - _HALF)  # rounds x log2(e) <= 0 to the nearest integer
    r = x - F(n) * _LN2
    p = _E[0] + r * (
        _E[1] + r * (_E[2] + r * (_E[3] + r * (_E[4] + r * (_E[5] + r * (_E[6] + r * _E[7])))))
    )
    # as_float is a numba intrinsic: mypy sees (typingctx, bits), numba supplies typingctx
    return p * as_float(np.uint32(np.uint32(n + np.int32(127)) << np.uint32(23)))  # type: ignore[call-arg]


@numba.njit(inline="always", fastmath=True, error_model="numpy")
def log_positive(u: np.float32) -> np.float32:
    """ln u for a positive normal float32 u; absolute error < 1e-6 (a few float32 ulps).

    u = 2^e m with m in [sqrt(1/2), sqrt(2)); ln m = 2 atanh(s), s = (m - 1)/(m + 1), |s| < 0.172,
    by its series to s^9.
    """
    # as_bits, as_float: numba intrinsics, whose typingctx argument numba supplies (mypy cannot)
    bits: np.uint32 = as_bits(u)  # type: ignore[call-arg]
    exponent = F(np.int32(bits >> np.uint32(23)) - np.int32(127))
    mantissa = as_float(np.uint32((bits & _MANTISSA) | _ONE_BITS))
    high = F(mantissa > _SQRT2)  # arithmetic, not a branch, so the loop vectorises
    mantissa *= _ONE - _HALF * high
    exponent += high
    s = (mantissa - _ONE) / (mantissa + _ONE)
    s2 = s * s
    series = _ONE + s2 * (_L[0] + s2 * (_L[1] + s2 * (_L[2] + s2 * _L[3])))
    return _TWO * s * series + exponent * _LN2


@numba.njit(inline="always", fastmath=True, error_model="numpy")
def sin_cos(h: np.float32) -> tuple[np.float32, np.float32]:
    """(sin h, cos h) for float32 |h| <= pi/2; absolute error < 1e-7 (Taylor to h^11, h^12)."""
    h2 = h * h
    sine = h * (_ONE + h2 * (_S[0] + h2 * (_S[1] + h2 * (_S[2] + h2 * (_S[3] + h2 * _S[4])))))
    cosine = _ONE + h2 * (
        _C[0] + h2 * (_C[1] + h2 * (_C[2] + h2 * (_C[3] + h2 * (_C[4] + h2 * _C[5]))))
    )
    return sine, cosine
