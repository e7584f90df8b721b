"""The feature pool of behavior recognition: virtual sensors over a sliding window of time.

    $ repertoire record manip --task door --seed 1 --out door.parquet

    >>> from repertoire.demonstration.dataset import Demonstration
    >>> from repertoire.learning.features import extract
    >>> table = extract(Demonstration.read("door.parquet"), window_s=0.2)
    >>> table.X.shape, table.columns[:3], table.missing     # (T, F), ['plane', 'line', ...], {}

Each ``Feature`` declares the demonstration channels it reads, so a demonstration that holds
only some of them (say position and velocity, no wrist force) gets every feature it can and
``FeatureTable.missing`` names the rest. The channel names are not spelled out here: they are
column groups of the manipulation schema (``demonstration.columns.MANIP``), declared once there.
The paper's four (plane, eq. 2; line, eq. 3; velocity, eq. 4; force, eq. 5) come first, then
the ones a careful engineer adds: torque, angular velocity, norms, tool-frame twists (rotated
by ``world.geometry.rotate``), force-velocity relations, the operator's command and how far the
constrained robot departs from it, and window means and spreads of the noisy channels.

Rates: the window is in seconds (``window_s``, 0.2 s: the paper's 10 samples at 50 Hz) and
becomes n samples from the demonstration's own time step (``time_step``); eqs. 2-3 compare
normals ``LAG_S`` seconds apart rather than one sample apart; rates of change are divided by
the real time. So the same motion logged at 50 or 500 Hz gives the same features. Force and
torque: a real F/T sensor is not zeroed and drifts, so every force and torque feature reads the
wrench minus its bias estimated from the stand-stills (``wrench_baseline``), and
``force-change`` is a rate of change no bias can move. Planar recordings (x, y only) get the
``-xy`` forms of the geometric and speed features; the features needing z are listed missing.

Everything is vectorized over the whole demonstration. Window features at row i use the rows
max(0, i - n + 1) .. i, so the first rows use the partial window and X has one row per sample:

    positions (T, 3) --edge pad + mask--> windows (T, n, 3) --weighted scatter--> (T, 3, 3)
        --batched eigh--> normals, directions, spreads --|n_i . n_{i-1}|--> plane, line, ...
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from repertoire.demonstration.columns import MANIP
from repertoire.errors import DemonstrationError, ParameterError, UnknownNameError
from repertoire.world.geometry import rotate

log = logging.getLogger(__name__)

XYZ = ("x", "y", "z")  # column suffixes of the three-part features (velocity.x, ...)
#: the demonstration channels the features read, named by their group in the MANIP schema
TIME = tuple(MANIP.names(group="t"))
POSITION = tuple(MANIP.names(group="ee.position"))  # world frame
QUATERNION = tuple(MANIP.names(group="ee.orientation"))  # world <- tool, w first
VELOCITY = tuple(MANIP.names(group="ee.velocity"))  # world frame
ANGULAR = tuple(MANIP.names(group="ee.angular"))  # world frame
FORCE = tuple(MANIP.names(group="wrench.force"))  # tool frame
TORQUE = tuple(MANIP.names(group="wrench.torque"))  # tool frame
COMMAND = tuple(MANIP.names(group="cmd", unit="m/s"))  # world frame
COMMAND_ANGULAR = tuple(MANIP.names(group="cmd", unit="rad/s"))  # world frame
GRIPPER = tuple(MANIP.names(group="gripper"))

PLANAR = POSITION[:2]  # ee.x, ee.y: what a planar (tabletop, whiteboard) recording holds
PLANAR_VELOCITY = VELOCITY[:2]

Channels = Mapping[str, np.ndarray]
#: the channel-dict key of the time step [s] (a one-element array), set by ``extract``
STEP_KEY = "__step__"
#: [s] default feature window (10 samples at the paper's 50 Hz)
WINDOW_S = 0.2
#: [s] how far apart the successive normals / directions of eqs. 2-3 are (1 sample at 50 Hz)
LAG_S = 0.02
#: [Hz] the rate assumed for a table with neither a 't' column nor a rate
DEFAULT_RATE = 50.0
#: [m/s] speed above which the tool counts as moving, and [s] cap of the idle time
MOVING_SPEED = 0.005
IDLE_CAP = 3.0
#: bias estimation: [s] least stand-still to trust, [N/s] largest plausible drift (2.4 N/min),
#: [N] slack on top (noise on the two medians), [m] torque gates relative to the force's
MIN_QUIET_S = 0.3
MAX_DRIFT = 0.04
DRIFT_SLACK = 0.5
TORQUE_SCALE = 0.1


@dataclass(frozen=True)
class Feature:
    """One virtual sensor: the channels it needs and how to compute its (T, width) columns."""

    name: str
    channels: tuple[str, ...]
    width: int
    compute: Callable[[Channels, int], np.ndarray]  # (channels, window) -> (T, width)
    parts: tuple[str, ...] = ()  # column suffixes when width > 1 ("x", "y", "z")
    doc: str = ""

    @property
    def columns(self) -> list[str]:
        """Column names of this feature in a FeatureTable (``velocity.x``, or ``plane``)."""
        if self.width == 1:
            return [self.name]
        parts = self.parts or tuple(str(k) for k in range(self.width))
        return [f"{self.name}.{p}" for p in parts]


@dataclass
class FeatureTable:
    """Features of one demonstration: one row per sample, one column per feature component."""

    X: np.ndarray  # (T, F) float64
    columns: list[str]
    features: list[str]  # feature names computed, in pool order
    missing: dict[str, list[str]] = field(default_factory=dict)  # feature -> missing channels

    def select(self, columns: Sequence[str]) -> np.ndarray:
        """The (T, len(columns)) block of the named columns, in that order."""
        index = {c: k for k, c in enumerate(self.columns)}
        return self.X[:, [index[c] for c in columns]]


# -- helpers -------------------------------------------------------------------------------------
def _raw(data: Channels, names: Sequence[str]) -> np.ndarray:
    return np.column_stack([np.asarray(data[n], dtype=float) for n in names])


def _stack(data: Channels, names: Sequence[str]) -> np.ndarray:
    """The (T, len(names)) channels; the wrist force and torque with their bias removed."""
    if tuple(names) in (FORCE, TORQUE):
        return _unbiased(data, tuple(names))
    return _raw(data, names)


def _step(data: Channels) -> float:
    """The time step [s] of the channels (their median dt), kept under ``STEP_KEY``."""
    return float(np.asarray(data[STEP_KEY]).reshape(-1)[0])


def _lag(data: Channels) -> int:
    """Samples spanning ``LAG_S`` seconds (at least 1): the step of the successive cosines."""
    return max(1, round(LAG_S / _step(data)))


def _speed(data: Channels) -> np.ndarray | None:
    """|v| from whichever linear velocity channels there are (x, y for a planar file)."""
    present = [n for n in VELOCITY if n in data]
    if not present:
        return None
    return np.linalg.norm(_raw(data, present), axis=1)


def wrench_baseline(
    t: np.ndarray, values: np.ndarray, speed: np.ndarray | None, scale: float = 1.0
) -> tuple[np.ndarray, dict[str, Any]]:
    """The sensor's bias at every row (T, d), estimated from the demonstration's stand-stills.

    A real wrist F/T sensor is not zeroed: it reads a constant offset of several newtons that
    drifts slowly (about 1 N/min). The tool is out of contact while it stands still before its
    first motion, so the median reading there (at least ``MIN_QUIET_S`` seconds of it) is the
    bias at the start. When the demonstration also ends standing still, the median there is the
    bias at the end, accepted only if it differs from the start by no more than a plausible
    drift (``MAX_DRIFT`` N/s times the time between them, plus ``DRIFT_SLACK``, both times
    ``scale``: ``TORQUE_SCALE`` for torques; a larger gap is a contact held to the end); the
    baseline is then the straight line between the two, else the start's bias. Without a
    stand-still at the start (or without velocities) the baseline is zero: the readings are
    taken as zeroed. Returns the baseline and what was estimated.
    """
    rows = len(values)
    zero = np.zeros_like(values)
    if speed is None or rows < 3:
        return zero, {"method": "none (no tool velocity to find a stand-still)"}
    still = _window_mean(speed, max(1, round(WINDOW_S / _median_step(t))))[:, 0]
    still = still < MOVING_SPEED
    moving = np.flatnonzero(~still)
    if len(moving) == 0:
        return np.repeat(np.median(values, axis=0)[None], rows, axis=0), {"method": "all still"}
    first, last = int(moving[0]), int(moving[-1])
    if t[first] - t[0] < MIN_QUIET_S:
        return zero, {"method": "none (no stand-still before the first motion)"}
    start = np.median(values[:first], axis=0)
    baseline = np.repeat(start[None], rows, axis=0)
    info: dict[str, Any] = {"method": "start", "start": start.round(4).tolist()}
    if t[-1] - t[last] >= MIN_QUIET_S:
        end = np.median(values[last + 1 :], axis=0)
        span = float(t[last + 1] - t[first - 1]) if last + 1 < rows else 0.0
        if span > 0 and np.all(np.abs(end - start) <= scale * (MAX_DRIFT * span + DRIFT_SLACK)):
            mid_a, mid_b = 0.5 * (t[0] + t[first - 1]), 0.5 * (t[last + 1] + t[-1])
            w = np.clip((t - mid_a) / max(mid_b - mid_a, 1e-9), 0.0, 1.0)[:, None]
            baseline = start[None] + w * (end - start)[None]
            info.update(method="start and end", end=end.round(4).tolist())
    return baseline, info


def _median_step(t: np.ndarray) -> float:
    steps = np.diff(np.asarray(t, dtype=float))
    step = float(np.median(steps)) if len(steps) else 0.0
    return step if step > 0 and np.isfinite(step) else 1.0 / DEFAULT_RATE


def _unbiased(data: Channels, names: tuple[str, ...]) -> np.ndarray:
    """Force or torque minus its estimated bias (``wrench_baseline``), cached per group."""
    key = ("__unbiased__", names)
    cached = data.get(key) if isinstance(data, dict) else None
    if cached is None:
        values = _raw(data, names)
        t = (
            np.asarray(data[TIME[0]], dtype=float)
            if TIME[0] in data
            else np.arange(len(values)) * _step(data)
        )
        scale = 1.0 if names == FORCE else TORQUE_SCALE
        baseline, _ = wrench_baseline(t, values, _speed(data), scale)
        cached = values - baseline
        if isinstance(data, dict):
            data[key] = cached
    return cached


def _windows(values: np.ndarray, window: int) -> tuple[np.ndarray, np.ndarray]:
    """(T, n, d) trailing windows (edge padded at the start) and their (T, n) validity mask."""
    n = max(1, int(window))
    padded = np.concatenate([np.repeat(values[:1], n - 1, axis=0), values], axis=0)
    view = np.lib.stride_tricks.sliding_window_view(padded, n, axis=0)  # (T, d, n)
    rows = np.arange(len(values))[:, None] - (n - 1) + np.arange(n)[None, :]
    return np.moveaxis(view, -1, 1), rows >= 0


def _window_mean(values: np.ndarray, window: int) -> np.ndarray:
    """Mean over the trailing (partial) window, via cumulative sums: O(T)."""
    values = values.reshape(len(values), -1)
    csum = np.cumsum(np.vstack([np.zeros((1, values.shape[1])), values]), axis=0)
    rows = np.arange(1, len(values) + 1)
    lo = np.maximum(rows - int(window), 0)
    return (csum[rows] - csum[lo]) / (rows - lo)[:, None]


def _window_std(values: np.ndarray, window: int) -> np.ndarray:
    """Standard deviation over the trailing (partial) window."""
    values = values.reshape(len(values), -1)
    shift = values[:1]  # keeps the cumulative sums small
    mean = _window_mean(values - shift, window)
    square = _window_mean((values - shift) ** 2, window)
    return np.sqrt(np.maximum(square - mean**2, 0.0))


def _scatter(positions: np.ndarray, window: int) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues (T, 3) ascending and eigenvectors (T, 3, 3) of each window's scatter M^T M."""
    view, mask = _windows(positions - positions.mean(axis=0), window)
    weight = mask.astype(float)
    count = weight.sum(axis=1)
    mean = np.einsum("tn,tnd->td", weight, view) / count[:, None]
    centred = (view - mean[:, None, :]) * weight[:, :, None]
    scatter = np.einsum("tnd,tne->tde", centred, centred)
    return np.linalg.eigh(scatter)  # eigh of M^T M == SVD of M: V, sigma^2


