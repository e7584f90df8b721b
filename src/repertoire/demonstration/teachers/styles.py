"""The driving styles a teacher hides in its demonstrations: keep-right/left, center, slalom.

Each style is a ``ScriptedTeacher`` that writes only the ``steer`` hook (plus ``escape`` and
``reset_style`` where it keeps state); the shared pipeline (``scripted.py``) adds the goal,
safety, guard and recovery. They are laser controllers of their own (wall following, corridor
centring), not fusions of the primitives, so the style a learner recovers is really in the data.

    >>> from repertoire.world.mobile import DiffDriveRobot
    >>> from repertoire.world.worlds import load_world
    >>> robot = DiffDriveRobot(load_world("corridor-floor"), sensor_noise=0.01)
    >>> teacher = WallFollower(side="right", distance=0.6)
    >>> obs = robot.reset(seed=0)
    >>> teacher.reset(seed=0)
    >>> for _ in range(2000):
    ...     obs = robot.step(teacher(obs))
    >>> robot.collisions
    0

==========  ==================  ============================================================
spec        class               style
==========  ==================  ============================================================
keep-right  ``WallFollower``    follow the right wall, take every right turn
keep-left   ``WallFollower``    follow the left wall, take every left turn
center      ``CorridorCenter``  keep to the middle; in a junction, the largest gap
slalom      ``Slalom``          the centre line plus a sinusoid of the travelled distance
==========  ==================  ============================================================
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from typing import ClassVar, Literal

import numpy as np

from repertoire.demonstration.teachers.perception import (
    FREE_REACH,
    HEADINGS,
    Surroundings,
    Wall,
    nearest_wall,
)
from repertoire.demonstration.teachers.scripted import ScriptedTeacher
from repertoire.errors import ParameterError
from repertoire.world.geometry import free_path, wrap_angle

log = logging.getLogger(__name__)

_GAP_HALF_WIDTH = 0.5  # [m] half width of the band in which a gap's length is measured
_CORRIDOR_WIDTH = 3.6  # [m] walls farther apart than this make a hall, not a corridor
_CORRIDOR_SKEW = math.radians(35.0)  # left and right wall lines this far apart: no corridor


@dataclass
class WallFollower(ScriptedTeacher):
    """keep-right / keep-left: follow the wall on one side, take every turn on that side.

    With s = -1 (right) or +1 (left), d and alpha the distance and tangent of the nearest wall
    on side s (``nearest_wall``), and W the smoothed local corridor width (between the fitted
    wall lines left and right):

        d_ref = max(min(distance, 0.38 W), min(W / 2, 0.45))    (off centre, never too close)
        theta = alpha + s * sat(k_d (d - d_ref), psi_max)        (PD: distance and wall angle)

    Where the wall ends (a junction, an opening, a door) the nearest point becomes the corner,
    alpha swings toward it and the robot rounds it at d_ref: it turns onto its side. Obstacles
    ahead turn it away from its side. With no wall within 3 m it drives straight on to find one;
    if it circles one small obstacle (a full turn toward its side within 8 m of travel) it
    leaves it, heading straight on for 3 m; trapped in a pocket (``escape``) it follows the
    other wall for 8 m.
    """

    side: Literal["right", "left"] = "right"  # the wall to keep to
    distance: float = 0.6  # [m] desired distance from the robot centre to the wall
    gain: float = 1.5  # k_d [rad/m] heading offset per metre of distance error
    max_offset: float = 0.6  # psi_max [rad] steepest approach to or from the wall

    def __post_init__(self) -> None:
        if self.side not in ("right", "left"):
            raise ParameterError(f"wall follower side must be 'right' or 'left', got {self.side!r}")
        if not (isinstance(self.distance, (int, float)) and 0.3 <= self.distance <= 3.0):
            raise ParameterError(f"wall distance must be 0.3..3 m, got {self.distance!r}")
        super().__post_init__()

    @property
    def name(self) -> str:  # type: ignore[override]
        """keep-right or keep-left."""
        return f"keep-{self.side}"

    def reset_style(self) -> None:
        """Forget the corridor width and any obstacle being left or wall swap."""
        self._width = 2.0
        self._leave_until = -1.0  # odometer until which a circled obstacle is being left
        self._swap_until = -1.0  # odometer until which the other wall is followed

    def escape(self, s: Surroundings) -> None:
        """Follow the other wall for 8 m: a pocket circled one way is left the other way."""
        self._swap_until = s.odometer + 8.0

    def steer(self, s: Surroundings) -> tuple[float, int]:
        """Heading of the wall-following law above."""
        side = 1 if self.side == "left" else -1
        if s.odometer < self._swap_until:
            side = -side
        self._width = _track_width(self._width, s.left, s.right)
        if side * self._map.turned(8.0) > 2 * math.pi:
            self._leave_until = s.odometer + 3.0
            self._map.forget_turns()
            log.debug("%s: circling an obstacle, leaving it", self.name)
        wall = s.wall(side)
        if s.odometer < self._leave_until or wall is None:
            return 0.0, -side
        w = self._width
        d_ref = max(min(self.distance, 0.38 * w), min(w / 2, 0.45))
        return _follow(wall, side, d_ref, self.gain, self.max_offset), -side


@dataclass
class CorridorCenter(ScriptedTeacher):
    """center: keep to the middle of the corridor; where it opens, follow the largest gap.

    Walls are split into left and right of the corridor axis a (tracked while in a corridor, so
    the split does not turn with the robot). With a line fitted to each (heading a_l, a_r and
    distance y_l, y_r from the robot) within 35 deg of parallel and 3.6 m of each other, the axis
    is a = mean(a_l, a_r), the robot's position left of the centre line is y = (y_r - y_l) / 2,
    and

        theta = a + sat(atan(dy*/ds) + k_c (y* - y), psi_max)      y* = 0 for center

    With one wall only (a door or a side corridor on the other side) it holds W/2 - s y* from
    that wall (W: the last measured width). With none, or walls that do not form a corridor (a
    junction), it heads for the largest forward gap for a 1 m wide band, scoring
    free - 0.3 |turn from the committed direction|, and keeps that direction until a corridor is
    found again; equal gaps are broken at random (``reset(seed)``), so it has no side
    preference. In a room or hall (no corridor for 8 m of travel, or a full turn within 15 m)
    it follows the wall of a side drawn at random until it is back in a corridor for a metre.
    """

    name: ClassVar[str] = "center"

    gain: float = 1.5  # k_c [rad/m] heading offset per metre off the target line
    max_offset: float = 0.6  # psi_max [rad]

    def reset_style(self) -> None:
        """Forget the corridor, the committed gap and any wall being followed out of a room."""
        self._width = 2.0
        self._commit: float | None = None  # odometry-frame heading chosen in a junction
        self._open_since: float | None = None  # odometer where the corridor was lost
        self._corridor_since: float | None = None
        self._explore = 0  # side whose wall leads out of a room, 0: none
        self._axis: float | None = None  # odometry-frame heading of the corridor

    def escape(self, s: Surroundings) -> None:
        """Follow a wall out (the other one if already following one)."""
        self._explore = -self._explore or int(self._rng.choice([-1, 1]))
        self._commit = None

    def target(self, s: Surroundings) -> tuple[float, float]:
        """Target position y* left of the centre line [m] and its slope dy*/ds."""
        return 0.0, 0.0

    def steer(self, s: Surroundings) -> tuple[float, int]:
        """Heading of the centring law above."""
        th = float(self._map.pose[2])
        if self._axis is None:
            left, right = s.left, s.right
        else:
            axis = wrap_angle(self._axis - th)
            left = nearest_wall(s.points, 1, axis, distances=s.distances)
            right = nearest_wall(s.points, -1, axis, distances=s.distances)
        corridor = (
            left is not None
            and right is not None
            and _parallel(left, right)
            and left.across + right.across < _CORRIDOR_WIDTH
        )
        self._width = _track_width(self._width, left, right)
        y_star, slope = self.target(s)
        if corridor:
            self._open_since = None
            if self._corridor_since is None:
                self._corridor_since = s.odometer
        else:
            self._axis = None
            self._corridor_since = None
            if self._open_since is None:
                self._open_since = s.odometer
        if self._explore:
            if self._corridor_since is not None and s.odometer - self._corridor_since > 1.0:
                self._explore = 0
                self._map.forget_turns()
            else:
                wall = s.wall(self._explore)
                if wall is None:
                    return 0.0, -self._explore
                d_ref = max(min(0.6, 0.38 * self._width), min(self._width / 2, 0.45))
                heading = _follow(wall, self._explore, d_ref, self.gain, self.max_offset)
                return heading, -self._explore
        if (self._open_since is not None and s.odometer - self._open_since > 8.0) or abs(
            self._map.turned(15.0)
        ) > 2 * math.pi:
            self._explore = int(self._rng.choice([-1, 1]))
            self._commit = None
            log.debug(
                "%s: no corridor here, following the %s wall out",
                self.name,
                "left" if self._explore > 0 else "right",
            )
            return self.steer(s)
        if corridor:
            assert left is not None and right is not None  # a corridor has both walls
            self._commit = None
            axis = wrap_angle(left.direction + wrap_angle(right.direction - left.direction) / 2)
            self._axis = wrap_angle(th + axis)
            y = (right.across - left.across) / 2
            return axis + self._sat(math.atan(slope) + self.gain * (y_star - y)), 0
        for side, wall in ((1, s.left), (-1, s.right)):
            if wall is not None and s.wall(-side) is None and s.free_along(wall.tangent) > 1.5:
                self._commit = None
                d_ref = max(self._width / 2 - side * y_star, 0.45)
                return _follow(wall, side, d_ref, self.gain, self.max_offset), 0
        return self._gap(s), 0

    def _gap(self, s: Surroundings) -> float:
        """The heading of the largest forward gap, sticking to the direction chosen before.

        Gaps are measured for a 1 m wide band, so a corridor beats a door.
        """
        th = float(self._map.pose[2])
        free = np.minimum(s.free, free_path(s.points, HEADINGS, _GAP_HALF_WIDTH, FREE_REACH))
        if self._commit is None:
            score = free - 0.3 * np.abs(HEADINGS)
            best = np.flatnonzero(score >= score.max() - 0.2)
            sides = np.sign(HEADINGS[best])
            if len(set(sides.tolist()) - {0.0}) > 1:
                best = best[sides == self._rng.choice([-1.0, 1.0])]
            heading = float(HEADINGS[best[np.argmax(score[best])]])
            if abs(heading) > math.radians(20.0):
                self._commit = wrap_angle(th + heading)
            return heading
        score = free - 0.3 * np.abs(wrap_angle(HEADINGS - (self._commit - th)))
        return float(HEADINGS[np.argmax(score)])

    def _sat(self, value: float) -> float:
        """``value`` clipped to +-max_offset."""
        return min(max(value, -self.max_offset), self.max_offset)


@dataclass
class Slalom(CorridorCenter):
    """slalom: the centre line plus a sinusoid, so the demonstration weaves down the corridor.

        y*(s) = A sin(2 pi s / wavelength),   A = min(amplitude * W / 2, W / 2 - 0.45)

    with s the distance travelled and W the local corridor width; the centring law of
    ``CorridorCenter`` tracks y* with the feed-forward slope dy*/ds.
    """

    name: ClassVar[str] = "slalom"

    amplitude: float = 0.5  # A as a fraction of the corridor half-width
    wavelength: float = 6.0  # [m] of travel per full left-right-left period

    def __post_init__(self) -> None:
        if not (isinstance(self.amplitude, (int, float)) and 0.0 <= self.amplitude <= 0.9):
            raise ParameterError(
                f"slalom amplitude must be 0..0.9 of the half-width, got {self.amplitude!r}"
            )
        if not (isinstance(self.wavelength, (int, float)) and self.wavelength >= 1.0):
            raise ParameterError(f"slalom wavelength must be >= 1 m, got {self.wavelength!r}")
        super().__post_init__()

    def target(self, s: Surroundings) -> tuple[float, float]:
        """y*(s) and dy*/ds of the sinusoid above."""
        half = self._width / 2
        a = max(min(self.amplitude * half, half - 0.45), 0.0)
        k = 2 * math.pi / self.wavelength
        return a * math.sin(k * s.odometer), a * k * math.cos(k * s.odometer)


def _follow(wall: Wall, side: int, d_ref: float, gain: float, max_offset: float) -> float:
    """The wall-following heading alpha + side * sat(gain (d - d_ref), max_offset)."""
    return wall.tangent + side * min(max(gain * (wall.distance - d_ref), -max_offset), max_offset)


def _track_width(width: float, left: Wall | None, right: Wall | None) -> float:
    """Low-pass the corridor width across_left + across_right where both walls form a corridor."""
    if left is None or right is None or not _parallel(left, right):
        return width
    return 0.9 * width + 0.1 * min(max(left.across + right.across, 0.8), 4.0)


def _parallel(left: Wall, right: Wall) -> bool:
    """Whether the fitted lines of the two walls run within ``_CORRIDOR_SKEW`` of each other."""
    return abs(wrap_angle(left.direction - right.direction)) < _CORRIDOR_SKEW
