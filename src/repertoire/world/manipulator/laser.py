"""A planar laser range finder on the mobile base, by MuJoCo ray casting (``mj_multiRay``).

    >>> angles = laser_angles(181, math.pi)       # -pi/2 (right) .. +pi/2 (left), base frame
    >>> ranges = robot.laser()                    # (181,) metres; max_range where nothing is hit

The laser sits at ``LASER_MOUNT`` on the front of the base, its beams level, and sees every
geom (walls, tables, the door, bins, objects) except the robot's own: where the scene puts the
robot's geoms in their own group (the room task) the rays read only the world's group, and a
beam that still meets a robot geom is cast again from just beyond it.
"""

from __future__ import annotations

import math
from collections.abc import Collection

import mujoco
import numpy as np

from repertoire.errors import ParameterError

LASER_MOUNT = (0.34, 0.0, 0.30)  # base frame, just ahead of the base box [m]
MAX_BEAMS = 4096
_RECASTS = 4  # a beam passes at most this many robot geoms


def laser_angles(beams: int = 181, fov: float = math.pi) -> np.ndarray:
    """Beam directions [rad] in the base frame, evenly spread over ``fov``, right to left."""
    if not isinstance(beams, int | np.integer) or not 1 <= beams <= MAX_BEAMS:
        raise ParameterError(f"a laser has 1 to {MAX_BEAMS} beams, got {beams!r}; pass fewer")
    if not (isinstance(fov, int | float | np.floating) and 0 < fov <= 2 * math.pi):
        raise ParameterError(f"the laser's field of view is in (0, 2 pi] rad, got {fov!r}")
    if beams == 1:
        return np.zeros(1)
    return np.linspace(-fov / 2, fov / 2, int(beams))


def laser_scan(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    origin: np.ndarray,
    yaw: float,
    angles: np.ndarray,
    max_range: float,
    geomgroup: np.ndarray | None = None,
    skip: Collection[int] = (),
) -> np.ndarray:
    """Ranges [m] of level beams from ``origin`` (world) at ``yaw + angles``; nothing within
    ``max_range`` reads ``max_range``. Geoms of ``geomgroup``'s groups are seen (None: all),
    ids in ``skip`` (the robot) never."""
    if not (isinstance(max_range, int | float | np.floating) and 0 < max_range < math.inf):
        raise ParameterError(f"the laser's range is a positive number [m], got {max_range!r}")
    n = len(angles)
    heading = yaw + np.asarray(angles, dtype=float)
    vec = np.zeros((n, 3))
    vec[:, 0], vec[:, 1] = np.cos(heading), np.sin(heading)
    pnt = np.asarray(origin, dtype=float).copy()
    geomid = np.full(n, -1, dtype=np.int32)
    dist = np.full(n, -1.0)
    _multi_ray(model, data, pnt, vec, geomgroup, geomid, dist, float(max_range))
    ranges = np.where((geomid >= 0) & (dist >= 0), dist, max_range)
    skip = set(skip)
    for k in np.flatnonzero(np.isin(geomid, list(skip))) if skip else ():
        ranges[k] = _recast(model, data, pnt, vec[k], geomgroup, skip, float(dist[k]), max_range)
    return np.minimum(ranges, max_range)


def _recast(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    pnt: np.ndarray,
    vec: np.ndarray,
    geomgroup: np.ndarray | None,
    skip: set[int],
    start: float,
    max_range: float,
) -> float:
    """The range of one beam past the robot geoms it meets first."""
    gid = np.full(1, -1, dtype=np.int32)
    travelled = start
    for _ in range(_RECASTS):
        travelled += 1e-4
        hit = mujoco.mj_ray(model, data, pnt + travelled * vec, vec, geomgroup, 1, -1, gid)
        if hit < 0:
            return max_range
        travelled += hit
        if int(gid[0]) not in skip:
            return travelled
    return travelled


def _multi_ray(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    pnt: np.ndarray,
    vec: np.ndarray,
    geomgroup: np.ndarray | None,
    geomid: np.ndarray,
    dist: np.ndarray,
    cutoff: float,
) -> None:
    """``mj_multiRay`` over MuJoCo versions (4.x added a ``normal`` output before ``nray``)."""
    n = len(geomid)
    flat = vec.reshape(-1)
    try:
        mujoco.mj_multiRay(model, data, pnt, flat, geomgroup, 1, -1, geomid, dist, None, n, cutoff)
    except TypeError:  # MuJoCo 3.x: no normal argument
        mujoco.mj_multiRay(model, data, pnt, flat, geomgroup, 1, -1, geomid, dist, n, cutoff)