def _cached_scatter(
    data: Channels, window: int, names: tuple[str, ...] = ()
) -> tuple[np.ndarray, np.ndarray]:
    """One eigen-decomposition per window, kept in the channel dict for the geometric features."""
    names = names or POSITION
    key = ("__scatter__", window, names)
    cached = data.get(key) if isinstance(data, dict) else None
    if cached is None:
        cached = _scatter(_stack(data, names), window)
        if isinstance(data, dict):
            data[key] = cached
    return cached


def _successive_cosine(vectors: np.ndarray, lag: int = 1) -> np.ndarray:
    """|v_i . v_{i-lag}| for unit vectors, 1 in the first ``lag`` rows (eqs. 2-3).

    ``lag`` is ``LAG_S`` seconds in samples, so the cosine compares normals the same time apart
    whatever the rate (at 500 Hz successive windows overlap in 99 of 100 rows and would always
    look parallel)."""
    out = np.ones(len(vectors))
    if lag < len(vectors):
        out[lag:] = np.abs(np.einsum("td,td->t", vectors[lag:], vectors[:-lag]))
    return out[:, None]


def _orientation(data: Channels) -> np.ndarray:
    """(T, 4) world <- tool quaternions, w first; an all-zero row (no orientation): identity."""
    q = _stack(data, QUATERNION)
    q[np.linalg.norm(q, axis=1) < 1e-12] = (1.0, 0.0, 0.0, 0.0)
    return q


