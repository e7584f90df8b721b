"""Control steps per second of our simulated Pioneer 3DX against ir-sim, on the same map.

    $ python benchmarks/bench_world.py                          # Willow Garage map, 2000 steps
    $ python benchmarks/bench_world.py --steps 500 --map path/to/map.yaml

Prints one JSON line. Both simulators drive a robot of the Pioneer 3DX footprint with the same
command sequence from the same start pose, and every step of both does motion, a collision check
and a laser scan of the same map (ours also casts 16 sonars x 5 rays and the camera's sight lines):

    OccupancyGrid --blocked cells--> PNG (temp dir) --> ir-sim obstacle_map --> ir-sim env.step
         |                                                                       (headless)
         +--> DiffDriveRobot.step                       same commands, same start pose

ir-sim is stepped headless (no figure, no rendering) with its logging off. It turns the image
into the boundary line segments of the union of the blocked cells; see benchmarks/README.md.
Needs the ``bench`` extra: ``pip install -e '.[bench]'``.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import math
import platform
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from PIL import Image

import repertoire
from repertoire.errors import PoseError, RepertoireError
from repertoire.world.grid import OccupancyGrid
from repertoire.world.mobile import PIONEER_3DX, DiffDriveRobot, RobotSpec
from repertoire.world.observation import Command
from repertoire.world.worlds import World, load_world

DEFAULT_MAP = (
    Path(__file__).resolve().parents[1].parent
    / "shared"
    / "data"
    / "maps"
    / "willow_garage"
    / "willow-full-0.05.yaml"
)
SPEED = 0.3  # forward speed of the command sequence [m/s]
WOBBLE = 0.2  # relative swing of the turn rate around its mean
WOBBLE_PERIOD = 150  # steps per swing of the turn rate
WARMUP_STEPS = 20  # untimed steps before each timed run (then the robot is reset)


# -- the shared drive ----------------------------------------------------------------------------
def open_circle(grid: OccupancyGrid, spec: RobotSpec) -> tuple[np.ndarray, float]:
    """A start pose and circle radius that keep the robot in the map's most open spot.

    The robot starts below the free cell farthest from any blocked cell, heading +x, and turns
    left, so it circles that cell; the radius leaves room for the wobble of the turn rate.
    """
    rows, cols = grid.shape
    ox, oy, _ = grid.origin
    xs = ox + (np.arange(cols) + 0.5) * grid.resolution
    ys = oy + (np.arange(rows) + 0.5) * grid.resolution
    centres = np.stack(np.meshgrid(xs, ys), axis=-1)
    clearance = grid.clearance(centres)
    r, c = np.unravel_index(int(np.argmax(clearance)), clearance.shape)
    radius = min(1.0, 0.6 * (float(clearance[r, c]) - spec.radius))
    if radius <= 0.1:
        raise PoseError(
            f"map {grid.name} has no spot with {spec.radius + 0.2:.2f} m of clearance "
            "to drive a circle in; pass a map with an open room"
        )
    return np.array([xs[c], ys[r] - radius, 0.0]), radius


def command_sequence(n: int, radius: float) -> list[Command]:
    """Constant forward speed, turn rate slowly swinging around the circle's ``SPEED / radius``."""
    k = np.arange(n)
    omega = SPEED / radius * (1.0 + WOBBLE * np.sin(2.0 * np.pi * k / WOBBLE_PERIOD))
    return [Command(SPEED, float(w)) for w in omega]


# -- our side ------------------------------------------------------------------------------------
def bench_ours(world: World, start: np.ndarray, commands: list[Command]) -> dict[str, float]:
    """Steps per second of ``DiffDriveRobot`` with all sensors, after a warm-up."""
    robot = DiffDriveRobot(world)
    robot.reset(seed=0, start=start)
    for command in commands[:WARMUP_STEPS]:
        robot.step(command)
    robot.reset(seed=0, start=start)
    t0 = time.perf_counter()
    for command in commands:
        robot.step(command)
    elapsed = time.perf_counter() - t0
    return {"steps_per_s": len(commands) / elapsed, "collisions": robot.collisions}


def ray_rig(spec: RobotSpec) -> tuple[np.ndarray, np.ndarray, float]:
    """Robot-frame origins and angles of the laser beams and sonar cone rays, and the reach."""
    laser, sonar = spec.laser, spec.sonar
    offsets = np.linspace(-sonar.cone / 2, sonar.cone / 2, sonar.rays_per_cone)
    origins = np.vstack(
        (
            np.tile(laser.origin, (laser.n_beams, 1)),
            np.repeat(np.asarray(sonar.origins), sonar.rays_per_cone, axis=0),
        )
    )
    angles = np.concatenate((laser.angles, (sonar.angles[:, None] + offsets).ravel()))
    reach = max(laser.max_range, sonar.max_range, spec.camera.max_range)
    return origins, angles, reach


