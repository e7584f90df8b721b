"""Primitives of the mobile base: drive to a place (trained by driving there), am I there?

MOVE_TO is the paper's navigation primitive. Untrained, it stops and asks the person to drive
the robot to the place (with the keys, a gamepad, or a recorded teleoperation). From that
drive it learns the place (where the drive ended) and a *roadmap*: waypoints dropped along the
driven path every ``spacing`` metres, as the paper's robot drops roadmap nodes while it is
driven. Running, it follows the roadmap from the waypoint nearest to where it stands, steering
toward the next waypoint with the laser's ``avoid`` field added, and succeeds within
``tolerance`` of the place. A place wired into its ``place`` input overrides the trained one
(the robot then drives straight at it, avoiding obstacles; no training needed).

Localisation: MOVE_TO reads the robot's map pose (``obs.pose``), where the paper's robot used
its laser SLAM; the reactive primitives underneath still see only their sensors.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from repertoire.behaviors.controller import vector_to_command
from repertoire.behaviors.navigation import Avoid
from repertoire.demonstration.dataset import Demonstration
from repertoire.errors import DemonstrationError
from repertoire.programs.actions import (
    MOBILE,
    ActionPrimitive,
    Demonstrate,
    Status,
    Step,
    Tick,
    TrainingError,
)
from repertoire.programs.ports import PORT_TYPES, Place, Port
from repertoire.world.geometry import unit, wrap_angle
from repertoire.world.observation import Command

SPEED = 0.4  # [m/s] cruise speed
OMEGA_MAX = 1.5  # [rad/s]
AVOID_GAIN = 1.5  # weight of the avoid field against the unit pull to the next waypoint


def _place_of(pose: np.ndarray) -> Place:
    """A pose as a place, to the millimetre and milliradian (what a program file shows)."""
    return Place(
        round(float(pose[0]), 3), round(float(pose[1]), 3), round(wrap_angle(float(pose[2])), 3)
    )


def read_drive(path: Path) -> np.ndarray:
    """The driven poses (n, 3) of a mobile-robot demonstration; refuses other recordings."""
    try:
        demo = Demonstration.read(path)
    except DemonstrationError as exc:
        raise TrainingError(str(exc)) from None
    if not demo.has("pose.x"):
        raise TrainingError(
            f"{path} is not a drive of the mobile robot (no pose columns); record one with "
            "`repertoire record nav`"
        )
    poses = np.asarray(demo.poses(), dtype=float)
    if len(poses) < 2 or not np.isfinite(poses).all():
        raise TrainingError(f"{path} holds no usable drive (fewer than 2 finite poses)")
    return poses


def roadmap(poses: np.ndarray, spacing: float) -> np.ndarray:
    """Waypoints every ``spacing`` metres along a driven path, ending at its last pose."""
    points = [poses[0, :2]]
    for p in poses[1:, :2]:
        if np.hypot(*(p - points[-1])) >= spacing:
            points.append(p)
    if np.hypot(*(poses[-1, :2] - points[-1])) > 1e-6:
        points.append(poses[-1, :2])
    return np.asarray(points)


def _format_points(points: np.ndarray) -> str:
    return ";".join(f"{x:.3f},{y:.3f}" for x, y in points)


def _parse_points(text: str) -> np.ndarray:
    return np.array([[float(v) for v in p.split(",")] for p in text.split(";") if p])


class MoveTo(ActionPrimitive):
    """Drive the base to a place: one demonstrated by driving there, or one wired in."""

    name: ClassVar[str] = "MOVE_TO"
    robot: ClassVar[str | None] = MOBILE
    inputs: ClassVar[tuple[Port, ...]] = (
        Port("place", "Place", "where to go; unwired: the place it was taught", required=False),
    )
    outputs: ClassVar[tuple[Port, ...]] = (Port("reached", "Place", "where the robot stopped"),)
    demonstration: ClassVar[Demonstrate | None] = Demonstrate(
        "drive", "drive the robot to the place it should go, then stop recording", MOBILE
    )
    timeout: ClassVar[float] = 120.0
    spacing: ClassVar[float] = 0.75  # [m] between roadmap waypoints
    tolerance: ClassVar[float] = 0.35  # [m] from the place counts as there
    reach: ClassVar[float] = 0.6  # [m] a waypoint closer than this is passed

    def needs_training(self, inputs: dict[str, Any]) -> bool:  # type: ignore[override]
        return inputs.get("place") is None and self.training is None

    def train(self, demonstration: Path) -> dict[str, str]:
        poses = read_drive(demonstration)
        return {
            "place": PORT_TYPES["Place"].format(_place_of(poses[-1])),
            "roadmap": _format_points(roadmap(poses, self.spacing)),
        }

    def reset(self) -> None:
        self._route: np.ndarray | None = None
        self._next = 0

    def _plan(self, here: np.ndarray, place: Place, wired: bool) -> None:
        goal = np.array([place.x, place.y])
        if wired or self.training is None:
            self._route = goal[None, :]
        else:
            route = _parse_points(self.training.values["roadmap"])
            # start at the waypoint nearest to here, then go on along the taught route
            start = int(np.argmin(np.hypot(*(route - here).T)))
            self._route = np.vstack([route[start:], goal[None, :]])
        self._next = 0

    def run(self, tick: Tick) -> Step:
        obs = tick.obs
        wired = tick.inputs.get("place") is not None
        if wired:
            place = tick.inputs["place"]
        else:
            assert self.training is not None
            place = PORT_TYPES["Place"].parse(self.training.values["place"])
        here = np.asarray(obs.pose[:2], dtype=float)
        if self._route is None:
            self._plan(here, place, wired)
        assert self._route is not None
        if math.hypot(place.x - here[0], place.y - here[1]) <= self.tolerance:
            return Step(Status.SUCCESS, Command(0.0, 0.0), {"reached": _place_of(obs.pose)})
        while self._next < len(self._route) - 1 and (
            np.hypot(*(self._route[self._next] - here)) < self.reach
        ):
            self._next += 1
        target = self._route[self._next]
        theta = float(obs.pose[2])
        dx, dy = target - here
        pull = unit(
            np.array(
                [
                    math.cos(theta) * dx + math.sin(theta) * dy,
                    -math.sin(theta) * dx + math.cos(theta) * dy,
                ]
            )
        )
        vector = pull + AVOID_GAIN * Avoid(distance=0.7).vote(obs)
        left = math.hypot(place.x - here[0], place.y - here[1])
        speed = min(SPEED, 0.15 + 0.5 * left)
        return Step(Status.RUNNING, vector_to_command(vector, speed=speed, omega_max=OMEGA_MAX))


class AtPlace(ActionPrimitive):
    """Whether the base is within a radius of a place (a decision for a branch)."""

    name: ClassVar[str] = "AT_PLACE"
    robot: ClassVar[str | None] = MOBILE
    inputs: ClassVar[tuple[Port, ...]] = (
        Port("place", "Place", "the place to check"),
        Port("radius", "Number", "how near counts as there [m]", required=False, default="0.5"),
    )
    outputs: ClassVar[tuple[Port, ...]] = (Port("at", "Bool", "whether the robot is there"),)

    def run(self, tick: Tick) -> Step:
        place, radius = tick.inputs["place"], float(tick.inputs.get("radius", 0.5))
        x, y = float(tick.obs.pose[0]), float(tick.obs.pose[1])
        return Step(Status.SUCCESS, outputs={"at": math.hypot(place.x - x, place.y - y) <= radius})


#: the primitives this module adds to the registry
BUILTINS: tuple[type[ActionPrimitive], ...] = (MoveTo, AtPlace)