def _to_tool(data: Channels, vectors: np.ndarray) -> np.ndarray:
    """World-frame vectors in the tool frame, R(q)^T v."""
    return rotate(_orientation(data), vectors, inverse=True)


def _to_world(data: Channels, vectors: np.ndarray) -> np.ndarray:
    """Tool-frame vectors in the world frame, R(q) v."""
    return rotate(_orientation(data), vectors)


def _norm(data: Channels, names: Sequence[str]) -> np.ndarray:
    return np.linalg.norm(_stack(data, names), axis=1)[:, None]


# -- feature computations ------------------------------------------------------------------------
def _plane(data: Channels, window: int) -> np.ndarray:
    return _successive_cosine(_cached_scatter(data, window)[1][:, :, 0], _lag(data))


def _line(data: Channels, window: int) -> np.ndarray:
    return _successive_cosine(_cached_scatter(data, window)[1][:, :, 2], _lag(data))


def _line_xy(data: Channels, window: int) -> np.ndarray:
    return _successive_cosine(_cached_scatter(data, window, PLANAR)[1][:, :, 1], _lag(data))


def _straightness_xy(data: Channels, window: int) -> np.ndarray:
    sigma = np.sqrt(np.maximum(_cached_scatter(data, window, PLANAR)[0], 0.0))
    return (sigma[:, 0] / np.maximum(sigma[:, 1], 1e-9))[:, None]


