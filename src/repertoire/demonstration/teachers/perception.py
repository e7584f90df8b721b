"""What a scripted teacher knows of its surroundings, built from the observation alone.

A teacher sees the laser, the sonars and its measured velocity, never the world or
``obs.pose``. From them it keeps a ``LocalMap`` of recent laser points carried along by
odometry (so walls beside and behind stay known) and gathers, each step, the ``Surroundings``:
the obstacle points, the free path along each candidate heading and the nearest ``Wall`` on
each side.

    >>> from repertoire.world.mobile import DiffDriveRobot
    >>> from repertoire.world.worlds import load_world
    >>> obs = DiffDriveRobot(load_world("two-corridors")).reset(seed=0)
    >>> local = LocalMap()
    >>> local.advance(obs)
    0.0
    >>> points = local.update(obs)                      # (N, 2), robot frame
    >>> wall = nearest_wall(points, side=-1)            # the nearest wall on the right
    >>> wall.distance, wall.tangent                     # [m], [rad] along it

Robot frame throughout: x forward, y to the left, the robot centre at the origin.
"""

from __future__ import annotations

import functools
import math
from collections import deque
from dataclasses import dataclass

import numpy as np

from repertoire.world.geometry import free_path, wrap_angle
from repertoire.world.observation import Observation

#: candidate headings a teacher chooses from, robot frame [rad], right to left in 5 deg steps
HEADINGS = np.radians(np.arange(-90.0, 90.1, 5.0))
#: [m] the free path reported along a heading with no obstacle
FREE_REACH = 8.0
#: [m] a side whose nearest point is farther than this has no wall
WALL_REACH = 3.0


@dataclass(frozen=True)
class Wall:
    """The nearest obstacle on one side: how far, and which way it runs (two estimates).

    ``distance`` and ``tangent`` come from the nearest point alone, so past a corner they turn
    around the corner (what a wall follower needs); ``across`` and ``direction`` come from a line
    fitted to the points within 1 m of it, so they stay on the wall past a door (what corridor
    centring needs).
    """

    distance: float  # [m] from the robot centre to the nearest point
    tangent: float  # [rad] robot-frame heading along the wall there, the wall on its side
    across: float  # [m] from the robot centre to the fitted line
    direction: float  # [rad] heading of the fitted line, in the same sense as ``tangent``


@dataclass(frozen=True)
class Surroundings:
    """What a teacher knows at one step; robot frame, robot centre at the origin."""

    points: np.ndarray  # (N, 2) obstacle points: this scan plus remembered ones beside/behind
    distances: np.ndarray  # (N,) |p| of each point [m]
    free: np.ndarray  # (K,) free path of the robot's swept width along each of HEADINGS [m]
    rear: float  # nearest echo of the sonars facing within 30 deg of straight back [m]
    echoes: np.ndarray  # (M, 2) sonar echo points beside and behind the robot, for safety only
    odometer: float  # distance travelled since reset [m]
    half_width: float  # half the swept width used for free paths [m]

    @functools.cached_property
    def right(self) -> Wall | None:
        """The nearest wall on the right, None when farther than ``WALL_REACH``."""
        return nearest_wall(self.points, -1, distances=self.distances)

    @functools.cached_property
    def left(self) -> Wall | None:
        """The nearest wall on the left, None when farther than ``WALL_REACH``."""
        return nearest_wall(self.points, 1, distances=self.distances)

    def free_along(self, heading: float) -> float:
        """Free path along one robot-frame heading [m]."""
        k = int(np.argmin(np.abs(HEADINGS - heading)))
        if abs(HEADINGS[k] - heading) < 1e-9:
            return float(self.free[k])
        return float(free_path(self.points, np.array([heading]), self.half_width, FREE_REACH)[0])

    def wall(self, side: int) -> Wall | None:
        """The wall on ``side`` (+1 left, -1 right)."""
        return self.left if side > 0 else self.right

    def open_side(self) -> int:
        """+1 when there is more free space to the left than to the right, else -1."""
        left = self.free[HEADINGS > 0].sum()
        right = self.free[HEADINGS < 0].sum()
        return 1 if left >= right else -1


def nearest_wall(
    points: np.ndarray,
    side: int,
    axis: float = 0.0,
    reach: float = WALL_REACH,
    distances: np.ndarray | None = None,
) -> Wall | None:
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
    tangent = wrap_angle(math.atan2(ny, nx) - side * math.pi / 2)
    rel = points - points[i]
    patch = points[mine & (rel[:, 0] ** 2 + rel[:, 1] ** 2 < 1.0)]
    centre = patch.mean(axis=0)
    q = patch - centre
    sxx, syy, sxy = q[:, 0] @ q[:, 0], q[:, 1] @ q[:, 1], q[:, 0] @ q[:, 1]
    direction = 0.5 * math.atan2(2.0 * sxy, sxx - syy) if len(patch) > 2 else tangent
    if math.cos(direction - tangent) < 0.0:
        direction = wrap_angle(direction + math.pi)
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

    def __init__(
        self,
        travel: float = 1.5,
        scans: int = 12,
        every: int = 3,
        stride: int = 2,
        reach: float = 2.5,
        behind: float = 1.0,
    ) -> None:
        self.travel, self.scans, self.every, self.stride, self.reach, self.behind = (
            travel,
            scans,
            every,
            stride,
            reach,
            behind,
        )
        self.reset()

    def reset(self) -> None:
        """Forget all points and restart odometry at the origin."""
        self.pose = np.zeros(3)
        self.odometer = 0.0
        self.heading = 0.0  # unwrapped heading [rad], for counting full turns
        self.t: float | None = None
        self._count = 0
        self._last = (0.0, 0.0)  # odometer and heading at the last stored scan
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
        self.pose = np.array([x, y, wrap_angle(th + w * dt)])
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
        while len(self._stored) > 1 and (
            len(self._stored) > self.scans or self.odometer - self._stored[0][0] > self.travel
        ):
            self._stored.popleft()
        old = self.to_robot(np.concatenate([p for _, p in self._stored]))
        unseen = (old[:, 0] < obs.laser_origin[0] - 0.02) & (old[:, 0] > -self.behind)
        return np.concatenate((scan, old[unseen]))
