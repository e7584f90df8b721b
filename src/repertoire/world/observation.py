"""The mobile robot's sensor snapshot and its action: what primitives and teachers see and send.

``Observation`` and ``Command`` are the observation and action types of ``DiffDriveRobot``'s
``repertoire.world.base.Robot`` contract: ``robot.step(Command(v, omega)) -> Observation``.

Frames: the robot frame has x forward, y to the left, angles counter-clockwise from x, in
radians wrapped to (-pi, pi]. Ranges are metres from each sensor's own origin.

    >>> obs.laser_points()          # (181, 2) laser hits in the robot frame
    >>> [b.bearing for b in obs.blobs if b.color == "green"]
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np


class Command(NamedTuple):
    """A velocity command: forward speed ``v`` [m/s] and turn rate ``omega`` [rad/s].

    The mobile robot's action; a NamedTuple, so ``v, omega = command`` and plain
    ``(v, omega)`` tuples work alike.
    """

    v: float
    omega: float


#: the zero command: stand still
STILL = Command(0.0, 0.0)


@dataclass(frozen=True)
class Blob:
    """A colour blob the camera sees: its colour name, bearing [rad] and range [m]."""

    color: str
    bearing: float
    range: float


@dataclass(frozen=True, eq=False)
class Observation:
    """One synchronous reading of every sensor, plus the pose (for logging only)."""

    t: float
    laser: np.ndarray  # (n_beams,) ranges [m], max_range where nothing is hit
    laser_angles: np.ndarray  # (n_beams,) beam angles in the robot frame [rad]
    laser_origin: np.ndarray  # (2,) laser mounting point in the robot frame [m]
    laser_max_range: float
    sonar: np.ndarray  # (16,) ranges [m]: 0-7 front ring, 8-15 rear ring
    sonar_angles: np.ndarray  # (16,) sonar axis angles in the robot frame [rad]
    sonar_origins: np.ndarray  # (16, 2) sonar positions in the robot frame [m]
    sonar_max_range: float
    blobs: tuple[Blob, ...] = ()
    sonar_cone: float = math.radians(15.0)  # full sonar beam width [rad]
    pose: np.ndarray = field(default_factory=lambda: np.zeros(3))  # x, y, theta in the world
    velocity: Command = STILL  # measured (v, omega)
    collision: bool = False

    def laser_points(self) -> np.ndarray:
        """Laser hit points in the robot frame, shape (n_beams, 2)."""
        return self.laser_origin + self.laser[:, None] * np.column_stack(
            (np.cos(self.laser_angles), np.sin(self.laser_angles))
        )

    def sonar_points(self) -> np.ndarray:
        """Sonar echo points in the robot frame, shape (16, 2)."""
        return self.sonar_origins + self.sonar[:, None] * np.column_stack(
            (np.cos(self.sonar_angles), np.sin(self.sonar_angles))
        )

    def sonar_cone_points(self, samples: int = 5) -> np.ndarray:
        """Points (16 * samples, 2) spread over each sonar cone at its range, robot frame.

        A sonar reports the nearest echo anywhere in its beam, not on its axis: checking a
        footprint against the axis point alone misses a corner off to the side of the beam.
        """
        offsets = np.linspace(-self.sonar_cone / 2, self.sonar_cone / 2, samples)
        angles = self.sonar_angles[:, None] + offsets[None, :]
        points = self.sonar_origins[:, None, :] + self.sonar[:, None, None] * np.stack(
            (np.cos(angles), np.sin(angles)), axis=-1
        )
        return points.reshape(-1, 2)

    def blob(self, color: str) -> Blob | None:
        """The nearest visible blob of ``color``, or None when none is seen."""
        seen = [b for b in self.blobs if b.color == color]
        return min(seen, key=lambda b: b.range) if seen else None