def _extent_xy(data: Channels, window: int) -> np.ndarray:
    values, _ = _cached_scatter(data, window, PLANAR)
    count = np.minimum(np.arange(1, len(values) + 1), window)
    return np.sqrt(np.maximum(values[:, 1], 0.0) / count)[:, None]


def _change(names: tuple[str, ...]) -> Callable[[Channels, int], np.ndarray]:
    """|window mean now - window mean one window ago| / window seconds: a rate of change [/s]
    that a constant bias cannot move (and a slow drift hardly)."""

    def compute(data: Channels, window: int) -> np.ndarray:
        mean = _window_mean(_raw(data, names), window)
        before = np.concatenate([np.repeat(mean[:1], window, axis=0), mean[:-window]])
        return (np.linalg.norm(mean - before, axis=1) / (window * _step(data)))[:, None]

    return compute


def _flatness(data: Channels, window: int) -> np.ndarray:
    sigma = np.sqrt(np.maximum(_cached_scatter(data, window)[0], 0.0))
    top = np.maximum(sigma[:, 2:3], 1e-9)
    return np.column_stack([sigma[:, 0] / top[:, 0], sigma[:, 1] / top[:, 0]])


def _extent(data: Channels, window: int) -> np.ndarray:
    values, _ = _cached_scatter(data, window)
    count = np.minimum(np.arange(1, len(values) + 1), window)
    return np.sqrt(np.maximum(values[:, 2], 0.0) / count)[:, None]


