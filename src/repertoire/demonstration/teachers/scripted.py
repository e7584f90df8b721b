"""The pipeline every scripted laser teacher shares: perceive, steer by style, stay safe.

A style (``styles.py``) writes one hook, ``steer``: the heading it wants. ``ScriptedTeacher``
does the rest, the same way for every style, so styles differ in where they go and nowhere
else::

    laser + measured velocity -> Surroundings: obstacle points (this scan + remembered ones
        beside and behind), free path along each heading, nearest wall on each side
      -> goal blob in view (or seen in the last seconds)?
           yes: head for it, keep off the side walls, stop at ``stop_distance``
           no:  the style's heading (``steer``)
      -> safety (``_drive``): take the nearest heading with enough free path, slow down near
         obstacles, turn in place when the way ahead is shut
      -> guard (``_guard``): the first of command, slower, turn only, turn the other way, back
         up, stop whose next 0.5 s keep the footprint clear of every known point; or, with
         ``reflex=True``, the executor's own reflex layer (``Controller.reflex``,
         docs/reflex.md), so demonstrations and learned policies share one safety behaviour
      -> stuck recovery: no progress for ``stuck_time`` -> back up, then turn to open space
      -> Command clipped to the robot's limits

    >>> from dataclasses import dataclass
    >>> @dataclass
    ... class Straight(ScriptedTeacher):
    ...     name = "straight"
    ...     def steer(self, s):
    ...         return 0.0, 0                 # straight on; either side when blocked
    >>> teacher = Straight()
    >>> teacher.reset(seed=0)
    >>> command = teacher(obs)                # Command(v, omega) for one observation

A scripted teacher satisfies ``repertoire.world.base.CommandSource``: ``reset(seed)`` once per
episode, then ``teacher(obs) -> Command`` once per control step. It reads the ``Observation``
only, never ``obs.pose`` (which is there for logging).
"""

from __future__ import annotations

import abc
import dataclasses
import logging
import math
from collections import deque
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from repertoire.behaviors.controller import Controller
from repertoire.demonstration.teachers.perception import (
    FREE_REACH,
    HEADINGS,
    LocalMap,
    Surroundings,
)
from repertoire.errors import ParameterError
from repertoire.world.base import DEFAULT_SEED
from repertoire.world.geometry import free_path, wrap_angle
from repertoire.world.mobile import PIONEER_3DX, RobotSpec
from repertoire.world.observation import Command, Observation

log = logging.getLogger(__name__)

_MARGIN = 0.08  # [m] lateral margin added to the half width for the swept path
_LOOKAHEAD = 0.9  # [m] free path (from the robot centre) a heading needs to be taken
_STOP = 0.36  # [m] free path ahead at which forward speed reaches zero
_SLOW = 0.7  # [m] free path ahead over which speed ramps from zero to cruise
_HEADING_GAIN = 1.5  # [1/s] turn rate per radian of heading error
_TURN_RATE = 1.2  # [rad/s] the teachers' own turn-rate limit (the robot allows more)
_TURN_IN_PLACE = 1.1  # [rad] heading error at which forward speed reaches zero
_GUARD_TIME = 0.5  # [s] ahead over which every command is checked against the footprint
_GUARD_MARGIN = 0.03  # [m] added around the footprint in that check
_CONFINED_TIME = 40.0  # [s] within _CONFINED_RADIUS of one place before the style escapes
_CONFINED_RADIUS = 2.0  # [m]
_REAR_CLEAR = 0.2  # [m] rear sonar echo beyond which backing up is allowed
_EPS = 1e-9


