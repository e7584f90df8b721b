"""Scripted demonstrators with a hidden driving style: keep-right, keep-left, center, slalom.

A teacher stands in for the person at the joystick in the paper's experiments (section V): it
takes the robot on a tour while the recorder logs every primitive's vote, and a learner later
finds fusion weights that imitate its style. The teachers are laser controllers of their own
(wall following, corridor centring), not fusions of the primitives, so the style a learner
recovers is really in the data. Like a fusion policy, a teacher is a command source:
``reset(seed)`` once per episode, then ``teacher(obs) -> Command`` once per control step.

    >>> from repertoire.world.worlds import load_world
    >>> from repertoire.world.mobile import DiffDriveRobot
    >>> from repertoire.demonstration.teachers import make_teacher
    >>> robot = DiffDriveRobot(load_world("corridor-floor"), sensor_noise=0.01)
    >>> teacher = make_teacher("keep-right")
    >>> obs = robot.reset(seed=0)
    >>> teacher.reset(seed=0)
    >>> for _ in range(2000):
    ...     obs = robot.step(teacher(obs))
    >>> robot.collisions
    0

A teacher sees only the ``Observation`` (laser, sonar, blobs, measured velocity), never the
world, and never ``obs.pose``, which is there for logging. One pipeline serves every style
(``ScriptedTeacher.__call__``)::

    laser + measured velocity -> Surroundings: obstacle points (this scan + remembered ones
        beside and behind), free path along each heading, nearest wall on each side
      -> goal blob in view (or seen in the last seconds)?
           yes: head for it, keep off the side walls, stop at ``stop_distance``
           no:  the style's heading (``steer``)
      -> safety: take the nearest heading with enough free path, slow down near obstacles,
         turn in place when the way ahead is shut
      -> stuck recovery: no progress for ``stuck_time`` -> back up, then turn to open space
      -> Command clipped to the robot's limits

``make_teacher("fusion:PATH")`` drives by a saved fusion policy instead, to test that a
learned policy reproduces the style it was learned from.
"""

from __future__ import annotations

import abc
import dataclasses
import functools
import logging
import math
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar, Literal, Protocol, runtime_checkable

import numpy as np

from repertoire.behaviors.fusion import FusionPolicy
from repertoire.errors import ParameterError, PolicyError, UnknownNameError
from repertoire.world.mobile import PIONEER_3DX, RobotSpec
from repertoire.world.observation import Command, Observation

log = logging.getLogger(__name__)

_HEADINGS = np.radians(np.arange(-90.0, 90.1, 5.0))  # candidate headings, robot frame [rad]
_FREE_REACH = 8.0     # [m] free path reported along a heading with no obstacle
_MARGIN = 0.08        # [m] lateral margin added to the half width for the swept path
_LOOKAHEAD = 0.9      # [m] free path (from the robot centre) a heading needs to be taken
_STOP = 0.36          # [m] free path ahead at which forward speed reaches zero
_SLOW = 0.7           # [m] free path ahead over which speed ramps from zero to cruise
_HEADING_GAIN = 1.5   # [1/s] turn rate per radian of heading error
_TURN_RATE = 1.2      # [rad/s] the teachers' own turn-rate limit (the robot allows more)
_TURN_IN_PLACE = 1.1  # [rad] heading error at which forward speed reaches zero
_WALL_REACH = 3.0     # [m] a side whose nearest point is farther than this has no wall
_GAP_HALF_WIDTH = 0.5  # [m] half width of the band in which a gap's length is measured
_CORRIDOR_WIDTH = 3.6  # [m] walls farther apart than this make a hall, not a corridor
_CORRIDOR_SKEW = math.radians(35.0)  # left and right wall lines this far apart: no corridor
_GUARD_TIME = 0.5     # [s] ahead over which every command is checked against the footprint
_GUARD_MARGIN = 0.03  # [m] added around the footprint in that check
_CONFINED_TIME = 40.0   # [s] within _CONFINED_RADIUS of one place before the style escapes
_CONFINED_RADIUS = 2.0  # [m]
_REAR_CLEAR = 0.2     # [m] rear sonar echo beyond which backing up is allowed
_EPS = 1e-9