def bench_raycast(
    grid: OccupancyGrid, spec: RobotSpec, pose: np.ndarray, repeats: int = 1000
) -> tuple[int, float]:
    """Microseconds per ``raycast`` of the laser + sonar rays (the bulk of a step) at ``pose``."""
    origins, angles, reach = ray_rig(spec)
    c, s = math.cos(pose[2]), math.sin(pose[2])
    world_origins = pose[:2] + origins @ np.array([[c, s], [-s, c]])
    world_angles = pose[2] + angles
    grid.raycast(world_origins, world_angles, reach)
    t0 = time.perf_counter()
    for _ in range(repeats):
        grid.raycast(world_origins, world_angles, reach)
    return len(angles), (time.perf_counter() - t0) / repeats * 1e6


def exact_run(
    world: World, start: np.ndarray, commands: list[Command]
) -> tuple[np.ndarray, np.ndarray]:
    """Our noise-free laser scan at ``start`` and pose after ``commands``, to compare with
    ir-sim."""
    robot = DiffDriveRobot(world, sensor_noise=0.0)
    scan = robot.reset(start=start).laser
    for command in commands:
        robot.step(command)
    return scan, robot.pose.copy()


# -- ir-sim's side -------------------------------------------------------------------------------
def import_irsim():
    """Import ir-sim quietly (it prints its matplotlib backend attempts) with logging off."""
    try:
        with contextlib.redirect_stdout(io.StringIO()):
            import irsim
        from loguru import logger
    except ImportError:
        raise SystemExit(
            "error: ir-sim is not installed; install the bench extra with pip install -e '.[bench]'"
        ) from None
    logger.disable("irsim")
    return irsim


def irsim_world_yaml(
    grid: OccupancyGrid, blocked: np.ndarray, spec: RobotSpec, start: np.ndarray, folder: Path
) -> Path:
    """Write ir-sim's world YAML and its obstacle image for ``blocked`` cells into ``folder``.

    ir-sim reads the image with matplotlib, calls a pixel an obstacle when 100 * (1 - gray) > 50
    and puts the image's top row at the highest y (as map_server does), so black = blocked,
    white = free, rows flipped from our row-0-lowest order. The world spans the map's extent
    from its origin, so ir-sim's cells coincide with ours.
    """
    image = folder / "obstacles.png"
    Image.fromarray(np.where(blocked[::-1], 0, 255).astype(np.uint8)).save(image)
    xmin, ymin, xmax, ymax = grid.bounds
    laser = spec.laser
    config = {
        "world": {
            "width": xmax - xmin,
            "height": ymax - ymin,
            "offset": [xmin, ymin],
            "step_time": 1.0 / 10.0,
            "collision_mode": "stop",
            "control_mode": "auto",
            "obstacle_map": str(image),
        },
        "robot": [
            {
                "kinematics": {"name": "diff"},
                "shape": {"name": "rectangle", "length": spec.length, "width": spec.width},
                "state": [float(v) for v in start],
                "vel_max": [spec.v_max, spec.omega_max],
                "vel_min": [-spec.v_max, -spec.omega_max],
                "acce": [spec.accel_max, spec.alpha_max],
                "sensors": [
                    {
                        "name": "lidar2d",
                        "range_min": 0.0,
                        "range_max": laser.max_range,
                        "angle_range": laser.fov,
                        "number": laser.n_beams,
                        "offset": [laser.origin[0], laser.origin[1], 0.0],
                    }
                ],
            }
        ],
    }
    path = folder / "world.yaml"
    path.write_text(json.dumps(config))  # JSON is YAML; no float formatting surprises
    return path


def bench_irsim(
    irsim,
    grid: OccupancyGrid,
    blocked: np.ndarray,
    spec: RobotSpec,
    start: np.ndarray,
    commands: list[Command],
) -> dict[str, object]:
    """Setup time, first scan and steps per second of ir-sim on ``blocked``, headless."""
    with (
        tempfile.TemporaryDirectory(prefix="bench_irsim_") as tmp,
        contextlib.redirect_stdout(io.StringIO()),
    ):
        world_yaml = irsim_world_yaml(grid, blocked, spec, start, Path(tmp))
        t0 = time.perf_counter()
        env = irsim.make(str(world_yaml), headless=True, log_level="ERROR", log_file=None, seed=0)
        setup = time.perf_counter() - t0
    first_scan = np.array(env.get_lidar_scan()["ranges"], dtype=float)
    segments = sum(len(m.linestrings) for m in env._map_collection)
    with contextlib.redirect_stdout(io.StringIO()):
        for command in commands[:WARMUP_STEPS]:
            env.step([command.v, command.omega])
        env.reset()
        t0 = time.perf_counter()
        for command in commands:
            env.step([command.v, command.omega])
        elapsed = time.perf_counter() - t0
    robot = env.robot_list[0]
    result = {
        "steps_per_s": len(commands) / elapsed,
        "setup_s": setup,
        "first_scan": first_scan,
        "map_linestrings": segments,
        "collided": bool(robot.collision),
        "end_pose": robot.state[:3, 0].tolist(),
    }
    with contextlib.redirect_stdout(io.StringIO()):
        env.end(0)
    return result