@dataclass
class ScriptedTeacher(abc.ABC):
    """The shared pipeline of the laser teachers: perceive, steer by style, stay safe, get unstuck.

    User hooks, written by each style: ``steer`` (required), ``escape`` and ``reset_style``.
    Framework methods, not overridden: ``reset``, ``__call__``, ``params``, ``spec``.
    """

    name: ClassVar[str] = ""

    goal_color: str = "green"  # colour of the goal blob to drive to when it is seen
    cruise: float = 0.4  # [m/s] forward speed on a clear, straight way
    stop_distance: float = 0.35  # [m] robot centre to goal at which the teacher stops
    stuck_time: float = 3.0  # [s] without 0.15 m of progress before recovery starts
    reflex: bool = False  # last stage: the executor's reflex layer instead of the own guard
    robot: RobotSpec = field(default=PIONEER_3DX, repr=False)  # body and limits of the robot

    def __post_init__(self) -> None:
        for key in ("cruise", "stop_distance", "stuck_time"):
            value = getattr(self, key)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ParameterError(
                    f"teacher {self.name!r}: {key} must be a number > 0, got {value!r}"
                )
        if not isinstance(self.reflex, bool):
            raise ParameterError(
                f"teacher {self.name!r}: reflex must be true or false, got {self.reflex!r}"
            )
        # the reflex a learned policy drives with (same footprint, margin and horizon), at the
        # teacher's own cruise speed and turn-rate limit
        self._reflex = Controller(
            speed=self.cruise,
            heading_gain=_HEADING_GAIN,
            omega_max=_TURN_RATE,
            length=self.robot.length,
            width=self.robot.width,
        )
        self._map = LocalMap()
        self._rng = np.random.default_rng(DEFAULT_SEED)  # until a reset seeds it
        self.reset()

    # -- user hooks ------------------------------------------------------------------------------
    @abc.abstractmethod
    def steer(self, s: Surroundings) -> tuple[float, int]:
        """The style's heading [rad, robot frame] and the side (+1 left, -1 right, 0 either) to
        prefer when that heading is blocked."""

    def escape(self, s: Surroundings) -> None:  # noqa: B027 (an optional hook)
        """Called when the robot has stayed within ``_CONFINED_RADIUS`` for ``_CONFINED_TIME``
        (a pocket the style keeps circling): change course for a while."""

    def reset_style(self) -> None:  # noqa: B027 (an optional hook)
        """Reset the style's own state at the start of an episode."""

    # -- framework -------------------------------------------------------------------------------
    def reset(self, seed: int | None = None) -> None:
        """Forget the last episode (memory, odometry, goal, recovery); ``seed`` fixes tie-breaks.

        The seeding rule of ``repertoire.world.base``: an integer seeds a fresh generator;
        ``None`` goes on with the previous one (seed ``DEFAULT_SEED`` before any), so no
        episode depends on OS entropy.
        """
        if seed is not None:
            self._rng = np.random.default_rng(seed)
        self._map.reset()
        self._goal: tuple[np.ndarray, float] | None = None  # odometry-frame goal, time seen
        self._trail: deque[tuple[float, float, float]] = deque()
        self._region: deque[tuple[float, float, float]] = deque()  # one (t, x, y) a second
        self._recovery: tuple[float, int] | None = None  # end time, turn direction
        self._spin = 0  # committed in-place turn direction
        self.reset_style()

    def params(self) -> dict[str, Any]:
        """The teacher's parameters as a JSON-ready dict, for demonstration metadata."""
        return {
            f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.name != "robot"
        }

    @property
    def spec(self) -> str:
        """The ``make_teacher`` spec that builds this teacher's style (its name)."""
        return self.name

    def __call__(self, obs: Observation) -> Command:
        """The command for one observation."""
        self._map.advance(obs)
        s = self._perceive(obs)
        t = self._map.t or 0.0
        goal = self._goal_point(obs, t)
        if goal is not None and math.hypot(*goal) <= self.stop_distance:
            self._trail.clear()
            self._region.clear()
            return Command(0.0, 0.0)
        if self._confined(t):
            log.debug(
                "%s: confined to %.0f m for %.0f s at t=%.1f, changing course",
                self.name,
                _CONFINED_RADIUS,
                _CONFINED_TIME,
                t,
            )
            self.escape(s)
        if self._recovery is None and self._stuck(t):
            self._recovery = (t + 2.0, s.open_side())
            self._trail.clear()
            log.debug(
                "%s: no progress for %.1f s at t=%.1f, recovering", self.name, self.stuck_time, t
            )
        if self._recovery is not None:
            if t < self._recovery[0]:
                return self._limit(self._safe(s, obs, self._recover(s, t)))
            self._recovery = None
        if goal is not None:
            command = self._approach(s, goal)
        else:
            heading, prefer = self.steer(s)
            command = self._drive(s, heading, self.cruise, prefer)
        return self._limit(self._safe(s, obs, command))

    # -- the pipeline's stages -------------------------------------------------------------------
    def _perceive(self, obs: Observation) -> Surroundings:
        """Update the local map and gather this step's ``Surroundings``."""
        points = self._map.update(obs)
        dist = np.hypot(points[:, 0], points[:, 1])
        half_width = self.robot.width / 2 + _MARGIN
        rear = obs.sonar[np.abs(obs.sonar_angles) > math.radians(150.0) - 1e-6]
        aside = (np.abs(obs.sonar_angles) > math.radians(80.0)) & (obs.sonar < 1.0)
        return Surroundings(
            points=points,
            distances=dist,
            free=free_path(points, HEADINGS, half_width, FREE_REACH),
            rear=float(rear.min()) if len(rear) else 0.0,
            echoes=obs.sonar_points()[aside],
            odometer=self._map.odometer,
            half_width=half_width,
        )

    def _goal_point(self, obs: Observation, t: float) -> np.ndarray | None:
        """The goal in the robot frame: the blob seen now, or where it was seen up to 3 s ago."""
        blob = obs.blob(self.goal_color)
        if blob is not None:
            cam = np.asarray(self.robot.camera.origin, dtype=float)
            here = cam + blob.range * np.array([math.cos(blob.bearing), math.sin(blob.bearing)])
            self._goal = (self._map.to_odom(here[None, :])[0], t)
        if self._goal is None or t - self._goal[1] > 3.0:
            self._goal = None
            return None
        return self._map.to_robot(self._goal[0][None, :])[0]

    def _approach(self, s: Surroundings, goal: np.ndarray) -> Command:
        """Head for the goal while keeping off the side walls, slowing down on the way in.

        theta = bearing(goal) + sum over sides of -side * 1.5 (0.6 - d_side)+ * ramp(range),
        v = min(cruise, 0.5 (range - stop_distance) + 0.05); the wall term fades out within
        1.2 m of the goal so a goal near a wall is still reached.
        """
        rng = math.hypot(*goal)
        heading = math.atan2(goal[1], goal[0])
        fade = min(max((rng - 0.6) / 0.6, 0.0), 1.0)
        for side in (-1, 1):
            wall = s.wall(side)
            if wall is not None and wall.distance < 0.6:
                heading -= side * 1.5 * (0.6 - wall.distance) * fade
        speed = min(self.cruise, 0.5 * (rng - self.stop_distance) + 0.05)
        return self._drive(s, heading, speed, 0, need=min(_LOOKAHEAD, rng))

    def _drive(
        self, s: Surroundings, heading: float, speed: float, prefer: int, need: float = _LOOKAHEAD
    ) -> Command:
        """Safety layer: turn onto a heading with free path, slow down near obstacles.

        If the free path along ``heading`` is shorter than ``need``, take the nearest candidate
        heading that has it (ties lean to ``prefer``); with none, turn in place toward the more
        open side. omega = k (theta), v = speed * ramp(free ahead) * ramp(1 - |theta| / 1.1).
        """
        heading = wrap_angle(heading)
        if s.free_along(heading) < need:
            ok = s.free >= need
            if ok.any():
                cost = np.abs(wrap_angle(HEADINGS - heading)) - 0.05 * prefer * HEADINGS
                heading = float(HEADINGS[ok][np.argmin(cost[ok])])
                self._spin = 0
            else:
                if self._spin == 0:
                    self._spin = prefer or s.open_side()
                heading = self._spin * math.pi / 2
        else:
            self._spin = 0
        omega = min(max(_HEADING_GAIN * heading, -_TURN_RATE), _TURN_RATE)
        ahead = min((s.free_along(0.0) - _STOP) / _SLOW, 1.0)
        turning = 1.0 - abs(heading) / _TURN_IN_PLACE
        return Command(speed * max(ahead, 0.0) * max(turning, 0.0), omega)

    def _safe(self, s: Surroundings, obs: Observation, command: Command) -> Command:
        """The last safety stage: the executor's reflex (``reflex=True``) or the own guard."""
        if not self.reflex:
            return self._guard(s, command)
        if abs(command.v) + abs(command.omega) <= _EPS:
            return command
        return self._reflex.reflex(command, obs)

    def _guard(self, s: Surroundings, command: Command) -> Command:
        """The first of command, slower, turn only, turn the other way, back up, stop whose
        motion over the next ``_GUARD_TIME`` keeps the footprint clear of every known point."""
        v, w = command
        options = [Command(v, w), Command(0.5 * v, w), Command(0.0, w), Command(0.0, -w)]
        if s.rear > _REAR_CLEAR:
            options += [Command(-0.1, 0.0), Command(-0.1, 0.3), Command(-0.1, -0.3)]
        for option in options:
            if abs(option.v) + abs(option.omega) > _EPS and not self._sweeps(s, option):
                return option
        return Command(0.0, 0.0)

    def _sweeps(self, s: Surroundings, command: Command) -> bool:
        """Whether driving ``command`` brings the footprint within the margin of a point it is
        not already that close to (so the robot may always move away from a near point)."""
        v, w = command
        if abs(v) < _EPS and abs(w) < _EPS:
            return False
        reach = self.robot.radius + 0.1 + abs(v) * _GUARD_TIME
        near = np.concatenate((s.points[s.distances < reach], s.echoes))
        if len(near) == 0:
            return False
        t = np.linspace(0.0, _GUARD_TIME, 6)
        th = w * t
        if abs(w) < 1e-9:
            x, y = v * t, np.zeros_like(t)
        else:
            x, y = v / w * np.sin(th), v / w * (1.0 - np.cos(th))
        dx, dy = near[:, :1] - x, near[:, 1:] - y
        cos, sin = np.cos(th), np.sin(th)
        gap = np.maximum(
            np.abs(dx * cos + dy * sin) - self.robot.length / 2,
            np.abs(dy * cos - dx * sin) - self.robot.width / 2,
        )  # (N, T), < 0 inside
        closest = gap[:, 1:].min(axis=1)
        return bool(((closest < _GUARD_MARGIN) & (closest < gap[:, 0] - 1e-3)).any())

    def _confined(self, t: float) -> bool:
        """True (once, then the count restarts) when the robot has stayed within
        ``_CONFINED_RADIUS`` of where it is for the last ``_CONFINED_TIME`` seconds."""
        x, y = self._map.pose[:2]
        if not self._region or t - self._region[-1][0] >= 1.0:
            self._region.append((t, x, y))
        while t - self._region[0][0] > _CONFINED_TIME:
            self._region.popleft()
        if t - self._region[0][0] < _CONFINED_TIME - 1.0:
            return False
        if all(math.hypot(x - px, y - py) < _CONFINED_RADIUS for _, px, py in self._region):
            self._region.clear()
            return True
        return False

    def _stuck(self, t: float) -> bool:
        """True when the robot has not moved 0.15 m away from where it was ``stuck_time`` ago."""
        x, y = self._map.pose[:2]
        self._trail.append((t, x, y))
        while self._trail and t - self._trail[0][0] > self.stuck_time:
            self._trail.popleft()
        if t - self._trail[0][0] < self.stuck_time - 0.15:
            return False
        return all(math.hypot(x - px, y - py) < 0.15 for _, px, py in self._trail)

    def _recover(self, s: Surroundings, t: float) -> Command:
        """Back up for 0.8 s (if the rear sonars are clear), then turn toward open space."""
        end, turn = self._recovery  # type: ignore[misc]
        if end - t > 1.2:
            return Command(-0.15 if s.rear > _REAR_CLEAR else 0.0, 0.0)
        return Command(0.0, 0.8 * turn)

    def _limit(self, command: Command) -> Command:
        """``command`` clipped to the robot's speed and turn-rate limits."""
        v = min(max(command.v, -self.robot.v_max), self.robot.v_max)
        omega = min(max(command.omega, -self.robot.omega_max), self.robot.omega_max)
        return Command(float(v), float(omega))