def _power(data: Channels, window: int) -> np.ndarray:
    force = _to_world(data, _stack(data, FORCE))
    return np.einsum("td,td->t", force, _stack(data, VELOCITY))[:, None]


def _force_velocity_cosine(data: Channels, window: int) -> np.ndarray:
    force = _window_mean(_to_world(data, _stack(data, FORCE)), window)
    velocity = _window_mean(_stack(data, VELOCITY), window)
    scale = np.linalg.norm(force, axis=1) * np.linalg.norm(velocity, axis=1)
    dot = np.einsum("td,td->t", force, velocity)
    return np.where(scale > 1e-9, dot / np.maximum(scale, 1e-12), 0.0)[:, None]


def _gap(
    command: tuple[str, ...], measured: tuple[str, ...]
) -> Callable[[Channels, int], np.ndarray]:
    def compute(data: Channels, window: int) -> np.ndarray:
        diff = _stack(data, command) - _stack(data, measured)
        return _window_mean(np.linalg.norm(diff, axis=1), window)

    return compute


def _plain(names: tuple[str, ...]) -> Callable[[Channels, int], np.ndarray]:
    return lambda data, window: _stack(data, names)


def _plain_norm(names: tuple[str, ...]) -> Callable[[Channels, int], np.ndarray]:
    return lambda data, window: _norm(data, names)


def _mean_norm(names: tuple[str, ...]) -> Callable[[Channels, int], np.ndarray]:
    return lambda data, window: _window_mean(_norm(data, names), window)


def _std_norm(names: tuple[str, ...]) -> Callable[[Channels, int], np.ndarray]:
    return lambda data, window: _window_std(_norm(data, names), window)


def _mean_of(names: tuple[str, ...]) -> Callable[[Channels, int], np.ndarray]:
    return lambda data, window: _window_mean(_stack(data, names), window)


def _tool(names: tuple[str, ...]) -> Callable[[Channels, int], np.ndarray]:
    return lambda data, window: _window_mean(_to_tool(data, _stack(data, names)), window)


def _axial_lateral(names: tuple[str, ...], tool: bool) -> Callable[[Channels, int], np.ndarray]:
    """Window mean of the tool-z component (signed) and of the tool-xy magnitude."""

    def compute(data: Channels, window: int) -> np.ndarray:
        vectors = _stack(data, names)
        if tool:
            vectors = _to_tool(data, vectors)
        pair = np.column_stack([vectors[:, 2], np.hypot(vectors[:, 0], vectors[:, 1])])
        return _window_mean(pair, window)

    return compute


def _axis_cosines(data: Channels, window: int) -> np.ndarray:
    """Cosines of the window-mean force and velocity with the tool axis (0 when negligible)."""
    force = _window_mean(_stack(data, FORCE), window)
    velocity = _window_mean(_to_tool(data, _stack(data, VELOCITY)), window)
    out = []
    for vectors, floor in ((force, 0.5), (velocity, MOVING_SPEED)):
        size = np.linalg.norm(vectors, axis=1)
        out.append(np.where(size > floor, vectors[:, 2] / np.maximum(size, 1e-12), 0.0))
    return np.column_stack(out)


def _motion_history(data: Channels, window: int) -> np.ndarray:
    """Whether the tool has moved yet, and seconds since it last moved (capped; cap before)."""
    t = np.asarray(data[TIME[0]], dtype=float)
    names = VELOCITY if all(n in data for n in VELOCITY) else PLANAR_VELOCITY
    moving = np.linalg.norm(_stack(data, names), axis=1) > MOVING_SPEED
    last = np.maximum.accumulate(np.where(moving, np.arange(len(t)), -1))
    ever = last >= 0
    idle = np.where(ever, t - t[np.maximum(last, 0)], IDLE_CAP)
    return np.column_stack([ever.astype(float), np.minimum(idle, IDLE_CAP)])


