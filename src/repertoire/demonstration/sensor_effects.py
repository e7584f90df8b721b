"""What a real setup would log of a scripted manipulator demonstration: rate, F/T sensor, labels.

    >>> from repertoire.demonstration.sensor_effects import SensorEffects
    >>> effects = SensorEffects.draw(seed=7, rate=200.0)      # a seeded sensor and labeller
    >>> real = effects.apply(demo)                           # demo: a 50 Hz MuJoCo recording
    >>> real.rate, real.meta["sensor_effects"]["bias"]       # 200.0, [3.1, -4.7, ...]

Our scripted demonstrator logs a perfect wrist force/torque sensor at 50 Hz and labels every row
at the exact instant the teacher's phase changes. A real kinesthetic recording differs in ways
that broke the recogniser (0.99 frame accuracy on our data, 0.81 on a real arm): it is sampled
at another rate (100 Hz, 400 Hz, ...), its F/T sensor is noisy, filtered, not zeroed and drifts,
and a person drew the phase labels by eye. ``SensorEffects`` is one such setup, drawn from a
seed, and ``apply`` turns a recording into what it would have logged, in this order:

1. **rate**: every numeric column linearly interpolated onto a uniform grid at ``rate`` Hz
   (50-500); orientation quaternions renormalised; labels, text and whole-number columns take
   the value of the last original row at or before each new time (sample and hold). Upsampling
   a 50 Hz recording cannot invent motion between its rows, so the high rates are a smooth
   motion sampled densely; the sensor effects below are then drawn at the new rate, which is
   what makes the rates differ.
2. **F/T sensor**: white noise (``noise`` N, a tenth of it in N m on the torques) added to the
   true wrench, then a first-order low-pass at ``cutoff`` Hz (the sensor's filter; None: none),
   then a constant ``bias`` per axis and a linear ``drift`` per axis [per second] (not zeroed,
   warming up).
3. **labels**: every phase boundary moved by the person's error, uniform in +-``label_error``
   seconds (kept in order), so the labels disagree with the physics by up to 0.3 s.

Everything ``apply`` did is recorded in ``meta["sensor_effects"]`` (``as_dict``), and the same
seed always draws the same setup. Slower and faster people are the teacher's business
(``teachers.manipulation.WIDE_SPEED_RANGE``); the widened experiment
(``evaluation.recognition_report.run_widened``) combines the two.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
import pyarrow as pa
from scipy.signal import lfilter

from repertoire.demonstration.columns import MANIP
from repertoire.demonstration.dataset import Demonstration
from repertoire.errors import DemonstrationError, ParameterError

__all__ = ["RATES", "SensorEffects", "resample", "shift_labels"]

#: [Hz] the rates the widened demonstrator draws from (log-uniform)
RATES = (50.0, 500.0)
FORCE = tuple(MANIP.names(group="wrench.force"))
TORQUE = tuple(MANIP.names(group="wrench.torque"))
QUATERNION = tuple(MANIP.names(group="ee.orientation"))
#: draw ranges: [N] noise std, [N] |bias| per force axis, [N m] per torque axis, [N/min] |drift|
#: per force axis, [Hz] low-pass cut-off (None a third of the time), [s] label error
NOISE = (0.05, 1.0)
FORCE_BIAS = 6.0
TORQUE_BIAS = 0.4
DRIFT_PER_MIN = 1.5
CUTOFF = (5.0, 40.0)
LABEL_ERROR = 0.3
TORQUE_PER_FORCE = 0.1  # [m] torque noise, bias and drift relative to the force's


@dataclass(frozen=True)
class SensorEffects:
    """One real setup: its sampling rate, its F/T sensor and how its person labels phases."""

    rate: float = 50.0  # [Hz] sampling rate of the log
    noise: float = 0.0  # [N] white-noise std on each force axis (a tenth in N m on torques)
    cutoff: float | None = None  # [Hz] first-order low-pass of the sensor; None: unfiltered
    bias: tuple[float, ...] = (0.0,) * 6  # fx fy fz [N], tx ty tz [N m]
    drift: tuple[float, ...] = (0.0,) * 6  # the same, per second
    label_error: float = 0.0  # [s] largest shift of a labelled boundary
    seed: int = 0  # draws the noise and the label shifts

    @classmethod
    def draw(cls, seed: int, rate: float | None = None) -> SensorEffects:
        """A setup drawn from ``seed``: rate log-uniform in ``RATES`` unless given, noise,
        cut-off, bias (up to ``FORCE_BIAS`` N), drift (up to ``DRIFT_PER_MIN`` N/min) and
        label error ``LABEL_ERROR`` s."""
        rng = np.random.default_rng([int(seed), 4242])
        drawn_rate = float(np.exp(rng.uniform(*np.log(RATES))))
        rate = drawn_rate if rate is None else _rate(rate)
        noise = float(rng.uniform(*NOISE))
        filtered = rng.random() < 2.0 / 3.0
        cutoff = float(rng.uniform(*CUTOFF))
        force_bias = rng.uniform(-FORCE_BIAS, FORCE_BIAS, 3)
        force_drift = rng.uniform(-DRIFT_PER_MIN, DRIFT_PER_MIN, 3) / 60.0
        bias = np.concatenate([force_bias, rng.uniform(-TORQUE_BIAS, TORQUE_BIAS, 3)])
        drift = np.concatenate([force_drift, force_drift[::-1] * TORQUE_PER_FORCE])
        return cls(
            rate=float(rate),
            noise=noise,
            cutoff=min(cutoff, 0.4 * rate) if filtered else None,
            bias=tuple(round(float(b), 4) for b in bias),
            drift=tuple(round(float(d), 6) for d in drift),
            label_error=LABEL_ERROR,
            seed=int(seed),
        )

    def as_dict(self) -> dict[str, Any]:
        """What was applied, JSON-ready (the demonstration's ``meta["sensor_effects"]``)."""
        out = asdict(self)
        out["bias"], out["drift"] = list(self.bias), list(self.drift)
        return out

    def apply(self, demo: Demonstration) -> Demonstration:
        """The demonstration as this setup would have logged it (see the module docstring)."""
        _rate(self.rate)
        if not demo.has("t") or len(demo) < 2:
            raise DemonstrationError(
                f"{demo.name} needs a 't' column and two rows to be resampled; record one "
                "with `repertoire record manip`"
            )
        rng = np.random.default_rng([self.seed, 977])
        columns, t = resample(demo, self.rate)
        wrench = [n for n in FORCE + TORQUE if n in columns]
        for k, name in enumerate(FORCE + TORQUE):
            if name not in columns:
                continue
            scale = 1.0 if name in FORCE else TORQUE_PER_FORCE
            values = np.asarray(columns[name], dtype=float)
            values = values + rng.normal(0.0, self.noise * scale, len(values))
            if self.cutoff is not None:
                values = low_pass(values, self.cutoff, 1.0 / self.rate)
            columns[name] = values + self.bias[k] + self.drift[k] * (t - t[0])
        shifts: list[float] = []
        if "label" in columns and self.label_error > 0:
            columns["label"], shifts = shift_labels(t, columns["label"], self.label_error, rng)
        meta = dict(demo.meta)
        meta["rate"] = float(self.rate)
        meta["sensor_effects"] = {
            **self.as_dict(),
            "wrench_columns": wrench,
            "label_shifts": [round(s, 4) for s in shifts],
            "resampled_from": float(demo.rate),
        }
        return Demonstration.from_columns(columns, meta, MANIP)


def low_pass(values: np.ndarray, cutoff: float, step: float) -> np.ndarray:
    """First-order low-pass (exponential smoothing) at ``cutoff`` Hz, starting settled."""
    alpha = 1.0 - math.exp(-2.0 * math.pi * cutoff * step)
    out, _ = lfilter([alpha], [1.0, alpha - 1.0], values, zi=[(1.0 - alpha) * values[0]])
    return np.asarray(out)


def resample(demo: Demonstration, rate: float) -> tuple[dict[str, Any], np.ndarray]:
    """The demonstration's columns on a uniform grid at ``rate`` Hz, and the new times.

    Float columns are interpolated linearly (quaternions renormalised); text, boolean and
    whole-number columns hold the last original row's value."""
    rate = _rate(rate)
    t0 = np.asarray(demo.column("t"), dtype=float)
    t = t0[0] + np.arange(math.floor((t0[-1] - t0[0]) * rate + 1e-9) + 1) / rate
    held = np.clip(np.searchsorted(t0, t + 1e-9, side="right") - 1, 0, len(t0) - 1)
    columns: dict[str, Any] = {}
    for name in demo.columns:
        column = demo.table.column(name)
        kind = column.type
        if name == "t":
            columns[name] = t
        elif pa.types.is_floating(kind):
            values = column.to_numpy(zero_copy_only=False).astype(float)
            columns[name] = np.interp(t, t0, values)
        else:
            columns[name] = column.combine_chunks().take(pa.array(held))
    if all(q in columns for q in QUATERNION):
        q = np.column_stack([columns[n] for n in QUATERNION])
        q /= np.maximum(np.linalg.norm(q, axis=1, keepdims=True), 1e-12)
        for k, n in enumerate(QUATERNION):
            columns[n] = q[:, k]
    return columns, t


def shift_labels(
    t: np.ndarray, labels: Any, error: float, rng: np.random.Generator
) -> tuple[pa.Array, list[float]]:
    """Labels with every boundary moved by uniform(-error, error) seconds, kept in order (each
    segment keeps at least one row); returns them and the shifts drawn."""
    if error < 0:
        raise ParameterError(f"label error must be >= 0 s, got {error}", param="label_error")
    values = np.asarray(pa.array(labels).to_pylist(), dtype=object)
    change = np.flatnonzero(values[1:] != values[:-1]) + 1
    if not len(change):
        return pa.array(values.tolist()), []
    shifts = rng.uniform(-error, error, len(change))
    starts = np.searchsorted(t, t[change] + shifts)
    starts = np.clip(starts, 1, len(t) - 1)
    for k in range(len(starts)):  # keep order: each segment at least one row long
        low = starts[k - 1] + 1 if k else 1
        high = len(t) - (len(starts) - k)
        starts[k] = min(max(starts[k], low), high)
    source = np.concatenate([[0], change])
    segment = np.searchsorted(starts, np.arange(len(t)), side="right")
    return pa.array(values[source[segment]].tolist()), [float(s) for s in shifts]


def _rate(value: Any) -> float:
    """``value`` as a sampling rate [Hz] >= 1; ParameterError naming it otherwise."""
    if isinstance(value, bool) or not isinstance(value, int | float) or not value >= 1.0:
        raise ParameterError(f"rate must be a number of Hz >= 1, got {value!r}", param="rate")
    return float(value)
