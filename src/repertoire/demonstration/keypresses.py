"""MOVE_CAMERA's demonstration: the arrow keys a person pressed to point the pan-tilt head.

    >>> presses = point_camera((0.0, 0.0), pan_tilt_towards(pivot, cup, base_yaw=0.0), seed=4)
    >>> write_key_presses("look.csv", presses)
    >>> camera_angles(read_key_presses("look.csv"))          # (pan, tilt) [rad]

The paper: "the user is asked to rotate the camera to the desired direction using the
keyboard". The file is a CSV with the header ``t,key`` and one row per press: ``t`` seconds
from the start (finite, >= 0, strictly increasing) and ``key`` one of ``left``, ``right``,
``up``, ``down``::

    t,key
    0.512,left
    0.771,left
    1.034,up

Conventions (radians): pan is about the world z axis, relative to the base's heading, positive
to the left (counter-clockwise seen from above); tilt is positive looking up, 0 level. Each
press turns the head one step (``step_deg``, 2 degrees by default) from where it is, and the
head stops at its limits (``PAN_RANGE``, ``TILT_RANGE`` unless given).
"""

from __future__ import annotations

import csv
import io
import logging
import math
import os
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from repertoire.errors import DemonstrationError, ParameterError, RepertoireError
from repertoire.files import write_text

log = logging.getLogger(__name__)

#: the arrow keys and what one press does: (pan steps, tilt steps)
KEYS: dict[str, tuple[int, int]] = {"left": (1, 0), "right": (-1, 0), "up": (0, 1), "down": (0, -1)}
HEADER = ("t", "key")
STEP_DEG = 2.0  # [deg] one press turns the head this far
PAN_RANGE = (math.radians(-100.0), math.radians(100.0))  # [rad] the head's pan limits
TILT_RANGE = (math.radians(-30.0), math.radians(90.0))  # [rad] and tilt limits
TAP_GAP = (0.15, 0.4)  # [s] between a person's taps
FIRST_TAP = (0.3, 0.8)  # [s] from the start to the first tap
ONE_TOO_MANY = 0.3  # how often a person presses once too many on an axis, then back


@dataclass(frozen=True)
class KeyPress:
    """One arrow key press: when (seconds from the start) and which key."""

    t: float
    key: str


