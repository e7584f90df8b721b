"""The nine navigation primitives of the behavior-fusion paper, as potential-field schemas.

Each primitive reads one ``Observation`` and votes a 2-D vector in the robot frame (x forward,
y left): its direction is where the primitive pulls, its length in [0, 1] how hard, the strength
of its potential field at the robot (paper sections III-IV: the fusion weights scale "the
magnitude of the individual vectors coming from each behavior"); its precondition says when that
vote counts. Every sum runs over all beams
at once, and beam geometry comes from ``obs.laser_angles`` and ``obs.sonar_angles``, so any laser
or sonar rig works. Distances to hit points are measured from the robot centre (the frame origin).

    >>> from repertoire.behaviors.primitive import make, names
    >>> names()[:5]
    ['avoid', 'attract', 'wander', 'wander-left', 'wander-right']
    >>> make("avoid", distance=0.8)
    Avoid(distance=0.8)
    >>> make("wall-attract-right").precondition(obs)     # obs from any simulator step

A primitive whose precondition fails votes the zero vector; an active one votes a vector of
length in [0, 1]: ``attract`` always 1, ``avoid`` and ``sonar-avoid`` growing as the obstacle
comes closer, ``wander`` with the share of its scan that is open (``wander-left`` and
``wander-right`` with how open the most open way on their side is), ``wall-attract`` like a
spring, with the distance of the wall beyond a rest length. Because the lengths carry distances,
the direction of a weighted sum depends on where the robot is: a ratio of wall-attract weights
is a lateral equilibrium (a distance from the wall), not a constant sideways pull.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar, Literal

import numpy as np

from repertoire.behaviors.primitive import Primitive
from repertoire.errors import ParameterError
from repertoire.world.geometry import free_path, unit_rows
from repertoire.world.observation import Observation

Side = Literal["both", "left", "right"]

_ANGLE_TOLERANCE = 1e-9  # [rad] so a sensor axis at exactly 90 deg is not counted as "behind"
# Repulsions reach full strength this near, just outside a Pioneer 3DX's body (its front edge is
# 0.23 m ahead of the centre, its rear sonars sit on the body's edge), or at half their reach
# when that is nearer.
_AVOID_FULL = 0.35  # [m] laser hit from the robot centre
_SONAR_FULL = 0.15  # [m] sonar range


def _require(primitive: Primitive, field: str, ok: bool, rule: str) -> None:
    """Raise ParameterError naming the primitive and field when ``ok`` is false."""
    if not ok:
        value = getattr(primitive, field)
        raise ParameterError(f"primitive {primitive.name!r}: {field} must be {rule}, got {value!r}")


def _on_side(angles: np.ndarray, side: Side) -> np.ndarray:
    """Mask of the angles on ``side``: left means angle > 0, right angle < 0, both everything."""
    if side == "left":
        return angles > 0.0
    if side == "right":
        return angles < 0.0
    return np.ones(angles.shape, dtype=bool)


def _laser_hits(obs: Observation) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Laser hit points from the robot centre, their distances, and which beams hit anything."""
    points = obs.laser_points()
    distances = np.hypot(points[:, 0], points[:, 1])
    hit = obs.laser < obs.laser_max_range
    return points, distances, hit


def _repulsion(points: np.ndarray, distances: np.ndarray, strength: np.ndarray) -> np.ndarray:
    """unit( sum_i -(p_i / d_i) * strength_i ): push away from each point, by its strength."""
    directions = points / np.maximum(distances, 1e-12)[:, None]
    return unit_rows(-(directions * strength[:, None]).sum(axis=0))


def _band_free_path(obs: Observation, half_width: float) -> np.ndarray:
    """Per laser beam, the free path from the robot centre of a band ``half_width`` about it.

    The nearest hit inside the band (along the beam's heading from the centre), never beyond
    the beam's own hit; the laser's max range when nothing is in the way.
    """
    points, distances, hit = _laser_hits(obs)
    reach = float(obs.laser_max_range)
    band = free_path(points[hit], obs.laser_angles, half_width, reach, inclusive=True)
    return np.minimum(band, np.where(hit, distances, reach))


