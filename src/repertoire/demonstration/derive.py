"""Tool velocities derived from tool poses, for recordings that log poses but no velocities.

    >>> from repertoire.demonstration.derive import derive_velocities
    >>> derived, notes = derive_velocities(t, {"ee.x": x, "ee.y": y, "ee.z": z})
    >>> sorted(derived)                  # ['ee.vx', 'ee.vy', 'ee.vz']

A kinesthetic recording usually holds the tool's positions (and maybe its orientation) and a
wrench, but not its velocities; the recogniser's velocity features would then be left out.
Here the linear velocity ``ee.vx..vz`` is a Savitzky-Golay derivative (``scipy.signal.
savgol_filter(deriv=1)``, a local quadratic fitted by least squares) of the positions, and the
angular velocity ``ee.wx..wz`` (world frame) is ``w = 2 dq/dt q^-1`` with ``dq/dt`` the same
derivative of the orientation quaternions (world <- tool, w first, signs made continuous).

The smoothing window is set in **seconds** (``WINDOW`` = 0.1 s) and converted to samples from
the file's rate, so the same motion sampled at 50 Hz or 500 Hz gives the same velocity; the
derivative is taken with the median time step, the rate of a uniformly sampled recording.
Everything is vectorised over the rows.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from scipy.signal import savgol_filter

__all__ = [
    "ORDER",
    "WINDOW",
    "angular_velocity",
    "derive_velocities",
    "savgol_derivative",
    "window_samples",
]

#: [s] the smoothing window of the derivative (about a tenth of a hand motion's duration)
WINDOW = 0.1
#: the order of the local polynomial; a quadratic keeps the derivative unbiased at a peak
ORDER = 2

_POSITION = ("ee.x", "ee.y", "ee.z")
_LINEAR = ("ee.vx", "ee.vy", "ee.vz")
_QUATERNION = ("ee.qw", "ee.qx", "ee.qy", "ee.qz")
_ANGULAR = ("ee.wx", "ee.wy", "ee.wz")


def window_samples(step: float, rows: int, window: float = WINDOW) -> int:
    """The odd number of samples spanning ``window`` seconds at time step ``step``, at least
    ``ORDER + 1`` (rounded up to odd) and at most the rows available (0 when too few)."""
    n = round(window / step)
    n = max(n, ORDER + 1)
    n += 1 - n % 2  # odd
    if n > rows:
        n = rows - (1 - rows % 2)
    return n if n > ORDER else 0


def savgol_derivative(
    t: np.ndarray, values: np.ndarray, window: float = WINDOW
) -> tuple[np.ndarray, int]:
    """d values / dt along axis 0, smoothed over ``window`` seconds, and the window in samples
    (0: too few rows for the filter, central differences on ``t`` instead)."""
    t = np.asarray(t, dtype=float)
    values = np.asarray(values, dtype=float)
    if len(t) < 2:
        return np.zeros_like(values), 0
    step = float(np.median(np.diff(t)))
    n = window_samples(step, len(t), window)
    if n == 0:
        return np.gradient(values, t, axis=0), 0
    return savgol_filter(values, n, ORDER, deriv=1, delta=step, axis=0, mode="interp"), n


def _continuous(q: np.ndarray) -> np.ndarray:
    """Unit quaternions with signs flipped so successive ones lie in the same hemisphere."""
    norm = np.linalg.norm(q, axis=1, keepdims=True)
    q = np.where(norm > 1e-12, q / np.maximum(norm, 1e-12), np.array([1.0, 0.0, 0.0, 0.0]))
    flips = np.ones(len(q))
    flips[1:] = np.where(np.einsum("td,td->t", q[1:], q[:-1]) < 0, -1.0, 1.0)
    return q * np.cumprod(flips)[:, None]


def angular_velocity(
    t: np.ndarray, q: np.ndarray, window: float = WINDOW
) -> tuple[np.ndarray, int]:
    """World-frame angular velocity (T, 3) from world <- tool quaternions (T, 4), w first:
    the vector part of ``2 dq/dt (x) conj(q)``."""
    q = _continuous(np.asarray(q, dtype=float))
    dq, n = savgol_derivative(t, q, window)
    w, v = q[:, :1], q[:, 1:]
    dw, dv = dq[:, :1], dq[:, 1:]
    return 2.0 * (w * dv - dw * v - np.cross(dv, v)), n


def derive_velocities(
    t: np.ndarray, channels: Mapping[str, np.ndarray], window: float = WINDOW
) -> tuple[dict[str, np.ndarray], dict[str, str]]:
    """The velocity channels ``channels`` lacks but can be derived from its poses, and for each
    a note of how (``{"ee.vx": "savgol derivative of ee.x, 0.1 s (5 samples, order 2)"}``).

    Linear velocity needs all three positions, or x and y for a planar recording (which then
    gets ee.vx, ee.vy only, never an invented ee.vz); angular velocity needs all four quaternion
    parts; a group already present (any of its parts) is left as it is."""
    out: dict[str, np.ndarray] = {}
    notes: dict[str, str] = {}

    def how(source: str, n: int) -> str:
        if n == 0:
            return f"central differences of {source} (too few rows for a {window:g} s window)"
        return f"savgol derivative of {source}, {window:g} s ({n} samples, order {ORDER})"

    axes = 3 if all(p in channels for p in _POSITION) else 2  # planar: ee.x, ee.y only
    if all(p in channels for p in _POSITION[:axes]) and not any(v in channels for v in _LINEAR):
        positions = np.column_stack([channels[p] for p in _POSITION[:axes]])
        velocity, n = savgol_derivative(t, positions, window)
        for k, (name, source) in enumerate(zip(_LINEAR[:axes], _POSITION[:axes], strict=True)):
            out[name] = velocity[:, k]
            notes[name] = how(source, n)
    if all(p in channels for p in _QUATERNION) and not any(w in channels for w in _ANGULAR):
        omega, n = angular_velocity(t, np.column_stack([channels[p] for p in _QUATERNION]), window)
        for k, name in enumerate(_ANGULAR):
            out[name] = omega[:, k]
            notes[name] = how("ee.qw..qz (w = 2 dq/dt q^-1)", n)
    return out, notes