def read_key_presses(path: str | os.PathLike[str]) -> list[KeyPress]:
    """The key presses in ``path`` (a ``t,key`` CSV), or DemonstrationError naming the problem."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise DemonstrationError(
            f"{path} does not exist; record the key presses first (write_key_presses)"
        ) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise DemonstrationError(
            f"cannot read {path} ({type(exc).__name__}); give a UTF-8 t,key CSV file"
        ) from None
    lines = enumerate(csv.reader(io.StringIO(text)), 1)
    rows = [(n, row) for n, row in lines if any(cell.strip() for cell in row)]
    if not rows:
        raise DemonstrationError(f"{path} is empty; it needs the header t,key and one row a press")
    line, header = rows[0]
    if tuple(cell.strip() for cell in header) != HEADER:
        raise DemonstrationError(
            f"{path} line {line}: the header is {','.join(header)!r}; the first line must be t,key"
        )
    if len(rows) == 1:
        raise DemonstrationError(f"{path} holds no key presses; press at least one arrow key")
    presses = []
    for line, row in rows[1:]:
        if len(row) != 2:
            raise DemonstrationError(
                f"{path} line {line} has {len(row)} fields; write one press a line as t,key"
            )
        presses.append(KeyPress(_seconds(row[0]), row[1].strip()))
        _check_press(presses, f"{path} line {line}", DemonstrationError)
    return presses


def write_key_presses(path: str | os.PathLike[str], presses: Iterable[KeyPress]) -> Path:
    """Write ``presses`` to ``path`` as a ``t,key`` CSV, atomically; ParameterError if invalid."""
    checked: list[KeyPress] = []
    for k, press in enumerate(presses):
        checked.append(press)
        _check_press(checked, f"key press {k}", ParameterError)
    if not checked:
        raise ParameterError("there are no key presses to write; press at least one arrow key")
    lines = [",".join(HEADER)] + [f"{float(p.t)!r},{p.key}" for p in checked]
    return write_text(path, "\n".join(lines) + "\n")


def _check_press(presses: list[KeyPress], where: str, error: type[RepertoireError]) -> None:
    """Raise ``error`` unless the last press has a known key and a valid, later time."""
    press = presses[-1]
    if press.key not in KEYS:
        raise error(f"{where}: unknown key {press.key!r}; use one of {', '.join(KEYS)}")
    t = _seconds(press.t)
    if not (math.isfinite(t) and t >= 0):
        raise error(f"{where}: the time {press.t!r} is not a finite number of seconds >= 0; fix t")
    if len(presses) > 1 and not t > _seconds(presses[-2].t):
        raise error(
            f"{where}: t = {t:g} s does not come after the press before ({presses[-2].t:g} s); "
            "times must increase"
        )


def camera_angles(
    presses: Iterable[KeyPress],
    *,
    step_deg: float = STEP_DEG,
    start: tuple[float, float] = (0.0, 0.0),
    pan_range: tuple[float, float] = PAN_RANGE,
    tilt_range: tuple[float, float] = TILT_RANGE,
) -> tuple[float, float]:
    """The (pan, tilt) [rad] the head points to after ``presses`` from ``start`` [rad].

    Left is +pan, up is +tilt; each press turns one ``step_deg`` step and the head stops at
    ``pan_range`` and ``tilt_range`` (clipped press by press, as a real head stops at its
    limit: a press back from the limit moves it at once).
    """
    step = math.radians(_positive(step_deg, "step_deg"))
    lows, highs = zip(_range(pan_range, "pan_range"), _range(tilt_range, "tilt_range"), strict=True)
    angles = np.asarray(start, dtype=float)
    if angles.shape != (2,) or not (
        np.isfinite(angles).all() and np.all(angles >= lows) and np.all(angles <= highs)
    ):
        raise ParameterError(
            f"the start direction {start!r} must be (pan, tilt) in radians within the head's "
            f"ranges pan {pan_range} and tilt {tilt_range}"
        )
    for k, press in enumerate(presses):
        if press.key not in KEYS:
            raise ParameterError(
                f"key press {k}: unknown key {press.key!r}; use one of {', '.join(KEYS)}"
            )
        angles = np.clip(angles + step * np.array(KEYS[press.key]), lows, highs)
    return float(angles[0]), float(angles[1])


def point_camera(
    current: tuple[float, float],
    wanted: tuple[float, float],
    *,
    seed: int,
    step_deg: float = STEP_DEG,
) -> list[KeyPress]:
    """The keys a person presses to turn the head from ``current`` to ``wanted`` (pan, tilt)
    [rad], watching the screen: taps 0.15-0.4 s apart, sometimes once too many then back,
    until the camera is within half a step (so within one step) of ``wanted`` on each axis.

    The person works on one axis, then the other (the larger turn first, mostly). The presses
    assume the head does not reach a limit on the way. No presses if already there.
    """
    step = math.radians(_positive(step_deg, "step_deg"))
    here, goal = np.asarray(current, dtype=float), np.asarray(wanted, dtype=float)
    if here.shape != (2,) or goal.shape != (2,) or not np.isfinite([*here, *goal]).all():
        raise ParameterError("current and wanted must each be (pan, tilt): two finite radians")
    rng = np.random.default_rng([int(seed), 6151])
    taps = np.rint((goal - here) / step).astype(int)  # presses per axis to the nearest step
    order = [0, 1] if abs(taps[0]) >= abs(taps[1]) else [1, 0]
    if rng.random() < 0.2:
        order.reverse()
    names = (("left", "right"), ("up", "down"))
    keys: list[str] = []
    for axis in order:
        n = int(taps[axis])
        if n == 0:
            continue
        toward, back = names[axis] if n > 0 else names[axis][::-1]
        keys += [toward] * abs(n)
        if rng.random() < ONE_TOO_MANY:
            keys += [toward, back]
    t = float(rng.uniform(*FIRST_TAP))
    presses = []
    for key in keys:
        presses.append(KeyPress(round(t, 3), key))
        t += float(rng.uniform(*TAP_GAP))
    log.debug("point_camera: %d presses over %.1f s", len(presses), t)
    return presses


def pan_tilt_towards(
    pivot: Sequence[float] | np.ndarray, point: Sequence[float] | np.ndarray, base_yaw: float
) -> tuple[float, float]:
    """The (pan, tilt) [rad] that make a head at ``pivot`` look at the world ``point``.

    Pan is the bearing of ``point`` about world z minus the base's heading ``base_yaw``,
    wrapped to [-pi, pi) and positive to the left; tilt is its elevation, positive above the
    pivot, in [-pi/2, pi/2]. Straight above or below the pivot the pan is 0 (any pan looks
    there).
    """
    delta = np.asarray(point, dtype=float) - np.asarray(pivot, dtype=float)
    if delta.shape != (3,) or not (np.isfinite(delta).all() and math.isfinite(base_yaw)):
        raise ParameterError("pivot and point must be (x, y, z) and base_yaw a number, all finite")
    horizontal = math.hypot(delta[0], delta[1])
    if horizontal == 0.0 and delta[2] == 0.0:
        raise ParameterError("the point is the head's pivot itself; give a point to look at")
    bearing = math.atan2(delta[1], delta[0]) if horizontal > 1e-12 else base_yaw
    pan = (bearing - base_yaw + math.pi) % (2 * math.pi) - math.pi
    return float(pan), float(math.atan2(delta[2], horizontal))


def _seconds(value: object) -> float:
    """``value`` as a float, NaN when it is not a number."""
    try:
        return float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        return math.nan


def _positive(value: float, name: str) -> float:
    if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
        raise ParameterError(f"{name} must be a finite number of degrees > 0, got {value!r}")
    return float(value)


def _range(bounds: tuple[float, float], name: str) -> tuple[float, float]:
    lo, hi = (float(b) for b in bounds)
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise ParameterError(f"{name} must be (low, high) radians with low < high, got {bounds!r}")
    return lo, hi