# -- the command-source protocol -----------------------------------------------------------------
@runtime_checkable
class Teacher(Protocol):
    """A command source: reset once per episode, then called once per control step."""

    def reset(self, seed: int | None = None) -> None:
        """Forget the last episode; ``seed`` fixes any random choice."""

    def __call__(self, obs: Observation) -> Command:
        """The command for this observation."""


# -- perception ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class Wall:
    """The nearest obstacle on one side: how far, and which way it runs (two estimates).

    ``distance`` and ``tangent`` come from the nearest point alone, so past a corner they turn
    around the corner (what a wall follower needs); ``across`` and ``direction`` come from a line
    fitted to the points within 1 m of it, so they stay on the wall past a door (what corridor
    centring needs).
    """

    distance: float   # [m] from the robot centre to the nearest point
    tangent: float    # [rad] robot-frame heading along the wall at that point, wall kept on its side
    across: float     # [m] from the robot centre to the fitted line
    direction: float  # [rad] heading of the fitted line, in the same sense as ``tangent``


@dataclass(frozen=True)
class Surroundings:
    """What a teacher knows at one step; robot frame, robot centre at the origin."""

    points: np.ndarray    # (N, 2) obstacle points: this scan plus remembered ones beside/behind
    distances: np.ndarray  # (N,) |p| of each point [m]
    free: np.ndarray      # (K,) free path of the robot's swept width along each of _HEADINGS [m]
    rear: float           # nearest echo of the sonars facing within 30 deg of straight back [m]
    echoes: np.ndarray    # (M, 2) sonar echo points beside and behind the robot, for safety only
    odometer: float       # distance travelled since reset [m]
    half_width: float     # half the swept width used for free paths [m]

    @functools.cached_property
    def right(self) -> Wall | None:
        """The nearest wall on the right, None when farther than ``_WALL_REACH``."""
        return nearest_wall(self.points, -1, distances=self.distances)

    @functools.cached_property
    def left(self) -> Wall | None:
        """The nearest wall on the left, None when farther than ``_WALL_REACH``."""
        return nearest_wall(self.points, 1, distances=self.distances)

    def free_along(self, heading: float) -> float:
        """Free path along one robot-frame heading [m]."""
        k = int(np.argmin(np.abs(_HEADINGS - heading)))
        if abs(_HEADINGS[k] - heading) < 1e-9:
            return float(self.free[k])
        return float(free_path(self.points, np.array([heading]), self.half_width)[0])

    def wall(self, side: int) -> Wall | None:
        """The wall on ``side`` (+1 left, -1 right)."""
        return self.left if side > 0 else self.right

    def open_side(self) -> int:
        """+1 when there is more free space to the left than to the right, else -1."""
        left = self.free[_HEADINGS > 0].sum()
        right = self.free[_HEADINGS < 0].sum()
        return 1 if left >= right else -1


def free_path(points: np.ndarray, headings: np.ndarray, half_width: float,
              reach: float = _FREE_REACH) -> np.ndarray:
    """How far the robot centre can go along each heading before a band of ``half_width`` hits."""
    c, s = np.cos(headings), np.sin(headings)
    along = points[:, :1] * c + points[:, 1:] * s
    across = points[:, 1:] * c - points[:, :1] * s
    hit = (along > 0.0) & (np.abs(across) < half_width)
    return np.where(hit, along, reach).min(axis=0, initial=reach)


