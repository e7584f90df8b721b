"""6-D twist devices an operator demonstrates with: a spacemouse model, a keyboard, a script.

    >>> mouse = SpaceMouse(); mouse.feed([350, 0, 0, 0, 0, 0])
    >>> mouse.read().twist                 # array([0.25, 0., 0., 0., 0., 0.]): full push on x
    >>> keys = KeyboardTwist(); keys.press("w"); keys.press("u")
    >>> keys.read().twist                  # x forward and yaw left at the keyboard's speeds

Every device reads as a ``TwistReading``: a 6-D world-frame twist (vx, vy, vz [m/s], wx, wy,
wz [rad/s]) and the set of buttons held. The paper's teacher drove the robot with a 6-DOF
spacemouse whose commands became velocity commands of the end-effector; the behavior fusion
(``behaviors.constraints.fuse``) passes this twist to the axes a behavior leaves free.

Keyboard mapping (``KEYMAP``; lower-case keys, one axis each, held keys add up):

=====  ==========  =====  ==========  =====  =================
key    axis        key    axis        key    axis
=====  ==========  =====  ==========  =====  =================
w / s  +vx / -vx   i / k  +wx / -wx   space  button "gripper"
a / d  +vy / -vy   j / l  +wy / -wy   1..6   buttons "1".."6"
r / f  +vz / -vz   u / o  +wz / -wz
=====  ==========  =====  ==========  =====  =================
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from repertoire.errors import ParameterError

#: Raw full-scale count of a 3Dconnexion SpaceMouse axis (its HID reports are about +-350).
SPACEMOUSE_FULL_SCALE = 350.0

#: Keys of the keyboard mapping: key -> (axis index 0..5, sign).
KEYMAP: dict[str, tuple[int, float]] = {
    "w": (0, 1.0),
    "s": (0, -1.0),
    "a": (1, 1.0),
    "d": (1, -1.0),
    "r": (2, 1.0),
    "f": (2, -1.0),
    "i": (3, 1.0),
    "k": (3, -1.0),
    "j": (4, 1.0),
    "l": (4, -1.0),
    "u": (5, 1.0),
    "o": (5, -1.0),
}
#: Keys that are buttons rather than axes: key -> button name.
KEY_BUTTONS: dict[str, str] = {
    " ": "gripper",
    "space": "gripper",
    **{str(n): str(n) for n in range(1, 7)},
}


@dataclass(frozen=True)
class TwistReading:
    """One device reading: a world-frame twist (6,) and the buttons held."""

    twist: np.ndarray
    buttons: frozenset[str] = frozenset()


class TwistDevice(Protocol):
    """Anything an operator commands a 6-D twist with."""

    def read(self) -> TwistReading:
        """The current twist and buttons."""


def _twist6(values: Sequence[float] | np.ndarray, what: str) -> np.ndarray:
    """``values`` as a finite (6,) float array, or a ParameterError naming ``what``."""
    array = np.asarray(values, dtype=float)
    if array.shape != (6,) or not np.all(np.isfinite(array)):
        raise ParameterError(
            f"{what} must be 6 finite numbers (x, y, z, rx, ry, rz), got {values!r}"
        )
    return array


@dataclass
class SpaceMouse:
    """A spacemouse: raw axis counts -> dead zone -> scaled twist, as its driver would do."""

    max_linear: float = 0.25  # [m/s] at full deflection
    max_angular: float = 0.8  # [rad/s] at full deflection
    dead_zone: float = 0.08  # fraction of full scale that reads as zero (the cap's rest play)
    full_scale: float = SPACEMOUSE_FULL_SCALE  # raw count of a full deflection
    exponent: float = 1.0  # response curve: 1 linear, > 1 finer near the centre
    _raw: np.ndarray = field(default_factory=lambda: np.zeros(6), repr=False)
    _buttons: frozenset[str] = field(default=frozenset(), repr=False)

    def __post_init__(self) -> None:
        if not 0.0 <= self.dead_zone < 1.0:
            raise ParameterError(f"dead_zone must be in [0, 1), got {self.dead_zone}")
        if not (
            self.full_scale > 0
            and self.exponent > 0
            and self.max_linear >= 0
            and self.max_angular >= 0
        ):
            raise ParameterError("full_scale and exponent must be > 0 and the maximum speeds >= 0")

    def feed(self, raw: Sequence[float] | np.ndarray, buttons: Iterable[str] = ()) -> None:
        """Take one raw report: six axis counts and the buttons held."""
        self._raw = _twist6(raw, "a spacemouse report")
        self._buttons = frozenset(buttons)

    def convert(self, raw: np.ndarray) -> np.ndarray:
        """Raw counts to a twist: normalise, clip, cut the dead zone, shape and scale."""
        x = np.clip(np.asarray(raw, dtype=float) / self.full_scale, -1.0, 1.0)
        magnitude = np.maximum(np.abs(x) - self.dead_zone, 0.0) / (1.0 - self.dead_zone)
        shaped = np.sign(x) * magnitude**self.exponent
        return shaped * np.array([self.max_linear] * 3 + [self.max_angular] * 3)

    def counts(self, twist: np.ndarray) -> np.ndarray:
        """The raw counts that read as ``twist`` (the inverse of ``convert``; clipped)."""
        scale = np.array([self.max_linear] * 3 + [self.max_angular] * 3)
        shaped = np.divide(twist, scale, out=np.zeros(6), where=scale > 0)
        magnitude = np.minimum(np.abs(shaped), 1.0) ** (1.0 / self.exponent)
        x = np.where(magnitude > 0, magnitude * (1.0 - self.dead_zone) + self.dead_zone, 0.0)
        return np.sign(shaped) * x * self.full_scale

    def read(self) -> TwistReading:
        """The twist of the last report."""
        return TwistReading(self.convert(self._raw), self._buttons)


@dataclass
class KeyboardTwist:
    """A keyboard as a twist device: each held key of ``KEYMAP`` drives one axis at a set speed."""

    linear_speed: float = 0.1  # [m/s] per held key
    angular_speed: float = 0.4  # [rad/s] per held key
    _held: set[str] = field(default_factory=set, repr=False)

    def press(self, key: str) -> None:
        """A key went down; unknown keys are ignored (as a terminal would)."""
        key = key.lower() if len(key) == 1 else key
        if key in KEYMAP or key in KEY_BUTTONS:
            self._held.add(key)

    def release(self, key: str) -> None:
        """A key went up."""
        self._held.discard(key.lower() if len(key) == 1 else key)

    def release_all(self) -> None:
        """Every key up (focus lost)."""
        self._held.clear()

    def read(self) -> TwistReading:
        """The twist of the held keys (opposite keys cancel) and the buttons held."""
        twist = np.zeros(6)
        for key in self._held:
            if key in KEYMAP:
                axis, sign = KEYMAP[key]
                twist[axis] += sign
        twist *= np.array([self.linear_speed] * 3 + [self.angular_speed] * 3)
        buttons = frozenset(KEY_BUTTONS[k] for k in self._held if k in KEY_BUTTONS)
        return TwistReading(twist, buttons)


@dataclass
class ScriptedTwist:
    """A simulated hand on a spacemouse: an intended twist, with jitter, through the device."""

    device: SpaceMouse = field(default_factory=SpaceMouse)
    jitter: float = 0.0  # std of the hand's tremor, as a fraction of full deflection
    rng: np.random.Generator = field(default_factory=np.random.default_rng, repr=False)
    _intent: np.ndarray = field(default_factory=lambda: np.zeros(6), repr=False)
    _buttons: frozenset[str] = field(default=frozenset(), repr=False)

    def command(self, twist: Sequence[float] | np.ndarray, buttons: Iterable[str] = ()) -> None:
        """What the scripted operator means to do now."""
        self._intent = _twist6(twist, "a scripted twist")
        self._buttons = frozenset(buttons)

    def read(self) -> TwistReading:
        """The intent as the device reports it: counts plus tremor, dead zone, scaling."""
        raw = self.device.counts(self._intent)
        if self.jitter > 0:
            raw = raw + self.rng.normal(0.0, self.jitter * self.device.full_scale, 6)
        return TwistReading(self.device.convert(raw), self._buttons)
