"""The simulated Pioneer 3DX: differential drive, SICK-like laser, sonar rings, blob camera.

    >>> robot = DiffDriveRobot(load_world("two-corridors"), sensor_noise=0.01)
    >>> obs = robot.reset(seed=1)                    # at the world's start, noise from seed 1
    >>> obs = robot.step(Command(0.4, 0.1))          # one 10 Hz control step
    >>> obs = robot.reset(seed=3, start="random")    # a free pose drawn from seed 3
    >>> obs = robot.reset(start=(4.0, 2.5, 0.0))     # here; noise goes on from the last reset

``DiffDriveRobot`` is a ``repertoire.world.base.Robot``: ``reset(seed)`` places the robot and
returns the first ``Observation``; ``step(command)`` applies a velocity command for one control
period and returns the next one. A collision stops the robot at its last free pose;
``collisions`` counts contacts (a robot that keeps pushing against the same wall is one
collision, however many steps).

Where a run starts: at ``start`` when one is given, at a free pose drawn from the seed for
``start="random"``, and otherwise at the world's own start (``World.start_pose``: the declared
start of a built-in world, a deterministic default on a ROS map).

Seeding (the rule of ``base.py``): an integer seed gives two generators,
``np.random.SeedSequence(seed).spawn(2)``, one for the layout (the drawn start) and one for
sensor noise; ``reset()`` without a seed goes on drawing from both, and before any seeded
reset they are those of ``base.DEFAULT_SEED``, so no run depends on OS entropy.

Every step casts all rays (laser beams, sonar cone rays, camera sight lines) in one vectorized
call of ``OccupancyGrid.raycast``; motion over a step is integrated in substeps no longer than
half a cell, and the footprint is checked at all substeps at once, so thin walls cannot be
tunnelled through.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal, TypeAlias

import numpy as np

from repertoire.errors import ParameterError, PoseError
from repertoire.world.base import DEFAULT_SEED
from repertoire.world.geometry import unicycle_arc, wrap_angle
from repertoire.world.observation import Blob, Command, Observation
from repertoire.world.worlds import World

log = logging.getLogger(__name__)

_FRONT_SONAR_DEG = (90.0, 50.0, 30.0, 10.0, -10.0, -30.0, -50.0, -90.0)
_REAR_SONAR_DEG = (-90.0, -130.0, -150.0, -170.0, 170.0, 150.0, 130.0, 90.0)
_FRONT_SONAR_XY = (
    (0.069, 0.136),
    (0.114, 0.119),
    (0.148, 0.078),
    (0.166, 0.027),
    (0.166, -0.027),
    (0.148, -0.078),
    (0.114, -0.119),
    (0.069, -0.136),
)
_REAR_SONAR_XY = (
    (-0.157, -0.136),
    (-0.203, -0.119),
    (-0.237, -0.078),
    (-0.255, -0.027),
    (-0.255, 0.027),
    (-0.237, 0.078),
    (-0.203, 0.119),
    (-0.157, 0.136),
)

#: a pose (x, y, theta) in the world frame [m, m, rad]
Pose: TypeAlias = np.ndarray | Sequence[float]
#: where ``DiffDriveRobot.reset`` starts a run: a pose, ``"random"`` (drawn from the seed), or
#: None (the world's own start)
Start: TypeAlias = Pose | Literal["random"] | None
RANDOM_START = "random"


@dataclass(frozen=True)
class LaserSpec:
    """A planar scanning range finder (SICK LMS-200: 181 beams over 180 deg, 8 m mode)."""

    origin: tuple[float, float] = (0.17, 0.0)  # mounting point in the robot frame [m]
    n_beams: int = 181
    fov: float = math.pi  # total field of view [rad], centred ahead
    max_range: float = 8.0  # [m]
    noise: float = 1.0  # range std per unit of sensor_noise [m]

    @property
    def angles(self) -> np.ndarray:
        """Beam angles in the robot frame, right to left."""
        return np.linspace(-self.fov / 2, self.fov / 2, self.n_beams)


@dataclass(frozen=True)
class SonarSpec:
    """The Pioneer 3DX front and rear sonar rings, 8 transducers each."""

    origins: tuple[tuple[float, float], ...] = _FRONT_SONAR_XY + _REAR_SONAR_XY
    angles_deg: tuple[float, ...] = _FRONT_SONAR_DEG + _REAR_SONAR_DEG
    cone: float = math.radians(15.0)  # full beam width [rad]
    rays_per_cone: int = 5  # rays cast per transducer; reading = nearest
    min_range: float = 0.1  # echoes closer than this read min_range [m]
    max_range: float = 5.0  # [m]
    noise: float = 2.0  # range std per unit of sensor_noise [m]

    @property
    def angles(self) -> np.ndarray:
        """Transducer axis angles in the robot frame [rad]."""
        return np.radians(self.angles_deg)


@dataclass(frozen=True)
class CameraSpec:
    """A pan-tilt-zoom colour camera with blob tracking (bearing and range of each blob)."""

    origin: tuple[float, float] = (0.12, 0.0)  # [m] in the robot frame
    fov: float = math.radians(90.0)  # horizontal field of view at wide zoom [rad]
    max_range: float = 10.0  # blobs farther than this are too small [m]
    noise: float = 1.0  # bearing std [rad] and relative range std per unit


@dataclass(frozen=True)
class RobotSpec:
    """Body, limits and sensor rig of a differential-drive robot (defaults: Pioneer 3DX)."""

    name: str = "pioneer-3dx"
    length: float = 0.455  # footprint along x [m] (datasheet)
    width: float = 0.381  # footprint along y [m] (datasheet)
    v_max: float = 1.2  # max forward speed [m/s] (datasheet)
    omega_max: float = math.radians(300.0)  # max turn rate [rad/s] (datasheet)
    accel_max: float = 1.0  # translational acceleration limit [m/s^2]
    alpha_max: float = 6.0  # rotational acceleration limit [rad/s^2]
    laser: LaserSpec = field(default_factory=LaserSpec)
    sonar: SonarSpec = field(default_factory=SonarSpec)
    camera: CameraSpec = field(default_factory=CameraSpec)

    @property
    def radius(self) -> float:
        """Radius of the circle that holds the footprint (its swing radius)."""
        return math.hypot(self.length, self.width) / 2

    def footprint(self, spacing: float) -> np.ndarray:
        """Points on the footprint's outline, at most ``spacing`` apart, robot frame (P, 2)."""
        hx, hy = self.length / 2, self.width / 2
        nx = max(2, math.ceil(self.length / spacing) + 1)
        ny = max(2, math.ceil(self.width / spacing) + 1)
        xs, ys = np.linspace(-hx, hx, nx), np.linspace(-hy, hy, ny)
        return np.unique(
            np.concatenate(
                [
                    np.column_stack((xs, np.full(nx, hy))),
                    np.column_stack((xs, np.full(nx, -hy))),
                    np.column_stack((np.full(ny, hx), ys)),
                    np.column_stack((np.full(ny, -hx), ys)),
                ]
            ),
            axis=0,
        )

    def sensors(self) -> dict[str, dict[str, object]]:
        """Each sensor's mounting pose, beam angles and range limits, as stored in metadata."""
        return {
            "laser": {
                "origin": list(self.laser.origin),
                "angles": self.laser.angles.tolist(),
                "max_range": self.laser.max_range,
            },
            "sonar": {
                "origins": [list(o) for o in self.sonar.origins],
                "angles": self.sonar.angles.tolist(),
                "cone": self.sonar.cone,
                "min_range": self.sonar.min_range,
                "max_range": self.sonar.max_range,
            },
            "camera": {
                "origin": list(self.camera.origin),
                "fov": self.camera.fov,
                "max_range": self.camera.max_range,
            },
        }