def nearest_wall(points: np.ndarray, side: int, axis: float = 0.0, reach: float = _WALL_REACH,
                 distances: np.ndarray | None = None) -> Wall | None:
    """The nearest obstacle on ``side`` (+1 left, -1 right) of the line through the robot along
    ``axis`` (robot frame, 0 = its heading), and which way it runs.

    d = min |p| over the points on that side; the bearing phi is that of the soft-min centroid
    (weights exp(-(|p| - d) / 5 cm), which averages sensor noise along a flat wall); the tangent
    is phi - side * pi/2, so a wall parallel to the robot gives 0 and a corner just passed turns
    the tangent toward the corner. The line is the principal axis of the points within 1 m of
    the nearest one. ``distances`` (|p| of every point) saves recomputing them.
    """
    dist = np.hypot(points[:, 0], points[:, 1]) if distances is None else distances
    c, s = math.cos(axis), math.sin(axis)
    mine = side * (points[:, 1] * c - points[:, 0] * s) >= 0.0
    ranked = np.where(mine, dist, np.inf)
    i = int(ranked.argmin()) if len(ranked) else 0
    if len(ranked) == 0 or not ranked[i] <= reach:
        return None
    d = float(ranked[i])
    close = ranked < d + 0.25
    weight = np.exp((d - ranked[close]) / 0.05)
    nx, ny = weight @ points[close] / weight.sum()
    tangent = _wrap(math.atan2(ny, nx) - side * math.pi / 2)
    rel = points - points[i]
    patch = points[mine & (rel[:, 0] ** 2 + rel[:, 1] ** 2 < 1.0)]
    centre = patch.mean(axis=0)
    q = patch - centre
    sxx, syy, sxy = q[:, 0] @ q[:, 0], q[:, 1] @ q[:, 1], q[:, 0] @ q[:, 1]
    direction = 0.5 * math.atan2(2.0 * sxy, sxx - syy) if len(patch) > 2 else tangent
    if math.cos(direction - tangent) < 0.0:
        direction = _wrap(direction + math.pi)
    across = abs(centre[0] * math.sin(direction) - centre[1] * math.cos(direction))
    return Wall(d, tangent, float(across), direction)


class LocalMap:
    """Recent laser points carried along by odometry, so walls beside and behind stay known.

    The laser sees only ahead of its mounting point; rounding a corner or passing a door needs
    the wall beside the robot too. Every ``every``-th scan's hits (every ``stride``-th beam,
    closer than ``reach``) are stored in the odometry frame, integrated from the measured
    velocity, if the robot moved 2 cm (or turned 4 deg) since the last stored scan, and are
    kept for ``travel`` metres or ``scans`` stored scans. ``update`` returns this
    scan's hits plus the remembered points the laser cannot see now (behind its mounting line,
    up to ``behind`` back).
    """

    def __init__(self, travel: float = 1.5, scans: int = 12, every: int = 3, stride: int = 2,
                 reach: float = 2.5, behind: float = 1.0) -> None:
        self.travel, self.scans, self.every, self.stride, self.reach, self.behind = (
            travel, scans, every, stride, reach, behind)
        self.reset()

    def reset(self) -> None:
        """Forget all points and restart odometry at the origin."""
        self.pose = np.zeros(3)
        self.odometer = 0.0
        self.heading = 0.0   # unwrapped heading [rad], for counting full turns
        self.t: float | None = None
        self._count = 0
        self._last = (0.0, 0.0)   # odometer and heading at the last stored scan
        self._stored: deque[tuple[float, np.ndarray]] = deque()
        self._turns: deque[tuple[float, float]] = deque([(0.0, 0.0)])  # (odometer, heading)

    def advance(self, obs: Observation) -> float:
        """Integrate the measured velocity since the last observation; returns the time step."""
        dt = 0.0 if self.t is None else min(max(obs.t - self.t, 0.0), 1.0)
        self.t = obs.t
        v, w = obs.velocity
        x, y, th = self.pose
        if abs(w) < 1e-9:
            x, y = x + v * dt * math.cos(th), y + v * dt * math.sin(th)
        else:
            x += v / w * (math.sin(th + w * dt) - math.sin(th))
            y -= v / w * (math.cos(th + w * dt) - math.cos(th))
        self.pose = np.array([x, y, _wrap(th + w * dt)])
        self.odometer += abs(v) * dt
        self.heading += w * dt
        if self.odometer - self._turns[-1][0] >= 0.25:
            self._turns.append((self.odometer, self.heading))
            if len(self._turns) > 100:
                self._turns.popleft()
        return dt

    def turned(self, travel: float) -> float:
        """Net rotation [rad] (counter-clockwise positive) over the last ``travel`` metres."""
        for odometer, heading in self._turns:
            if self.odometer - odometer <= travel:
                return self.heading - heading
        return 0.0

    def forget_turns(self) -> None:
        """Restart the count of net rotation from here."""
        self._turns = deque([(self.odometer, self.heading)])

    def to_robot(self, xy: np.ndarray) -> np.ndarray:
        """Odometry-frame points (N, 2) in the current robot frame."""
        x, y, th = self.pose
        c, s = math.cos(th), math.sin(th)
        d = xy - (x, y)
        return np.column_stack((d[:, 0] * c + d[:, 1] * s, d[:, 1] * c - d[:, 0] * s))

    def to_odom(self, xy: np.ndarray) -> np.ndarray:
        """Robot-frame points (N, 2) in the odometry frame."""
        x, y, th = self.pose
        c, s = math.cos(th), math.sin(th)
        return np.column_stack((x + xy[:, 0] * c - xy[:, 1] * s, y + xy[:, 0] * s + xy[:, 1] * c))

    def update(self, obs: Observation) -> np.ndarray:
        """Store this scan and return all known obstacle points in the robot frame (N, 2)."""
        hit = obs.laser < obs.laser_max_range - 1e-6
        scan = obs.laser_points()[hit]
        moved = abs(self.odometer - self._last[0]) + 0.3 * abs(self.heading - self._last[1])
        if self._count % self.every == 0 and (moved > 0.02 or not self._stored):
            keep = obs.laser[hit][:: self.stride] < self.reach
            self._stored.append((self.odometer, self.to_odom(scan[:: self.stride][keep])))
            self._last = (self.odometer, self.heading)
        self._count += 1
        while len(self._stored) > 1 and (len(self._stored) > self.scans
                                         or self.odometer - self._stored[0][0] > self.travel):
            self._stored.popleft()
        old = self.to_robot(np.concatenate([p for _, p in self._stored]))
        unseen = (old[:, 0] < obs.laser_origin[0] - 0.02) & (old[:, 0] > -self.behind)
        return np.concatenate((scan, old[unseen]))


