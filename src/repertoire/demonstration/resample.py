"""Resampling irregular message streams onto a fixed-rate grid: one rule per kind of signal.

    >>> from repertoire.demonstration.resample import grid, hold, previous, interpolate
    >>> t = grid(duration=56.77, rate=10.0)             # 0.0, 0.1, ..., 56.7 (568 rows)
    >>> cmd = hold(t, cmd_times, cmd_values, timeout=0.5)     # commands: held, then stop
    >>> rows = previous(t, scan_times)                  # scans: index of the last one so far
    >>> pose = interpolate(t, odom_times, odom_xy_theta, angles=[2])   # poses: linear

A bag holds each topic at its own irregular rate (a keyboard teleop publishes only while a key
is down, a Neato's laser at 5 Hz, its odometry at 5-6 Hz); a demonstration has one row per
control step. Each kind of signal has its own rule, because each means something different
between two messages:

- **commands: hold.** A velocity command stays in force until the next one (a base driver
  executes the last command it received), so a row takes the last command at or before its
  time; a row more than ``timeout`` seconds after that command takes zero (a driver with a
  command timeout stops, as ROS's ``diff_drive_controller`` does after 0.5 s); before the
  first command the robot has been told nothing and stands still (zero).
- **scans: nearest previous.** A scan is a snapshot; a row sees the latest scan taken at or
  before its time, never one from its future (a controller could not have seen it). Rows
  before the first scan see the first scan (the lead-in, reported by the importer).
- **poses: linear interpolation.** Odometry samples a continuous motion, so a row's pose is
  interpolated between the two poses around it, angles unwrapped first (a heading going from
  +3.1 to -3.1 rad passes through pi, not through 0) and wrapped back to (-pi, pi]; before
  the first and after the last pose it is held at that pose.

All times are seconds on one clock (the importer uses the bag's receive times); every rule is
vectorised with ``np.searchsorted`` over the whole stream.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from repertoire.errors import ParameterError
from repertoire.world.geometry import wrap_angle

__all__ = ["grid", "hold", "interpolate", "previous"]


def grid(duration: float, rate: float) -> np.ndarray:
    """The row times 0, 1/rate, ... up to ``duration`` seconds: ``floor(duration * rate) + 1``
    rows, so a demonstration of a bag holds duration x rate rows, within one."""
    if not (np.isfinite(duration) and duration >= 0):
        raise ParameterError(f"duration must be a finite number of seconds >= 0, got {duration}")
    if not (np.isfinite(rate) and rate > 0):
        raise ParameterError(f"rate must be a positive number of rows per second, got {rate}")
    rows = int(np.floor(duration * rate + 1e-9)) + 1
    return np.arange(rows) / rate


def previous(t: np.ndarray, times: np.ndarray) -> np.ndarray:
    """Per row time ``t``, the index of the last message at or before it (``times`` sorted);
    0 for rows before the first message."""
    if len(times) == 0:
        raise ParameterError("a stream without messages cannot be resampled")
    index = np.searchsorted(np.asarray(times, dtype=float), np.asarray(t, dtype=float), "right")
    return np.maximum(index - 1, 0)


def hold(
    t: np.ndarray, times: np.ndarray, values: np.ndarray, timeout: float | None = None
) -> np.ndarray:
    """Commands held between messages: per row the last value at or before its time, zero
    before the first message and more than ``timeout`` seconds after the last one held
    (``None``: held until the next message, however late)."""
    t = np.asarray(t, dtype=float)
    times = np.asarray(times, dtype=float)
    values = np.asarray(values, dtype=float)
    out = np.zeros((len(t), *values.shape[1:]))
    if len(times) == 0:
        return out
    index = np.searchsorted(times, t, side="right") - 1
    live = index >= 0
    if timeout is not None:
        if not (np.isfinite(timeout) and timeout >= 0):
            raise ParameterError(
                f"the command timeout must be a number of seconds >= 0 or None, got {timeout}"
            )
        live &= t - times[np.maximum(index, 0)] <= timeout + 1e-9
    out[live] = values[index[live]]
    return out


def interpolate(
    t: np.ndarray, times: np.ndarray, values: np.ndarray, angles: Sequence[int] = ()
) -> np.ndarray:
    """Values (n, k) sampled at ``times`` linearly interpolated at ``t`` (clamped at both
    ends); the columns listed in ``angles`` are unwrapped before and wrapped after."""
    times = np.asarray(times, dtype=float)
    values = np.asarray(values, dtype=float).reshape(len(times), -1).copy()
    if len(times) == 0:
        raise ParameterError("a stream without messages cannot be interpolated")
    for k in angles:
        values[:, k] = np.unwrap(values[:, k])
    out = np.column_stack([np.interp(t, times, values[:, k]) for k in range(values.shape[1])])
    for k in angles:
        out[:, k] = wrap_angle(out[:, k])
    return out