PIONEER_3DX = RobotSpec()


class DiffDriveRobot:
    """A differential-drive robot in a ``World``, stepped at a fixed control rate.

    Satisfies ``repertoire.world.base.Robot[Observation, Command]``. ``start_clearance`` [m] is
    the clearance a randomly drawn start needs (default: the swing radius plus 0.15 m).
    """

    def __init__(
        self,
        world: World,
        spec: RobotSpec = PIONEER_3DX,
        *,
        rate: float = 10.0,
        sensor_noise: float = 0.01,
        start_clearance: float | None = None,
    ) -> None:
        if not (rate > 0 and math.isfinite(rate)):
            raise ParameterError(f"control rate must be a positive number of Hz, got {rate}")
        if not (sensor_noise >= 0 and math.isfinite(sensor_noise)):
            raise ParameterError(
                f"sensor noise must be >= 0 (0 gives exact readings), got {sensor_noise}"
            )
        self.world = world
        self.spec = spec
        self.rate = float(rate)
        self.dt = 1.0 / self.rate
        self.sensor_noise = float(sensor_noise)
        self.start_clearance = spec.radius + 0.15 if start_clearance is None else start_clearance
        self._footprint = spec.footprint(spacing=world.grid.resolution / 2)
        self._build_ray_rig()
        self.pose = np.zeros(3)
        self.velocity = Command(0.0, 0.0)
        self.t = 0.0
        self.steps = 0
        self.collisions = 0
        self._in_contact = False
        self._layout_rng, self._rng = _generators(DEFAULT_SEED)  # layout and sensor noise
        self._seeded = False  # whether any reset has run yet

    def _build_ray_rig(self) -> None:
        laser, sonar = self.spec.laser, self.spec.sonar
        offsets = np.linspace(-sonar.cone / 2, sonar.cone / 2, sonar.rays_per_cone)
        n_sonar = len(sonar.angles_deg)
        self._laser_angles = laser.angles
        self._sonar_angles = sonar.angles
        self._sonar_origins = np.asarray(sonar.origins, dtype=float)
        # Robot-frame ray origins and angles for laser beams then sonar cone rays.
        self._ray_origins = np.vstack(
            (
                np.tile(laser.origin, (laser.n_beams, 1)),
                np.repeat(self._sonar_origins, sonar.rays_per_cone, axis=0),
            )
        )
        self._ray_angles = np.concatenate(
            (self._laser_angles, (self._sonar_angles[:, None] + offsets[None, :]).ravel())
        )
        self._n_laser = laser.n_beams
        self._sonar_shape = (n_sonar, sonar.rays_per_cone)
        self._max_range = max(laser.max_range, sonar.max_range, self.spec.camera.max_range)

    # -- episode -------------------------------------------------------------------------------
    def reset(self, seed: int | None = None, *, start: Start = None) -> Observation:
        """Start a new run and return its first observation.

        ``seed``: an integer reseeds the layout and noise generators (module docstring);
        None goes on with the previous reset's (``DEFAULT_SEED`` at the first). ``start``: a
        pose (x, y, theta), ``"random"`` for a free pose with ``start_clearance`` drawn from
        the layout generator, or None for the world's start (``World.start_pose``).
        """
        if seed is not None or not self._seeded:
            self._layout_rng, self._rng = _generators(DEFAULT_SEED if seed is None else seed)
        self._seeded = True
        if isinstance(start, str):
            if start != RANDOM_START:
                raise ParameterError(
                    f"start must be a pose x,y,theta, {RANDOM_START!r} or None "
                    f"(the world's start), got {start!r}"
                )
            pose = self.world.grid.sample_free_pose(
                self._layout_rng, clearance=self.start_clearance
            )
        else:
            pose = self.world.start_pose() if start is None else np.asarray(start, dtype=float)
            self.check_pose(pose)
        self.pose = np.array([pose[0], pose[1], pose[2]], dtype=float)
        self.pose[2:] = wrap_angle(self.pose[2:])
        self.velocity = Command(0.0, 0.0)
        self.t, self.steps, self.collisions = 0.0, 0, 0
        self._in_contact = False
        return self.observe(collision=False)

    def check_pose(self, pose: np.ndarray) -> None:
        """Raise ``PoseError`` unless ``pose`` is finite, in the map and collision-free."""
        grid = self.world.grid
        if pose.shape != (3,) or not np.all(np.isfinite(pose)):
            raise PoseError(f"start pose must be three finite numbers x,y,theta, got {pose}")
        xmin, ymin, xmax, ymax = grid.bounds
        if not (xmin <= pose[0] <= xmax and ymin <= pose[1] <= ymax):
            raise PoseError(
                f"start pose ({pose[0]:g}, {pose[1]:g}) is outside world {self.world.name!r}, "
                f"whose extent is x {xmin:g}..{xmax:g}, y {ymin:g}..{ymax:g} m; pick a pose inside"
            )
        if self._collides(pose[None, :])[0]:
            hint = grid.sample_free_pose(np.random.default_rng(0), clearance=self.start_clearance)
            raise PoseError(
                f"start pose ({pose[0]:g}, {pose[1]:g}) puts the robot inside an obstacle of "
                f"world {self.world.name!r}; pick a free pose such as "
                f"--start {hint[0]:.2f},{hint[1]:.2f},{hint[2]:.2f}, or omit --start"
            )

    # -- control -------------------------------------------------------------------------------
    def step(self, command: Command | tuple[float, float]) -> Observation:
        """Apply ``command`` for one control period, integrate motion, and observe."""
        v_cmd, w_cmd = float(command[0]), float(command[1])
        if not (math.isfinite(v_cmd) and math.isfinite(w_cmd)):
            raise ParameterError(f"command must be finite, got v={v_cmd}, omega={w_cmd}")
        spec, dt = self.spec, self.dt
        v_cmd = min(max(v_cmd, -spec.v_max), spec.v_max)
        w_cmd = min(max(w_cmd, -spec.omega_max), spec.omega_max)
        v = self.velocity.v + np.clip(
            v_cmd - self.velocity.v, -spec.accel_max * dt, spec.accel_max * dt
        )
        w = self.velocity.omega + np.clip(
            w_cmd - self.velocity.omega, -spec.alpha_max * dt, spec.alpha_max * dt
        )
        reach = abs(v) * dt + abs(w) * dt * spec.radius
        n_sub = max(1, math.ceil(reach / (0.5 * self.world.grid.resolution)))
        poses = unicycle_arc(self.pose, float(v), float(w), dt * np.arange(1, n_sub + 1) / n_sub)
        hits = self._collides(poses)
        collision = bool(hits.any())
        if collision:
            first = int(np.argmax(hits))
            if first > 0:
                self.pose = poses[first - 1]
            self.velocity = Command(0.0, 0.0)
            self.collisions += not self._in_contact
        else:
            self.pose = poses[-1]
            self.velocity = Command(float(v), float(w))
        self._in_contact = collision
        self.pose[2:] = wrap_angle(self.pose[2:])
        self.t += dt
        self.steps += 1
        return self.observe(collision=collision)

    def _collides(self, poses: np.ndarray) -> np.ndarray:
        """For each pose (S, 3), whether the footprint outline touches a blocked cell."""
        c, s = np.cos(poses[:, 2]), np.sin(poses[:, 2])
        fx, fy = self._footprint[:, 0], self._footprint[:, 1]
        px = poses[:, 0:1] + c[:, None] * fx - s[:, None] * fy
        py = poses[:, 1:2] + s[:, None] * fx + c[:, None] * fy
        return ~np.all(self.world.grid.is_free(np.stack((px, py), axis=-1)), axis=1)

    # -- sensing -------------------------------------------------------------------------------
    def observe(self, collision: bool = False) -> Observation:
        """Read every sensor at the current pose."""
        spec, noise = self.spec, self.sensor_noise
        x, y, th = self.pose
        c, s = math.cos(th), math.sin(th)
        rot = np.array([[c, -s], [s, c]])
        cam = spec.camera
        cam_xy = np.array([x, y]) + rot @ np.asarray(cam.origin)
        targets = self.world.targets
        tgt_xy = np.array([[t.x, t.y] for t in targets]).reshape(-1, 2)
        tgt_vec = tgt_xy - cam_xy
        tgt_dist = np.hypot(tgt_vec[:, 0], tgt_vec[:, 1])
        tgt_world_angle = np.arctan2(tgt_vec[:, 1], tgt_vec[:, 0])

        origins = np.vstack(
            (np.array([x, y]) + self._ray_origins @ rot.T, np.tile(cam_xy, (len(targets), 1)))
        )
        angles = np.concatenate((th + self._ray_angles, tgt_world_angle))
        ranges = self.world.grid.raycast(origins, angles, self._max_range)

        laser = ranges[: self._n_laser]
        n_sonar_rays = self._sonar_shape[0] * self._sonar_shape[1]
        sonar = ranges[self._n_laser : self._n_laser + n_sonar_rays].reshape(self._sonar_shape)
        sonar = sonar.min(axis=1)
        sight = ranges[self._n_laser + n_sonar_rays :]
        if noise > 0:
            laser = laser + self._rng.normal(0.0, noise * spec.laser.noise, laser.shape)
            sonar = sonar + self._rng.normal(0.0, noise * spec.sonar.noise, sonar.shape)
        laser = np.clip(laser, 0.0, spec.laser.max_range)
        sonar = np.clip(sonar, spec.sonar.min_range, spec.sonar.max_range)

        blobs = []
        bearing = wrap_angle(tgt_world_angle - th)
        for i, target in enumerate(targets):
            visible = (
                abs(bearing[i]) <= cam.fov / 2
                and tgt_dist[i] <= cam.max_range
                and sight[i] >= tgt_dist[i] - target.radius
            )
            if not visible:
                continue
            b, r = float(bearing[i]), float(tgt_dist[i])
            if noise > 0:
                b += float(self._rng.normal(0.0, noise * cam.noise))
                r *= 1.0 + float(self._rng.normal(0.0, noise * cam.noise))
            # wrapped as an array, as every recorded bearing was (floats may differ by an ulp)
            wrapped = float(wrap_angle(np.asarray(b)))
            blobs.append(Blob(color=target.color, bearing=wrapped, range=max(r, 0.0)))

        return Observation(
            t=self.t,
            laser=laser,
            laser_angles=self._laser_angles,
            laser_origin=np.asarray(spec.laser.origin, dtype=float),
            laser_max_range=spec.laser.max_range,
            sonar=sonar,
            sonar_angles=self._sonar_angles,
            sonar_origins=self._sonar_origins,
            sonar_max_range=spec.sonar.max_range,
            sonar_cone=spec.sonar.cone,
            blobs=tuple(blobs),
            pose=self.pose.copy(),
            velocity=self.velocity,
            collision=collision,
        )

    def distance_to(self, x: float, y: float) -> float:
        """Distance from the robot's centre to the world point (x, y) [m]."""
        return math.hypot(x - self.pose[0], y - self.pose[1])


def _generators(seed: int) -> tuple[np.random.Generator, np.random.Generator]:
    """The layout and sensor-noise generators of ``seed`` (the derivation recordings rely on)."""
    layout, noise = (np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(2))
    return layout, noise