# -- the scripted teachers -----------------------------------------------------------------------
@dataclass
class ScriptedTeacher(abc.ABC):
    """The shared pipeline of the laser teachers: perceive, steer by style, stay safe, get unstuck.

    User hooks, written by each style: ``steer`` (required), ``escape`` and ``reset_style``.
    Framework methods, not overridden: ``reset``, ``__call__``, ``params``.
    """

    name: ClassVar[str] = ""

    goal_color: str = "green"     # colour of the goal blob to drive to when it is seen
    cruise: float = 0.4           # [m/s] forward speed on a clear, straight way
    stop_distance: float = 0.35   # [m] robot centre to goal at which the teacher stops
    stuck_time: float = 3.0       # [s] without 0.15 m of progress before recovery starts
    robot: RobotSpec = field(default=PIONEER_3DX, repr=False)  # body and limits of the robot

    def __post_init__(self) -> None:
        for key in ("cruise", "stop_distance", "stuck_time"):
            value = getattr(self, key)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ParameterError(f"teacher {self.name!r}: {key} must be a number > 0, got {value!r}")
        self._map = LocalMap()
        self.reset()

    # -- user hook -------------------------------------------------------------------------------
    @abc.abstractmethod
    def steer(self, s: Surroundings) -> tuple[float, int]:
        """The style's heading [rad, robot frame] and the side (+1 left, -1 right, 0 either) to
        prefer when that heading is blocked."""

    def escape(self, s: Surroundings) -> None:
        """Called when the robot has stayed within ``_CONFINED_RADIUS`` for ``_CONFINED_TIME``
        (a pocket the style keeps circling): change course for a while."""

    # -- framework -------------------------------------------------------------------------------
    def reset(self, seed: int | None = None) -> None:
        """Forget the last episode (memory, odometry, goal, recovery); ``seed`` fixes tie-breaks."""
        self._rng = np.random.default_rng(seed)
        self._map.reset()
        self._goal: tuple[np.ndarray, float] | None = None   # odometry-frame goal, time seen
        self._trail: deque[tuple[float, float, float]] = deque()
        self._region: deque[tuple[float, float, float]] = deque()   # one (t, x, y) a second
        self._recovery: tuple[float, int] | None = None       # end time, turn direction
        self._spin = 0                                        # committed in-place turn direction
        self.reset_style()

    def reset_style(self) -> None:
        """Reset the style's own state at the start of an episode."""

    def params(self) -> dict[str, Any]:
        """The teacher's parameters as a JSON-ready dict, for demonstration metadata."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.name != "robot"}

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
            log.debug("%s: confined to %.0f m for %.0f s at t=%.1f, changing course", self.name,
                      _CONFINED_RADIUS, _CONFINED_TIME, t)
            self.escape(s)
        if self._recovery is None and self._stuck(t):
            self._recovery = (t + 2.0, s.open_side())
            self._trail.clear()
            log.debug("%s: no progress for %.1f s at t=%.1f, recovering", self.name, self.stuck_time, t)
        if self._recovery is not None:
            if t < self._recovery[0]:
                return self._limit(self._guard(s, self._recover(s, t)))
            self._recovery = None
        if goal is not None:
            command = self._approach(s, goal)
        else:
            heading, prefer = self.steer(s)
            command = self._drive(s, heading, self.cruise, prefer)
        return self._limit(self._guard(s, command))

    def _perceive(self, obs: Observation) -> Surroundings:
        """Update the local map and gather this step's ``Surroundings``."""
        points = self._map.update(obs)
        dist = np.hypot(points[:, 0], points[:, 1])
        half_width = self.robot.width / 2 + _MARGIN
        rear = obs.sonar[np.abs(obs.sonar_angles) > math.radians(150.0) - 1e-6]
        aside = (np.abs(obs.sonar_angles) > math.radians(80.0)) & (obs.sonar < 1.0)
        return Surroundings(
            points=points, distances=dist, free=free_path(points, _HEADINGS, half_width),
            rear=float(rear.min()) if len(rear) else 0.0, echoes=obs.sonar_points()[aside],
            odometer=self._map.odometer,
            half_width=half_width)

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

    def _drive(self, s: Surroundings, heading: float, speed: float, prefer: int,
               need: float = _LOOKAHEAD) -> Command:
        """Safety layer: turn onto a heading with free path, slow down near obstacles.

        If the free path along ``heading`` is shorter than ``need``, take the nearest candidate
        heading that has it (ties lean to ``prefer``); with none, turn in place toward the more
        open side. omega = k (theta), v = speed * ramp(free ahead) * ramp(1 - |theta| / 1.1).
        """
        heading = _wrap(heading)
        if s.free_along(heading) < need:
            ok = s.free >= need
            if ok.any():
                cost = np.abs(_wrap(_HEADINGS - heading)) - 0.05 * prefer * _HEADINGS
                heading = float(_HEADINGS[ok][np.argmin(cost[ok])])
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
        gap = np.maximum(np.abs(dx * cos + dy * sin) - self.robot.length / 2,
                         np.abs(dy * cos - dx * sin) - self.robot.width / 2)   # (N, T), < 0 inside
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
    distance: float = 0.6          # [m] desired distance from the robot centre to the wall
    gain: float = 1.5              # k_d [rad/m] heading offset per metre of distance error
    max_offset: float = 0.6        # psi_max [rad] steepest approach to or from the wall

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
        self._leave_until = -1.0     # odometer until which a circled obstacle is being left
        self._swap_until = -1.0      # odometer until which the other wall is followed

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

    gain: float = 1.5              # k_c [rad/m] heading offset per metre off the target line
    max_offset: float = 0.6        # psi_max [rad]

    def reset_style(self) -> None:
        """Forget the corridor, the committed gap and any wall being followed out of a room."""
        self._width = 2.0
        self._commit: float | None = None        # odometry-frame heading chosen in a junction
        self._open_since: float | None = None    # odometer where the corridor was lost
        self._corridor_since: float | None = None
        self._explore = 0                        # side whose wall leads out of a room, 0: none
        self._axis: float | None = None          # odometry-frame heading of the corridor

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
            axis = _wrap(self._axis - th)
            left = nearest_wall(s.points, 1, axis, distances=s.distances)
            right = nearest_wall(s.points, -1, axis, distances=s.distances)
        corridor = (left is not None and right is not None and _parallel(left, right)
                    and left.across + right.across < _CORRIDOR_WIDTH)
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
                return _follow(wall, self._explore, d_ref, self.gain, self.max_offset), -self._explore
        if (self._open_since is not None and s.odometer - self._open_since > 8.0) \
                or abs(self._map.turned(15.0)) > 2 * math.pi:
            self._explore = int(self._rng.choice([-1, 1]))
            self._commit = None
            log.debug("%s: no corridor here, following the %s wall out", self.name,
                      "left" if self._explore > 0 else "right")
            return self.steer(s)
        if corridor:
            self._commit = None
            axis = _wrap(left.direction + _wrap(right.direction - left.direction) / 2)  # type: ignore[union-attr]
            self._axis = _wrap(th + axis)
            y = (right.across - left.across) / 2  # type: ignore[union-attr]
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
        free = np.minimum(s.free, free_path(s.points, _HEADINGS, _GAP_HALF_WIDTH))
        if self._commit is None:
            score = free - 0.3 * np.abs(_HEADINGS)
            best = np.flatnonzero(score >= score.max() - 0.2)
            sides = np.sign(_HEADINGS[best])
            if len(set(sides.tolist()) - {0.0}) > 1:
                best = best[sides == self._rng.choice([-1.0, 1.0])]
            heading = float(_HEADINGS[best[np.argmax(score[best])]])
            if abs(heading) > math.radians(20.0):
                self._commit = _wrap(th + heading)
            return heading
        score = free - 0.3 * np.abs(_wrap(_HEADINGS - (self._commit - th)))
        return float(_HEADINGS[np.argmax(score)])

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

    amplitude: float = 0.5         # A as a fraction of the corridor half-width
    wavelength: float = 6.0        # [m] of travel per full left-right-left period

    def __post_init__(self) -> None:
        if not (isinstance(self.amplitude, (int, float)) and 0.0 <= self.amplitude <= 0.9):
            raise ParameterError(f"slalom amplitude must be 0..0.9 of the half-width, got {self.amplitude!r}")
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
    return abs(_wrap(left.direction - right.direction)) < _CORRIDOR_SKEW