def _ramp(value: float, start: float, end: float) -> float:
    """0 at ``start``, 1 at ``end``, linear in between and clipped to [0, 1] outside."""
    if end == start:
        return float(value >= end)
    return min(max((value - start) / (end - start), 0.0), 1.0)


@dataclass(frozen=True)
class Avoid(Primitive):
    """Laser obstacle avoidance: turn away from whatever the laser sees within ``distance``.

    With p_i the laser hit points (beams reading below max range) in the robot frame and
    d_i = |p_i| their distance from the robot centre, let N = {i : d_i < distance}.
    Precondition: N is not empty.
    Vote: unit( sum_{i in N} -(p_i / d_i) * (1/d_i - 1/distance) ), nearer hits pushing harder,
    times the strength (distance - min_i d_i) / (distance - f) clipped to [0, 1]: 0 at
    ``distance``, 1 from f = min(0.35 m, distance / 2) inwards.
    """

    name: ClassVar[str] = "avoid"

    distance: float = 1.0  # [m] from the robot centre; hits farther away are ignored

    def __post_init__(self) -> None:
        _require(self, "distance", self.distance > 0, "> 0 m")

    def _near(self, obs: Observation) -> tuple[np.ndarray, np.ndarray]:
        """Hit points inside ``distance`` and their distances."""
        points, distances, hit = _laser_hits(obs)
        near = hit & (distances < self.distance)
        return points[near], distances[near]

    def precondition(self, obs: Observation) -> bool:
        return self._near(obs)[1].size > 0

    def vote(self, obs: Observation) -> np.ndarray:
        points, distances = self._near(obs)
        if distances.size == 0:
            return np.zeros(2)
        strength = 1.0 / np.maximum(distances, 1e-3) - 1.0 / self.distance
        full = min(_AVOID_FULL, self.distance / 2)
        push = _ramp(self.distance - float(distances.min()), 0.0, self.distance - full)
        return push * _repulsion(points, distances, strength)


@dataclass(frozen=True)
class Attract(Primitive):
    """Attraction to a goal object: head for the nearest visible blob of ``color``.

    Precondition: the camera sees a blob of ``color``.
    Vote: (cos b, sin b), b the bearing of the nearest such blob (full strength, length 1).
    """

    name: ClassVar[str] = "attract"

    color: str = "green"  # colour name of the goal blob, as the camera reports it

    def __post_init__(self) -> None:
        _require(self, "color", isinstance(self.color, str) and bool(self.color), "a colour name")

    def precondition(self, obs: Observation) -> bool:
        return obs.blob(self.color) is not None

    def vote(self, obs: Observation) -> np.ndarray:
        blob = obs.blob(self.color)
        if blob is None:
            return np.zeros(2)
        return np.array([math.cos(blob.bearing), math.sin(blob.bearing)])