def _last_motion(data: Channels, window: int) -> np.ndarray:
    """Tool-axis cosine of the window-mean velocity when the tool last moved (0 before)."""
    velocity = _window_mean(_to_tool(data, _stack(data, VELOCITY)), window)
    speed = np.linalg.norm(velocity, axis=1)
    moving = speed > MOVING_SPEED
    last = np.maximum.accumulate(np.where(moving, np.arange(len(speed)), -1))
    cosine = np.where(moving, velocity[:, 2] / np.maximum(speed, 1e-12), 0.0)
    return np.where(last >= 0, cosine[np.maximum(last, 0)], 0.0)[:, None]


def _pool() -> dict[str, Feature]:
    f = [
        Feature(
            "plane",
            POSITION,
            1,
            _plane,
            doc="eq. 2: |cos| between successive normals of the window's best-fit plane",
        ),
        Feature(
            "line",
            POSITION,
            1,
            _line,
            doc="eq. 3: |cos| between successive directions of the window's best-fit line",
        ),
        Feature(
            "flatness",
            POSITION,
            2,
            _flatness,
            ("plane", "line"),
            doc="singular value ratios s_min/s_max and s_mid/s_max of the window",
        ),
        Feature(
            "extent",
            POSITION,
            1,
            _extent,
            doc="RMS spread of the window's points along its main direction [m]",
        ),
        Feature("velocity", VELOCITY, 3, _plain(VELOCITY), XYZ, doc="eq. 4: tool velocity"),
        Feature("force", FORCE, 3, _plain(FORCE), XYZ, doc="eq. 5: wrist force, tool frame"),
        Feature("torque", TORQUE, 3, _plain(TORQUE), XYZ, doc="wrist torque, tool frame"),
        Feature(
            "angular-velocity",
            ANGULAR,
            3,
            _plain(ANGULAR),
            XYZ,
            doc="tool angular velocity, world frame",
        ),
        Feature("speed", VELOCITY, 1, _plain_norm(VELOCITY), doc="|v|"),
        Feature("force-norm", FORCE, 1, _plain_norm(FORCE), doc="|f|"),
        Feature("torque-norm", TORQUE, 1, _plain_norm(TORQUE), doc="|tau|"),
        Feature("angular-speed", ANGULAR, 1, _plain_norm(ANGULAR), doc="|omega|"),
        Feature("speed-mean", VELOCITY, 1, _mean_norm(VELOCITY), doc="window mean of |v|"),
        Feature("force-mean", FORCE, 1, _mean_norm(FORCE), doc="window mean of |f|"),
        Feature("torque-mean", TORQUE, 1, _mean_norm(TORQUE), doc="window mean of |tau|"),
        Feature(
            "angular-speed-mean", ANGULAR, 1, _mean_norm(ANGULAR), doc="window mean of |omega|"
        ),
        Feature("force-spread", FORCE, 1, _std_norm(FORCE), doc="window std of |f|"),
        Feature(
            "velocity-mean", VELOCITY, 3, _mean_of(VELOCITY), XYZ, doc="window mean of the velocity"
        ),
        Feature("force-window", FORCE, 3, _mean_of(FORCE), XYZ, doc="window mean of the force"),
        Feature("torque-window", TORQUE, 3, _mean_of(TORQUE), XYZ, doc="window mean of the torque"),
        Feature(
            "tool-velocity",
            VELOCITY + QUATERNION,
            3,
            _tool(VELOCITY),
            XYZ,
            doc="window mean of the velocity in the tool frame (the constraint frame)",
        ),
        Feature(
            "tool-angular-velocity",
            ANGULAR + QUATERNION,
            3,
            _tool(ANGULAR),
            XYZ,
            doc="window mean of the angular velocity in the tool frame",
        ),
        Feature(
            "power",
            FORCE + VELOCITY + QUATERNION,
            1,
            _power,
            doc="f . v: power the environment puts into the tool [W]",
        ),
        Feature(
            "force-velocity-cosine",
            FORCE + VELOCITY + QUATERNION,
            1,
            _force_velocity_cosine,
            doc="cosine between window-mean force and velocity",
        ),
        Feature(
            "command",
            COMMAND,
            3,
            _plain(COMMAND),
            XYZ,
            doc="the operator's velocity command (the intention)",
        ),
        Feature(
            "command-gap",
            COMMAND + VELOCITY,
            1,
            _gap(COMMAND, VELOCITY),
            doc="window mean of |v_cmd - v|: how much a constraint overrides the operator",
        ),
        Feature(
            "command-angular-gap",
            COMMAND_ANGULAR + ANGULAR,
            1,
            _gap(COMMAND_ANGULAR, ANGULAR),
            doc="window mean of |omega_cmd - omega|",
        ),
        Feature(
            "force-axial",
            FORCE,
            2,
            _axial_lateral(FORCE, tool=False),
            ("axial", "lateral"),
            doc="window mean of tool-z force and of |tool-xy force|: "
            "invariant to the direction of travel",
        ),
        Feature(
            "torque-axial",
            TORQUE,
            2,
            _axial_lateral(TORQUE, tool=False),
            ("axial", "lateral"),
            doc="window mean of tool-z torque and of |tool-xy torque|",
        ),
        Feature(
            "tool-speed",
            VELOCITY + QUATERNION,
            2,
            _axial_lateral(VELOCITY, tool=True),
            ("axial", "lateral"),
            doc="window mean of tool-z velocity and |tool-xy velocity|",
        ),
        Feature(
            "tool-turn",
            ANGULAR + QUATERNION,
            2,
            _axial_lateral(ANGULAR, tool=True),
            ("axial", "lateral"),
            doc="window mean of tool-z and |tool-xy| angular velocity",
        ),
        Feature(
            "axis-cosine",
            FORCE + VELOCITY + QUATERNION,
            2,
            _axis_cosines,
            ("force", "velocity"),
            doc="cosines of force and velocity with the tool axis: "
            "press, pull or slide, whatever the speed or force scale of the teacher",
        ),
        Feature(
            "motion-history",
            TIME + VELOCITY,
            2,
            _motion_history,
            ("moved", "idle"),
            doc="whether the tool has moved yet and seconds since it last moved (capped): "
            "tells a pause inside a behavior from standing still before the task",
        ),
        Feature(
            "last-motion",
            VELOCITY + QUATERNION,
            1,
            _last_motion,
            doc="tool-axis cosine of the last motion: a pause after sliding along the "
            "surface differs from the stop after backing away from it",
        ),
        Feature(
            "force-change",
            FORCE,
            1,
            _change(FORCE),
            doc="|change of the window-mean force over one window| per second [N/s]: "
            "blind to the sensor's bias",
        ),
        Feature(
            "torque-change",
            TORQUE,
            1,
            _change(TORQUE),
            doc="|change of the window-mean torque over one window| per second [N m/s]",
        ),
        Feature(
            "line-xy",
            PLANAR,
            1,
            _line_xy,
            doc="eq. 3 in the x-y plane: |cos| between successive main directions",
        ),
        Feature(
            "straightness-xy",
            PLANAR,
            1,
            _straightness_xy,
            doc="s_min/s_max of the window's x-y points (0 on a line, 1 on a blob)",
        ),
        Feature("extent-xy", PLANAR, 1, _extent_xy, doc="RMS x-y spread along the main direction"),
        Feature(
            "speed-xy",
            PLANAR_VELOCITY,
            1,
            _mean_norm(PLANAR_VELOCITY),
            doc="window mean of |v_xy| (planar recordings)",
        ),
        Feature(
            "motion-history-xy",
            TIME + PLANAR_VELOCITY,
            2,
            _motion_history,
            ("moved", "idle"),
            doc="motion-history from the x-y velocity alone (planar recordings)",
        ),
        Feature("gripper", GRIPPER, 1, _plain(GRIPPER), doc="gripper opening"),
    ]
    return {feature.name: feature for feature in f}