# -- a learned policy as a teacher --------------------------------------------------------------
class PolicyTeacher:
    """``fusion:PATH``: drives by a saved fusion policy, to test that a learned style recovers."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.policy = FusionPolicy.load(self.path)
        self.name = self.spec = f"fusion:{self.path}"

    def reset(self, seed: int | None = None) -> None:
        """Reset the policy (fusion policies are stateless)."""
        self.policy.reset(seed)

    def __call__(self, obs: Observation) -> Command:
        """The policy's command for this observation."""
        return self.policy(obs)

    def params(self) -> dict[str, Any]:
        """The policy file, for demonstration metadata."""
        return {"path": str(self.path)}


# -- registry ------------------------------------------------------------------------------------
_STYLES: dict[str, Callable[..., ScriptedTeacher]] = {
    "keep-right": functools.partial(WallFollower, side="right"),
    "keep-left": functools.partial(WallFollower, side="left"),
    "center": CorridorCenter,
    "slalom": Slalom,
}
_FUSION = "fusion:"


def teacher_names() -> list[str]:
    """The scripted styles; ``make_teacher`` also takes ``fusion:PATH`` to drive by a policy file."""
    return list(_STYLES)


def make_teacher(spec: str, **kwargs: Any) -> Teacher:
    """The teacher named ``spec`` (a style, or ``fusion:PATH``) with ``kwargs`` as its parameters."""
    if spec.startswith(_FUSION):
        path = spec[len(_FUSION):]
        if not path:
            raise PolicyError("teacher 'fusion:' names no policy file; write fusion:PATH, e.g. fusion:policy.json")
        if kwargs:
            raise ParameterError(f"teacher {spec!r} takes no parameters (the policy file holds them), "
                                 f"got {', '.join(sorted(kwargs))}")
        return PolicyTeacher(path)
    if spec not in _STYLES:
        raise UnknownNameError(
            f"unknown teacher {spec!r}; choose one of: {', '.join(_STYLES)}, or fusion:PATH "
            "(a fusion policy file)")
    factory = _STYLES[spec]
    cls = factory.func if isinstance(factory, functools.partial) else factory
    fields = {f.name for f in dataclasses.fields(cls) if f.init} - {"side"}
    unknown = sorted(set(kwargs) - fields)
    if unknown:
        raise ParameterError(f"teacher {spec!r} has no parameter {unknown[0]!r}; its parameters are: "
                             f"{', '.join(sorted(fields))}")
    return factory(**kwargs)


def _wrap(angle: float | np.ndarray) -> Any:
    """Wrap angles to (-pi, pi]."""
    if isinstance(angle, (float, int)):
        wrapped = math.remainder(angle, 2 * math.pi)
        return math.pi if wrapped == -math.pi else wrapped
    return np.pi - np.mod(np.pi - np.asarray(angle, dtype=float), 2 * np.pi)