# -- the run -------------------------------------------------------------------------------------
def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=2000, help="timed control steps of our robot")
    parser.add_argument(
        "--irsim-steps",
        type=int,
        default=100,
        help="timed steps of ir-sim: the first N of the same sequence (it is slow)",
    )
    parser.add_argument("--map", type=Path, default=DEFAULT_MAP, help="ROS map_server YAML")
    args = parser.parse_args(argv)
    if args.steps < 1 or args.irsim_steps < 1:
        parser.error("--steps and --irsim-steps must be at least 1")
    if not args.map.is_file():
        print(
            f"error: map {args.map} not found; pass --map PATH to a ROS map_server YAML "
            "(the default is the shared Willow Garage map)",
            file=sys.stderr,
        )
        return 2
    irsim = import_irsim()

    t0 = time.perf_counter()
    spec = PIONEER_3DX
    try:
        world = load_world(str(args.map))
        start, radius = open_circle(world.grid, spec)
        DiffDriveRobot(world).reset(start=start)  # builds the grid's caches, checks the start
    except RepertoireError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    setup_ours = time.perf_counter() - t0
    commands = command_sequence(max(args.steps, args.irsim_steps), radius)

    ours = bench_ours(world, start, commands[: args.steps])
    rays, raycast_us = bench_raycast(world.grid, spec, start)
    irsim_same = bench_irsim(
        irsim, world.grid, world.grid.blocked, spec, start, commands[: args.irsim_steps]
    )
    # ir-sim's best case: only the occupied cells become obstacles, unknown ones are free.
    irsim_light = bench_irsim(
        irsim, world.grid, world.grid.occupied, spec, start, commands[: args.irsim_steps]
    )
    scan, pose = exact_run(world, start, commands[: args.irsim_steps])
    scan_gap = np.abs(scan - irsim_same["first_scan"])  # same pose, same cells: should be ~0
    pose_gap = math.hypot(*(pose[:2] - np.asarray(irsim_same["end_pose"][:2])))

    import shapely

    report = {
        "control_steps_per_s": round(ours["steps_per_s"], 1),
        "irsim_steps_per_s": round(irsim_same["steps_per_s"], 2),
        "speedup_vs_irsim": round(ours["steps_per_s"] / irsim_same["steps_per_s"], 1),
        "irsim_occupied_only_steps_per_s": round(irsim_light["steps_per_s"], 2),
        "speedup_vs_irsim_occupied_only": round(
            ours["steps_per_s"] / irsim_light["steps_per_s"], 1
        ),
        "n_steps": args.steps,
        "irsim_n_steps": args.irsim_steps,
        "warmup_steps": WARMUP_STEPS,
        "map": str(args.map),
        "map_cells": list(world.grid.shape),
        "map_resolution": world.grid.resolution,
        "blocked_cells": int(world.grid.blocked.sum()),
        "irsim_map_linestrings": irsim_same["map_linestrings"],
        "laser_beams": spec.laser.n_beams,
        "laser_max_range": spec.laser.max_range,
        "raycast_rays": rays,
        "raycast_us_per_scan": round(raycast_us, 1),
        "start_pose": [round(v, 3) for v in start.tolist()],
        "circle_radius": round(radius, 3),
        "collisions": ours["collisions"],
        "irsim_collided": irsim_same["collided"],
        "first_scan_beams_within_1mm": int((scan_gap <= 1e-3).sum()),
        "first_scan_max_abs_diff_m": round(float(scan_gap.max()), 6),
        "end_position_gap_m": round(pose_gap, 3),
        "setup_s": round(setup_ours, 2),
        "irsim_setup_s": round(irsim_same["setup_s"], 2),
        "repertoire_version": repertoire.__version__,
        "irsim_version": irsim.__version__,
        "numpy_version": np.__version__,
        "shapely_version": shapely.__version__,
        "python_version": platform.python_version(),
    }
    print(json.dumps(report))
    return 0


if __name__ == "__main__":
    sys.exit(main())