#: Every feature of the pool, by name, in pool order.
FEATURES: dict[str, Feature] = _pool()


def feature_names() -> list[str]:
    """Names of every feature in the pool, in pool order."""
    return list(FEATURES)


# -- extraction ----------------------------------------------------------------------------------
def channels_of(source: Any) -> dict[str, np.ndarray]:
    """The float channels of a Demonstration, Arrow table, pandas DataFrame or mapping."""
    table = getattr(source, "table", source)  # a Demonstration holds an Arrow table
    arrow = hasattr(table, "column_names") and hasattr(table, "column")  # pyarrow.Table

    def get(name: str) -> np.ndarray:
        if arrow:
            return table.column(name).to_numpy(zero_copy_only=False)
        return np.asarray(table[name])

    if arrow:
        names = list(table.column_names)
    elif hasattr(table, "columns") and hasattr(table, "__getitem__"):  # pandas.DataFrame
        names = [str(c) for c in table.columns]
    elif isinstance(table, Mapping):
        names = list(table)
    else:
        raise DemonstrationError(
            f"cannot read channels from a {type(source).__name__}; pass a Demonstration, a "
            "pyarrow Table or a pandas DataFrame"
        )
    out: dict[str, np.ndarray] = {}
    for name in names:
        values = get(name)
        if values.dtype.kind in "fiub":
            out[name] = values.astype(float, copy=False)
    return out


