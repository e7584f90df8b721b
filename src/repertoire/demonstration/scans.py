"""A real laser's scans as our observations: cleaned ranges, robot-frame beam geometry, and
the navigation primitives' votes computed from them.

    >>> laser = clean_scans("bag", scan_messages, mount, {"source": "/tf_static"})
    >>> votes, inactive = scan_votes(repertoire, laser, rows, t, poses, sensors={"laser"})

A real laser reports what our simulated one never does: beams with no return (``inf``, or 0 on
the Neato), returns nearer than ``range_min`` or farther than ``range_max`` (REP 117 calls all of
these invalid). ``clean_scans`` sets every invalid range to ``range_max``, which the primitives
read as "nothing hit", and turns the beam angles ``angle_min + i * angle_increment`` into the
robot frame with the laser's mounting pose (a laser mounted backwards, as the Neato's is, has
its beam -pi pointing forward). ``scan_votes`` then builds one ``Observation`` per scan (rows
between two scans see the same one, so it is evaluated once) and evaluates every primitive on
it, as a recording's ``NavLog`` does; a primitive that needs a sensor the recording lacks
(``attract`` the blob camera, ``sonar-avoid`` the sonar ring) is logged inactive.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from repertoire.behaviors.primitive import Primitive
from repertoire.errors import DemonstrationError
from repertoire.world.geometry import wrap_angle
from repertoire.world.observation import Observation

__all__ = ["PRIMITIVE_SENSORS", "Laser", "clean_scans", "scan_votes"]

#: the sensor each navigation primitive reads (any other reads the laser)
PRIMITIVE_SENSORS = {"attract": "camera", "sonar-avoid": "sonar"}


@dataclass(frozen=True)
class Laser:
    """A laser's geometry in the robot frame and its cleaned scans."""

    ranges: np.ndarray  # (n_scans, beams) [m], invalid beams at max_range
    angles: np.ndarray  # (beams,) [rad] in the robot frame
    origin: np.ndarray  # (2,) [m] in the robot frame
    min_range: float
    max_range: float
    frame: str
    mount: dict[str, Any]  # how the mounting pose was found
    invalid: float  # share of beams that were invalid


def clean_scans(
    where: str, scans: Sequence[Any], mount: np.ndarray | None, how: dict[str, Any]
) -> Laser:
    """Clean ``sensor_msgs/LaserScan``-like messages (invalid ranges -> range_max) and turn
    their beam angles into the robot frame with ``mount`` (4x4, robot <- laser; None: at the
    centre, facing forward); ``how`` says where the mount came from, ``where`` names the
    recording in messages."""
    first = scans[0]
    beams = len(first.ranges)
    for k, scan in enumerate(scans):
        if (
            len(scan.ranges) != beams
            or not math.isclose(scan.angle_min, first.angle_min, abs_tol=1e-6)
            or not math.isclose(scan.angle_increment, first.angle_increment, abs_tol=1e-9)
        ):
            raise DemonstrationError(
                f"{where}: scan {k} has {len(scan.ranges)} beams from {scan.angle_min:.4f} rad, "
                f"the first {beams} from {first.angle_min:.4f} rad; a demonstration needs one "
                "laser geometry, so split the bag where it changes"
            )
    ranges = np.asarray([s.ranges for s in scans], dtype=np.float64).reshape(len(scans), beams)
    lo, hi = float(first.range_min), float(first.range_max)
    if not (math.isfinite(hi) and hi > 0):
        raise DemonstrationError(
            f"{where}: the scans' range_max is {hi}, not a positive distance; fix the driver"
        )
    with np.errstate(invalid="ignore"):
        bad = ~np.isfinite(ranges) | (ranges <= 0.0) | (ranges < lo) | (ranges > hi)
    ranges = np.where(bad, hi, ranges)
    local = first.angle_min + np.arange(beams) * first.angle_increment
    rotation = mount[:3, :3] if mount is not None else np.eye(3)
    directions = rotation @ np.vstack((np.cos(local), np.sin(local), np.zeros(beams)))
    angles = wrap_angle(np.arctan2(directions[1], directions[0]))
    origin = mount[:2, 3].copy() if mount is not None else np.zeros(2)
    return Laser(
        ranges=ranges,
        angles=angles,
        origin=origin,
        min_range=lo,
        max_range=hi,
        frame=first.header.frame_id,
        mount=how,
        invalid=float(bad.mean()),
    )


# -- votes ---------------------------------------------------------------------------------------
def _evaluate(primitive: Primitive, obs: Observation) -> tuple[bool, np.ndarray]:
    """``primitive.evaluate(obs)``, computed once where it can be: a built-in navigation
    primitive votes zero whenever its precondition fails (behaviors.navigation's contract), so
    a non-zero vote means the precondition holds and it is not computed again (the wander
    family's free paths are most of an import's time)."""
    if type(primitive).__module__ != "repertoire.behaviors.navigation":
        return primitive.evaluate(obs)
    vote = np.asarray(primitive.vote(obs), dtype=float)
    if vote.any():
        return True, vote
    return bool(primitive.precondition(obs)), vote


def scan_votes(
    repertoire: Sequence[Primitive],
    laser: Laser,
    rows: np.ndarray,
    t: np.ndarray,
    poses: np.ndarray,
    sensors: set[str],
) -> tuple[dict[str, np.ndarray], list[dict[str, str]]]:
    """Every primitive's vote and precondition per row: row i sees scan ``rows[i]`` of
    ``laser`` at time ``t[i]`` and pose ``poses[i]``, as an ``Observation`` evaluated as
    ``NavLog`` does; a primitive needing a sensor not in ``sensors`` is inactive with zero
    votes, and listed (``[{"name", "needs"}]``)."""
    n = len(t)
    out: dict[str, np.ndarray] = {}
    inactive = []
    usable = []
    for p in repertoire:
        need = getattr(p, "sensors", None) or (PRIMITIVE_SENSORS.get(p.name, "laser"),)
        missing = [s for s in need if s not in sensors]
        if missing:
            inactive.append({"name": p.name, "needs": ", ".join(missing)})
        else:
            usable.append(p)
        out[f"vote.{p.name}.x"] = np.zeros(n)
        out[f"vote.{p.name}.y"] = np.zeros(n)
        out[f"active.{p.name}"] = np.zeros(n, dtype=bool)
    empty = np.zeros(0)
    cache: dict[int, list[tuple[bool, np.ndarray]]] = {}
    for i in range(n):
        scan = int(rows[i])
        if scan not in cache:  # rows between two scans see the same scan: evaluate it once
            obs = Observation(
                t=float(t[i]),
                laser=laser.ranges[scan],
                laser_angles=laser.angles,
                laser_origin=laser.origin,
                laser_max_range=laser.max_range,
                sonar=empty,
                sonar_angles=empty,
                sonar_origins=np.zeros((0, 2)),
                sonar_max_range=0.0,
                pose=poses[i],
            )
            cache = {scan: [_evaluate(p, obs) for p in usable]}
        for p, (holds, vote) in zip(usable, cache[scan], strict=True):
            out[f"vote.{p.name}.x"][i], out[f"vote.{p.name}.y"][i] = vote
            out[f"active.{p.name}"][i] = holds
    return out, inactive
