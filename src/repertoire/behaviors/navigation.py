"""The nine navigation primitives of the behavior-fusion paper, as potential-field schemas.

Each primitive reads one ``Observation`` and votes a unit 2-D direction in the robot frame
(x forward, y left); its precondition says when that vote counts. Every sum runs over all beams
at once, and beam geometry comes from ``obs.laser_angles`` and ``obs.sonar_angles``, so any laser
or sonar rig works. Distances to hit points are measured from the robot centre (the frame origin).

    >>> from repertoire.behaviors.primitive import make, names
    >>> names()[:5]
    ['avoid', 'attract', 'wander', 'wander-left', 'wander-right']
    >>> make("avoid", distance=0.8)
    Avoid(distance=0.8)
    >>> make("wall-attract-right").precondition(obs)     # obs from any simulator step

A primitive whose precondition fails votes the zero vector; an active one votes a unit vector,
zero only when its field is exactly degenerate (repulsions that cancel exactly).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar, Literal

import numpy as np

from repertoire.behaviors.primitive import Primitive, unit
from repertoire.errors import ParameterError
from repertoire.world.observation import Observation

Side = Literal["both", "left", "right"]

_ANGLE_TOLERANCE = 1e-9  # [rad] so a sensor axis at exactly 90 deg is not counted as "behind"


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
    return unit(-(directions * strength[:, None]).sum(axis=0))


@dataclass(frozen=True)
class Avoid(Primitive):
    """Laser obstacle avoidance: turn away from whatever the laser sees within ``distance``.

    With p_i the laser hit points (beams reading below max range) in the robot frame and
    d_i = |p_i| their distance from the robot centre, let N = {i : d_i < distance}.
    Precondition: N is not empty.
    Vote: unit( sum_{i in N} -(p_i / d_i) * (1/d_i - 1/distance) ), nearer hits pushing harder.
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
        strength = 1.0 / np.maximum(distances, 1e-3) - 1.0 / self.distance
        return _repulsion(points, distances, strength)


@dataclass(frozen=True)
class Attract(Primitive):
    """Attraction to a goal object: head for the nearest visible blob of ``color``.

    Precondition: the camera sees a blob of ``color``.
    Vote: (cos b, sin b), b the bearing of the nearest such blob.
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
    """Attraction to unoccupied space: head where the laser sees farthest beyond ``open_range``.

    Over the beams i of the sector S (all beams; ``wander-left``: angle a_i > 0;
    ``wander-right``: a_i < 0), with r_i the range clipped to the laser's max range:
    Precondition: some i in S has r_i > open_range.
    Vote: unit( sum_{i in S} (cos a_i, sin a_i) * max(0, r_i - open_range) ).
    """

    name: ClassVar[str] = "wander"
    side: ClassVar[Side] = "both"  # which beams the primitive looks at

    open_range: float = 2.0  # [m] laser range beyond which a beam counts as open space

    def __post_init__(self) -> None:
        _require(self, "open_range", self.open_range >= 0, ">= 0 m")

    def _openness(self, obs: Observation) -> np.ndarray:
        """Per beam max(0, r_i - open_range), zero outside the sector."""
        ranges = np.clip(obs.laser, 0.0, obs.laser_max_range)
        excess = np.maximum(ranges - self.open_range, 0.0)
        return np.where(_on_side(obs.laser_angles, self.side), excess, 0.0)

    def precondition(self, obs: Observation) -> bool:
        return bool(np.any(self._openness(obs) > 0.0))

    def vote(self, obs: Observation) -> np.ndarray:
        openness = self._openness(obs)
        angles = obs.laser_angles
        return unit(
            np.array([(np.cos(angles) * openness).sum(), (np.sin(angles) * openness).sum()])
        )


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
    """Attraction to walls: head for the nearest laser hit in the side sector(s).

    The sector S holds the beams with inner_angle <= |a_i| <= outer_angle, on both sides
    (``wall-attract``), only a_i > 0 (``wall-attract-left``) or only a_i < 0
    (``wall-attract-right``). With p_i the hit points and d_i = |p_i| from the robot centre,
    let N = {i in S : beam i hits and d_i < distance}.
    Precondition: N is not empty.
    Vote: p_k / d_k with k = argmin_{i in N} d_i (the plain one has no side preference, so it
    takes the nearest wall on either side).
    """

    name: ClassVar[str] = "wall-attract"
    side: ClassVar[Side] = "both"  # which side sector(s) the primitive looks at

    distance: float = 2.5  # [m] from the robot centre; walls farther away do not attract
    inner_angle: float = math.pi / 6  # [rad] the side sector starts this far from ahead (30 deg)
    outer_angle: float = math.pi / 2  # [rad] and ends this far (90 deg), mirrored for the right

    def __post_init__(self) -> None:
        _require(self, "distance", self.distance > 0, "> 0 m")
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
        return unit(points[int(np.argmin(distances))])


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
    what is behind. The strength uses the sonar range r_j, so every echo in N pushes (> 0).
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
        strength = 1.0 / np.maximum(ranges, 1e-3) - 1.0 / self.distance
        return _repulsion(points, distances, strength)
