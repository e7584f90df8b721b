"""From a fused vote to wheel speeds: the one place where votes become velocities, and the reflex.

Everything upstream works with vectors in the robot frame (votes whose length in [0, 1] is the
strength of a primitive's field, the fused sum, the demonstrated command as a unit direction);
``vector_to_command`` and its inverse ``command_vector`` are where those vectors meet (v, omega).
Between fusion and motors sits one reflex layer (``Controller.reflex``) that vetoes motion into
what the sensors see.

    >>> import numpy as np
    >>> from repertoire.behaviors.controller import Controller, command_vector, vector_to_command
    >>> vector_to_command(np.array([1.0, 1.0]), speed=0.4, omega_max=5.24)
    Command(v=0.28284271247461906, omega=1.1780972450961724)
    >>> command_vector(vector_to_command(np.array([1.0, 1.0]), speed=0.4, omega_max=5.24))
    array([0.70710678, 0.70710678])
    >>> Controller().command(np.array([1.0, 0.0]), obs)   # obs from any simulator step
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from dataclasses import dataclass
from typing import Any, TypeGuard

import numpy as np

from repertoire.errors import ParameterError
from repertoire.world.geometry import footprint_clearance, free_path, unicycle_arc, wrap_angle
from repertoire.world.observation import Command, Observation

HEADING_GAIN = 1.5  # [1/s] turn rate per radian of heading error
_ZERO = 1e-9  # vectors shorter than this have no direction


# -- votes <-> velocities -------------------------------------------------------------------------
def vector_to_command(
    vector: np.ndarray, *, speed: float, heading_gain: float = HEADING_GAIN, omega_max: float
) -> Command:
    """Turn a fused direction into (v, omega): steer onto it, drive only when roughly facing it.

    phi = atan2(y, x); omega = clip(heading_gain * phi, -omega_max, omega_max);
    v = speed * max(0, cos phi). Only the direction counts (the paper normalises the fused
    vector, eq. 8; the votes' lengths have already shaped that direction); a (near) zero vector
    gives Command(0, 0). Inverse of ``command_vector`` in direction for
    |phi| <= omega_max / heading_gain.
    """
    x, y = float(vector[0]), float(vector[1])
    if math.hypot(x, y) < _ZERO:
        return Command(0.0, 0.0)
    phi = math.atan2(y, x)
    omega = min(max(heading_gain * phi, -omega_max), omega_max)
    return Command(speed * max(0.0, math.cos(phi)), omega)


def command_vector(command: Command, heading_gain: float = HEADING_GAIN) -> np.ndarray:
    """A demonstrated command in the voting convention: the unit direction it steers toward.

    phi = clip(omega / heading_gain, -pi, pi); returns (cos phi, sin phi). Unit length, because
    the paper compares directions only; a stopped robot (omega = 0) reads as straight ahead.
    """
    phi = min(max(command.omega / heading_gain, -math.pi), math.pi)
    return np.array([math.cos(phi), math.sin(phi)])


# -- the controller -----------------------------------------------------------------------------
@dataclass
class Controller:
    """Turns fused votes into velocity commands, with a reflex layer between fusion and motors.

    The fused vector gives the wanted command (``vector_to_command``), slowed down near walls
    ahead (``slowdown``). The reflex (``reflex``) then checks it against the obstacles the robot
    sees now (laser hits, and sonar echoes spread over each beam's cone where the laser does not
    look, robot frame): it follows the commanded arc for ``horizon`` seconds with the robot's
    footprint (``length`` x ``width``) and never lets that footprint come nearer than
    ``margin`` to a seen point, nor nearer than it already is. A blocked command is slowed
    down; if no forward speed is safe the robot turns in place toward the fused direction, or,
    when that way is shut too, toward the free heading nearest to it, so it frees itself
    instead of pushing against a wall. ``horizon`` = 0 switches the reflex off. The learned
    weights never see the reflex: it only vetoes, it does not steer where the way is clear.
    """

    speed: float = 0.4  # [m/s] cruise speed when facing the fused direction
    heading_gain: float = HEADING_GAIN  # [1/s] omega per radian of heading error
    omega_max: float = 5.24  # [rad/s] turn-rate limit (Pioneer 3DX: 300 deg/s)
    slow_distance: float = 0.6  # [m] laser range ahead below which v is scaled down
    slow_floor: float = 0.2  # smallest speed factor when slowing, so the robot still creeps
    front_angle: float = math.pi / 3  # [rad] beams with |angle| below this look "ahead"
    horizon: float = 1.0  # [s] of the commanded arc the reflex checks; 0 turns it off
    margin: float = 0.05  # [m] clearance the reflex keeps between footprint and seen points
    length: float = 0.455  # [m] footprint along x, centred on the robot (Pioneer 3DX)
    width: float = 0.381  # [m] footprint along y, centred on the robot (Pioneer 3DX)

    def __post_init__(self) -> None:
        for name, value in dataclasses.asdict(self).items():
            if not _is_number(value) or not math.isfinite(value) or value < 0:
                raise ParameterError(
                    f"controller {name} must be a finite number >= 0, got {value!r}"
                )
        if self.heading_gain <= 0:
            raise ParameterError(f"controller heading_gain must be > 0, got {self.heading_gain!r}")
        if self.slow_floor > 1:
            raise ParameterError(
                f"controller slow_floor must be in [0, 1], got {self.slow_floor!r}"
            )

    def slowdown(self, obs: Observation) -> float:
        """Speed factor: nearest laser range ahead / slow_distance, clipped to [slow_floor, 1]."""
        ahead = (np.abs(obs.laser_angles) < self.front_angle) & (obs.laser < obs.laser_max_range)
        if self.slow_distance <= 0 or not np.any(ahead):
            return 1.0
        nearest = float(np.min(obs.laser[ahead]))
        return min(max(nearest / self.slow_distance, self.slow_floor), 1.0)

    def command(self, vector: np.ndarray, obs: Observation) -> Command:
        """The velocity command for the fused ``vector`` in the situation ``obs``."""
        command = vector_to_command(
            vector, speed=self.speed, heading_gain=self.heading_gain, omega_max=self.omega_max
        )
        wanted = Command(command.v * self.slowdown(obs), command.omega)
        if self.horizon <= 0 or math.hypot(float(vector[0]), float(vector[1])) < _ZERO:
            return wanted
        return self.reflex(wanted, obs)

    # -- the reflex layer ------------------------------------------------------------------------
    def reflex(self, wanted: Command, obs: Observation) -> Command:
        """``wanted`` if its arc is clear, else the nearest safe command (see the class doc).

        In order: ``wanted``; the same turn rate at 1/2, 1/4 and 1/10 of the speed; turning in
        place toward the free heading (straight path free for 1.5 footprint lengths) nearest
        the fused direction, which is the fused direction itself when that way is open, or,
        when that heading is straight ahead, driving straight on at the first safe speed of
        1, 1/2, 1/4 and 1/10 of cruise, so a blocked turn does not slow the robot to a crawl;
        the opposite turn; backing up slowly; standing still.
        """
        points = _seen_points(obs)
        if not len(points):
            return wanted
        floor = min(self.margin, self._clearance(points, np.zeros((1, 3)))[0]) - 1e-3

        def safe(v: float, omega: float) -> bool:
            return bool(self._clearance(points, self._arc(v, omega)).min() >= floor)

        if wanted.v > 0:
            for scale in (1.0, 0.5, 0.25, 0.1):
                if safe(wanted.v * scale, wanted.omega):
                    return Command(wanted.v * scale, wanted.omega)
        elif safe(wanted.v, wanted.omega):
            return wanted
        phi = wanted.omega / self.heading_gain
        free = self._free_headings(points)
        if free.size:
            target = float(free[np.argmin(np.abs(wrap_angle(free - phi)))])
            omega = min(max(self.heading_gain * target, -self.omega_max), self.omega_max)
            if abs(target) < 0.05:
                for scale in (1.0, 0.5, 0.25, 0.1):
                    if safe(scale * self.speed, omega):
                        return Command(scale * self.speed, omega)
            for turn in (omega, -omega):
                if abs(turn) > 0 and safe(0.0, turn):
                    return Command(0.0, turn)
        if safe(-0.1 * self.speed, 0.0):
            return Command(-0.1 * self.speed, 0.0)
        return Command(0.0, 0.0)

    def _arc(self, v: float, omega: float, samples: int = 8) -> np.ndarray:
        """Poses (samples, 3) along the unicycle arc (v, omega) over the horizon, robot frame.

        A turn in place is followed for at most 0.5 rad, since the reflex looks again next step.
        """
        horizon = self.horizon
        if abs(v) < 1e-9 and abs(omega) > 1e-9:
            horizon = min(horizon, 0.5 / abs(omega))
        return unicycle_arc(np.zeros(3), v, omega, horizon * np.arange(1, samples + 1) / samples)

    def _clearance(self, points: np.ndarray, poses: np.ndarray) -> np.ndarray:
        """Per pose (S,), the smallest signed distance from the footprint to any point [m]."""
        return footprint_clearance(points, poses, self.length, self.width)

    def _free_headings(self, points: np.ndarray) -> np.ndarray:
        """Headings (every 10 deg around) whose straight path is free for 1.5 footprint lengths."""
        headings = np.radians(np.arange(-180.0, 180.0, 10.0))
        free = free_path(points, headings, self.width / 2 + self.margin)
        return headings[free >= 1.5 * self.length + self.margin]


def _seen_points(obs: Observation, samples: int = 5) -> np.ndarray:
    """Laser hits and sonar echoes (readings below max range), robot frame (P, 2).

    A sonar reports the nearest echo anywhere in its beam, so where the laser does not look
    (beside and behind the robot) each echo is spread over its cone, ``samples`` points per
    sonar. Inside the laser's view the echo stays on the beam's axis: the laser already shows
    the walls there exactly, and a cone spread along a grazed wall would put echoes inside it.
    """
    laser = obs.laser_points()[obs.laser < obs.laser_max_range]
    heard = obs.sonar < obs.sonar_max_range
    cones = obs.sonar_cone_points(samples).reshape(-1, samples, 2)[heard]
    offset = cones - obs.laser_origin
    bearing = np.arctan2(offset[..., 1], offset[..., 0])
    in_view = (bearing >= obs.laser_angles.min()) & (bearing <= obs.laser_angles.max())
    in_view[:, samples // 2] = False  # the axis point always stays
    return np.vstack((laser, cones[~in_view]))


def _is_number(value: Any) -> TypeGuard[float]:
    """True for int and float values (numpy included), False for bool, str and None.

    Shared with ``policy`` and ``policy_file``, which check weights and file values alike. A
    type guard, so that a checked value can be compared and converted without a cast.
    """
    return isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))