@dataclass(frozen=True)
class Wander(Primitive):
    """Attraction to unoccupied space: head where the laser sees open space.

    Over the beams i of the sector S (all beams; ``wander-left``: angle a_i > 0;
    ``wander-right``: a_i < 0), let r_i be the free path along beam i of a band ``half_width``
    either side of it (from the robot centre to the nearest laser hit inside the band, the
    laser's max range if none): how far the robot could drive that way, so a room glimpsed
    through a door is not open space unless the beam goes through the door. A beam's openness
    is o_i = ramp((r_i - open_range) / depth) in [0, 1]: 0 up to ``open_range``, 1 from
    ``open_range + depth`` on, so every branch deeper than that counts the same, however long.
    Precondition: some i in S has r_i > open_range.
    Vote of ``wander`` (all beams): F = sum_{i in S} (cos a_i, sin a_i) o_i divided by
    |sum_{i in S} (cos a_i, sin a_i)|, the pull of the sector were every beam open, so |F| <= 1
    is the share of the sector that is open, weighted toward where it is: with nothing else,
    the robot follows the larger open space.
    Vote of ``wander-left`` / ``wander-right``: F = max_{i in S} o_i * unit(sum_{i in S}
    (cos a_i, sin a_i) o_i), the openness-weighted bearing of the side's open space, as strong
    as the most open way on that side. A side primitive seeks its side's open space however
    narrow the laser's view of it is (a branch at the edge of the 180 deg scan, seen through a
    few beams), so the ratio of the two side weights, not the share of the scan each side's
    opening fills, sets which of the two pulls harder (paper V-C: the preferred side should win
    "even in the case in which the robot had more open space in the opposite direction").
    """

    name: ClassVar[str] = "wander"
    side: ClassVar[Side] = "both"  # which beams the primitive looks at

    open_range: float = 2.0  # [m] laser range beyond which a beam counts as open space
    depth: float = 2.0  # [m] beyond open_range over which a beam's openness grows to 1
    half_width: float = 0.3  # [m] half width of the band whose free path a beam measures

    def __post_init__(self) -> None:
        _require(self, "open_range", self.open_range >= 0, ">= 0 m")
        _require(self, "depth", self.depth >= 0, ">= 0 m")
        _require(self, "half_width", self.half_width >= 0, ">= 0 m")

    def _sector(self, obs: Observation) -> np.ndarray:
        """Mask of the beams the primitive looks at."""
        return _on_side(obs.laser_angles, self.side)

    def _openness(self, obs: Observation) -> np.ndarray:
        """Per beam ramp((r_i - open_range) / depth), zero outside the sector."""
        ranges = _band_free_path(obs, self.half_width)
        if self.depth > 0:
            open_ = np.clip((ranges - self.open_range) / self.depth, 0.0, 1.0)
        else:
            open_ = (ranges > self.open_range).astype(float)
        return np.where(self._sector(obs), open_, 0.0)

    def precondition(self, obs: Observation) -> bool:
        return bool(np.any(self._openness(obs) > 0.0))

    def vote(self, obs: Observation) -> np.ndarray:
        openness = self._openness(obs)
        angles = obs.laser_angles
        rays = np.column_stack((np.cos(angles), np.sin(angles)))
        if self.side != "both":  # the side's opening, as open as its most open beam
            return float(openness.max(initial=0.0)) * unit_rows(openness @ rays)
        full = float(np.hypot(*rays[self._sector(obs)].sum(axis=0)))
        if full < 1e-12:
            return np.zeros(2)
        pull = openness @ rays / full
        return pull / max(1.0, float(np.hypot(pull[0], pull[1])))


@dataclass(frozen=True)
class WanderLeft(Wander):
    """Attraction to open space on the left: ``wander`` over the beams with angle > 0."""

    name: ClassVar[str] = "wander-left"
    side: ClassVar[Side] = "left"


@dataclass(frozen=True)
class WanderRight(Wander):
    """Attraction to open space on the right: ``wander`` over the beams with angle < 0."""

    name: ClassVar[str] = "wander-right"
    side: ClassVar[Side] = "right"


@dataclass(frozen=True)
class WallAttract(Primitive):
    """Attraction to walls: a spring toward the nearest laser hit in the side sector(s).

    The sector S holds the beams with inner_angle <= |a_i| <= outer_angle, on both sides
    (``wall-attract``), only a_i > 0 (``wall-attract-left``) or only a_i < 0
    (``wall-attract-right``). With p_i the hit points and d_i = |p_i| from the robot centre,
    let N = {i in S : beam i hits and d_i < distance}.
    Precondition: N is not empty.
    Vote: (p_k / d_k) * ramp((d_k - rest) / stretch) with k = argmin_{i in N} d_i (the plain one
    has no side preference, so it takes the nearest wall on either side): no pull at ``rest``
    or nearer, growing like a spring to full strength at ``rest + stretch`` and beyond. Against
    a far (saturated) wall on the other side, a weight ratio w_other / w_side = ramp(...) of
    this side fixes the distance the robot settles at, whatever the corridor's width.
    """

    name: ClassVar[str] = "wall-attract"
    side: ClassVar[Side] = "both"  # which side sector(s) the primitive looks at

    distance: float = 2.5  # [m] from the robot centre; walls farther away do not attract
    inner_angle: float = math.pi / 6  # [rad] the side sector starts this far from ahead (30 deg)
    outer_angle: float = math.pi / 2  # [rad] and ends this far (90 deg), mirrored for the right
    rest: float = 0.4  # [m] from the robot centre: the spring's rest length, no pull this near
    stretch: float = 0.6  # [m] beyond rest over which the pull grows to full strength

    def __post_init__(self) -> None:
        _require(self, "distance", self.distance > 0, "> 0 m")
        _require(self, "rest", 0 <= self.rest < self.distance, "in [0, distance) m")
        _require(self, "stretch", self.stretch >= 0, ">= 0 m")
        _require(
            self, "inner_angle", 0 <= self.inner_angle < self.outer_angle, "in [0, outer_angle)"
        )
        _require(self, "outer_angle", self.outer_angle <= math.pi, "<= pi rad")

    def _near(self, obs: Observation) -> tuple[np.ndarray, np.ndarray]:
        """Hit points of the sector inside ``distance`` and their distances."""
        points, distances, hit = _laser_hits(obs)
        magnitude = np.abs(obs.laser_angles)
        sector = (
            _on_side(obs.laser_angles, self.side)
            & (magnitude >= self.inner_angle)
            & (magnitude <= self.outer_angle)
        )
        near = sector & hit & (distances < self.distance)
        return points[near], distances[near]

    def precondition(self, obs: Observation) -> bool:
        return self._near(obs)[1].size > 0

    def vote(self, obs: Observation) -> np.ndarray:
        points, distances = self._near(obs)
        if distances.size == 0:
            return np.zeros(2)
        k = int(np.argmin(distances))
        pull = _ramp(float(distances[k]), self.rest, self.rest + self.stretch)
        return pull * unit_rows(points[k])