def missing_channels(feature: Feature, available: set[str] | Mapping[str, Any]) -> list[str]:
    """The channels ``feature`` needs that ``available`` lacks."""
    return [c for c in feature.channels if c not in available]


def time_step(source: Any, data: Mapping[str, np.ndarray] | None = None) -> float:
    """The time step [s] of a demonstration: the median dt of its 't' column, else 1 / its rate
    (a Demonstration's metadata), else 1 / ``DEFAULT_RATE``."""
    data = channels_of(source) if data is None else data
    if TIME[0] in data and len(data[TIME[0]]) > 2:
        step = float(np.median(np.diff(np.asarray(data[TIME[0]], dtype=float))))
        if step > 0 and np.isfinite(step):
            return step
    rate = getattr(source, "rate", None)
    if isinstance(rate, int | float) and rate > 0:
        return 1.0 / float(rate)
    return 1.0 / DEFAULT_RATE


def window_samples(window_s: float, step: float, minimum: int = 2) -> int:
    """The number of samples spanning ``window_s`` seconds at time step ``step`` (>= minimum)."""
    return max(int(minimum), round(float(window_s) / float(step)))


def extract(
    demo_or_table: Any, window_s: float = WINDOW_S, features: Sequence[str] | None = None
) -> FeatureTable:
    """Compute the pool's features (or the named ones) the source has channels for.

    ``window_s`` is the trailing feature window in seconds; it becomes samples from the
    demonstration's own time step (``time_step``), so the features mean the same at any rate.
    """
    if not (
        isinstance(window_s, int | float)
        and not isinstance(window_s, bool)
        and np.isfinite(window_s)
        and window_s > 0
    ):
        raise ParameterError(
            f"feature window must be a positive number of seconds, got {window_s!r}",
            param="window_s",
        )
    names = list(FEATURES) if features is None else list(dict.fromkeys(features))
    unknown = [n for n in names if n not in FEATURES]
    if unknown:
        raise UnknownNameError(f"unknown feature {unknown[0]!r}; pick from {', '.join(FEATURES)}")
    data = channels_of(demo_or_table)
    rows = len(next(iter(data.values()))) if data else 0
    if rows == 0:
        raise DemonstrationError(
            "the demonstration has no rows or no numeric columns; "
            "record a run with `repertoire record manip`"
        )
    step = time_step(demo_or_table, data)
    window = min(window_samples(window_s, step, minimum=1), rows)
    for name, values in data.items():
        if not np.all(np.isfinite(values)) and any(name in FEATURES[n].channels for n in names):
            bad = int(np.argmax(~np.isfinite(values)))
            raise DemonstrationError(
                f"column {name!r} holds a non-finite value at row {bad}; "
                "re-record the demonstration or drop that row"
            )
    data[STEP_KEY] = np.array([step])
    blocks, columns, used, missing = [], [], [], {}
    for name in names:
        feature = FEATURES[name]
        lacking = missing_channels(feature, data)
        if lacking:
            missing[name] = lacking
            continue
        block = np.asarray(feature.compute(data, window), dtype=float).reshape(rows, -1)
        if block.shape[1] != feature.width:
            raise AssertionError(
                f"feature {name} gave {block.shape[1]} columns, not {feature.width}"
            )
        blocks.append(block)
        columns.extend(feature.columns)
        used.append(name)
    if missing:
        log.info(
            "features left out for lack of channels: %s",
            ", ".join(f"{n} ({', '.join(c)})" for n, c in missing.items()),
        )
    X = np.hstack(blocks) if blocks else np.zeros((rows, 0))
    return FeatureTable(X=X, columns=columns, features=used, missing=missing)