@dataclass(frozen=True)
class WallAttractLeft(WallAttract):
    """Attraction to the wall on the left: ``wall-attract`` over the left side sector only."""

    name: ClassVar[str] = "wall-attract-left"
    side: ClassVar[Side] = "left"


@dataclass(frozen=True)
class WallAttractRight(WallAttract):
    """Attraction to the wall on the right: ``wall-attract`` over the right side sector only."""

    name: ClassVar[str] = "wall-attract-right"
    side: ClassVar[Side] = "right"


@dataclass(frozen=True)
class SonarAvoid(Primitive):
    """Rear sonar obstacle avoidance: move away from echoes behind the robot.

    The rear sonars R are those whose axis points backwards, |a_j| > min_angle (by angle, not
    index, so any ring layout works). With r_j the sonar range, q_j its echo point in the robot
    frame and e_j = |q_j| its distance from the robot centre, let N = {j in R : r_j < distance}.
    Precondition: N is not empty.
    Vote: unit( sum_{j in N} -(q_j / e_j) * (1/r_j - 1/distance) ), pointing forwards, away from
    what is behind, times (distance - min_j r_j) / (distance - f) clipped to [0, 1]: 0 at
    ``distance``, 1 from f = min(0.15 m, distance / 2) inwards. The strength uses the sonar
    range r_j, so every echo in N pushes.
    """

    name: ClassVar[str] = "sonar-avoid"

    distance: float = 0.5  # [m] sonar range below which an echo behind the robot repels
    min_angle: float = math.pi / 2  # [rad] sonars with |axis angle| beyond this look behind

    def __post_init__(self) -> None:
        _require(self, "distance", self.distance > 0, "> 0 m")
        _require(self, "min_angle", 0 <= self.min_angle < math.pi, "in [0, pi) rad")

    def _near(self, obs: Observation) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Echo points behind the robot inside ``distance``, their centre distances and ranges."""
        rear = np.abs(obs.sonar_angles) > self.min_angle + _ANGLE_TOLERANCE
        near = rear & (obs.sonar < self.distance) & (obs.sonar < obs.sonar_max_range)
        points = obs.sonar_points()[near]
        return points, np.hypot(points[:, 0], points[:, 1]), obs.sonar[near]

    def precondition(self, obs: Observation) -> bool:
        return self._near(obs)[2].size > 0

    def vote(self, obs: Observation) -> np.ndarray:
        points, distances, ranges = self._near(obs)
        if ranges.size == 0:
            return np.zeros(2)
        strength = 1.0 / np.maximum(ranges, 1e-3) - 1.0 / self.distance
        full = min(_SONAR_FULL, self.distance / 2)
        push = _ramp(self.distance - float(ranges.min()), 0.0, self.distance - full)
        return push * _repulsion(points, distances, strength)
