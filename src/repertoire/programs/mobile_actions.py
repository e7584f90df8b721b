"""Primitives of the mobile base: drive to a place (trained by driving there), am I there?

MOVE_TO is the paper's navigation primitive. Untrained, it stops and asks the person to drive
the robot to the place (with the keys, a gamepad, or a recorded teleoperation). From that
drive it learns the place (where the drive ended) and a *roadmap*: nodes dropped along the
driven path every ``spacing`` metres, as the paper's robot drops roadmap nodes while it is
driven, connected to the node before them and to every other node within ``link`` metres (so
a drive that crossed itself gives shortcuts). Running, it takes the shortest roadmap path
(Dijkstra, ``scipy.sparse.csgraph``) from the node nearest to where it stands to the place,
steering toward the next node with the laser's avoid field added, and succeeds within
``tolerance`` of the place. A place wired into its ``place`` input overrides the trained one
(the robot then drives straight at it, avoiding obstacles; no training needed).

Both robots have it: the mobile robot's drive is a ``record nav`` recording (``pose.*``), the
mobile manipulator's a manipulator recording whose base moved (``base.*``); the manipulator's
base is driven like a differential drive (forward speed and turn rate, no sideways motion, as
on the paper's PowerBot) and at the place it turns to the taught heading, since what its
cameras see there depends on it.

Localisation: MOVE_TO reads the robot's map pose (``obs.pose``, or ``obs.base`` on the
manipulator), where the paper's robot used its laser SLAM; the reactive avoidance underneath
sees only the laser.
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
    MANIPULATOR,
    MOBILE,
    ActionPrimitive,
    Demonstrate,
    Status,
    Step,
    Tick,
    TrainingError,
)
from repertoire.programs.ports import PORT_TYPES, Place, Port
from repertoire.programs.robots import robot_kind
from repertoire.world.geometry import unit, wrap_angle
from repertoire.world.observation import Command

SPEED = 0.4  # [m/s] cruise speed
_BASE_COLUMNS = ("base.x", "base.y", "base.yaw")
BASE_SPEED = 0.3  # [m/s] the manipulator's base cruise speed
BASE_TURN = 0.6  # [rad/s] its turn rate at most
DOCK = 0.25  # [m] from the place the manipulator's base docks (moves sideways too)
DOCK_GAIN = 2.0  # [1/s] docking speed per metre (and turn rate per radian) still to go
DOCK_SPEED = 0.15  # [m/s] docking speed at most
HEADING_TOLERANCE = 0.01  # [rad] the manipulator faces the taught heading this closely (its
# arm works 0.7 m ahead: 0.01 rad is 7 mm there)
OMEGA_MAX = 1.5  # [rad/s]
AVOID_GAIN = 1.5  # weight of the avoid field against the unit pull to the next waypoint


def _place_of(pose: np.ndarray) -> Place:
    """A pose as a place, to the millimetre and milliradian (what a program file shows)."""
    return Place(
        round(float(pose[0]), 3), round(float(pose[1]), 3), round(wrap_angle(float(pose[2])), 3)
    )


def read_drive(path: Path) -> np.ndarray:
    """The driven poses (n, 3) of a drive: a mobile-robot recording (``pose.*``) or a
    manipulator recording whose base moved (``base.*``); refuses other recordings."""
    try:
        demo = Demonstration.read(path)
    except DemonstrationError as exc:
        raise TrainingError(str(exc)) from None
    if demo.has("pose.x"):
        poses = np.asarray(demo.poses(), dtype=float)
    elif all(demo.has(c) for c in _BASE_COLUMNS):
        poses = np.column_stack([demo.column(c) for c in _BASE_COLUMNS]).astype(float)
    else:
        raise TrainingError(
            f"{path} is not a drive (no pose.* or base.* columns); record one with "
            "`repertoire record nav`, or drive the manipulator's base"
        )
    if len(poses) < 2 or not np.isfinite(poses).all():
        raise TrainingError(f"{path} holds no usable drive (fewer than 2 finite poses)")
    if float(np.hypot(*(poses[-1, :2] - poses[0, :2]))) < 1e-3 and _path_length(poses) < 1e-3:
        raise TrainingError(f"{path} never moves the base; drive the robot to the place")
    return poses


def _path_length(poses: np.ndarray) -> float:
    return float(np.hypot(*np.diff(poses[:, :2], axis=0).T).sum())


def roadmap(poses: np.ndarray, spacing: float) -> np.ndarray:
    """Roadmap nodes every ``spacing`` metres along a driven path, ending at its last pose."""
    points = [poses[0, :2]]
    for p in poses[1:, :2]:
        if np.hypot(*(p - points[-1])) >= spacing:
            points.append(p)
    if np.hypot(*(poses[-1, :2] - points[-1])) > 1e-6:
        points.append(poses[-1, :2])
    return np.asarray(points)


def roadmap_route(nodes: np.ndarray, start: np.ndarray, link: float) -> np.ndarray:
    """The shortest roadmap path from the node nearest ``start`` to the last node (the place).

    Edges join each node to the one dropped before it (the driven path) and to any node within
    ``link`` metres; their length is the straight distance.
    """
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import dijkstra

    gaps = np.hypot(*(nodes[:, None, :] - nodes[None, :, :]).transpose(2, 0, 1))
    n = len(nodes)
    near = gaps <= link
    chain = np.zeros_like(near)
    chain[np.arange(n - 1), np.arange(1, n)] = True
    linked = (near | chain | chain.T) & ~np.eye(n, dtype=bool)
    graph = csr_matrix(np.where(linked, np.maximum(gaps, 1e-9), 0.0))
    first = int(np.argmin(np.hypot(*(nodes - start).T)))
    _, previous = dijkstra(graph, directed=False, indices=first, return_predecessors=True)
    route = [n - 1]
    while route[-1] != first and previous[route[-1]] >= 0:
        route.append(int(previous[route[-1]]))
    return nodes[route[::-1]]


def _format_points(points: np.ndarray) -> str:
    return ";".join(f"{x:.3f},{y:.3f}" for x, y in points)


def _parse_points(text: str) -> np.ndarray:
    return np.array([[float(v) for v in p.split(",")] for p in text.split(";") if p])


class MoveTo(ActionPrimitive):
    """Drive the base to a place: one demonstrated by driving there, or one wired in."""

    name: ClassVar[str] = "MOVE_TO"
    robot: ClassVar[str | None] = None  # the mobile robot and the manipulator's base
    inputs: ClassVar[tuple[Port, ...]] = (
        Port("place", "Place", "where to go; unwired: the place it was taught", required=False),
    )
    outputs: ClassVar[tuple[Port, ...]] = (Port("reached", "Place", "where the robot stopped"),)
    demonstration: ClassVar[Demonstrate | None] = Demonstrate(
        "drive", "drive the robot to the place it should go, then stop recording", None
    )
    timeout: ClassVar[float] = 120.0
    spacing: ClassVar[float] = 0.75  # [m] between roadmap waypoints
    tolerance: ClassVar[float] = 0.35  # [m] from the place counts as there
    reach: ClassVar[float] = 0.6  # [m] a waypoint closer than this is passed
    link: ClassVar[float] = 1.2  # [m] roadmap nodes this close are joined
    base_tolerance: ClassVar[float] = 0.02  # [m] the manipulator stops this close (it works there)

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
            nodes = _parse_points(self.training.values["roadmap"])
            self._route = np.vstack([roadmap_route(nodes, here, self.link), goal[None, :]])
        self._next = 0

    def _place(self, tick: Tick) -> tuple[Place, bool]:
        if tick.inputs.get("place") is not None:
            return tick.inputs["place"], True
        assert self.training is not None
        return PORT_TYPES["Place"].parse(self.training.values["place"]), False

    def _target(self, here: np.ndarray) -> np.ndarray:
        assert self._route is not None
        while self._next < len(self._route) - 1 and (
            np.hypot(*(self._route[self._next] - here)) < self.reach
        ):
            self._next += 1
        return self._route[self._next]

    def run(self, tick: Tick) -> Step:
        if robot_kind(tick.robot) == MANIPULATOR:
            return self._run_base(tick)
        obs = tick.obs
        place, wired = self._place(tick)
        here = np.asarray(obs.pose[:2], dtype=float)
        if self._route is None:
            self._plan(here, place, wired)
        if math.hypot(place.x - here[0], place.y - here[1]) <= self.tolerance:
            return Step(Status.SUCCESS, Command(0.0, 0.0), {"reached": _place_of(obs.pose)})
        pull = _pull(self._target(here) - here, float(obs.pose[2]))
        vector = pull + AVOID_GAIN * Avoid(distance=0.7).vote(obs)
        left = math.hypot(place.x - here[0], place.y - here[1])
        speed = min(SPEED, 0.15 + 0.5 * left)
        return Step(Status.RUNNING, vector_to_command(vector, speed=speed, omega_max=OMEGA_MAX))

    def _run_base(self, tick: Tick) -> Step:
        """The manipulator: drive its base along the route like a differential drive, then
        dock: within ``DOCK`` of the place, move straight onto it and turn to the taught
        heading together (its base can move sideways, as the arm's work needs the place to
        within ``base_tolerance`` and ``HEADING_TOLERANCE``)."""
        from repertoire.world.manipulator.observation import ManipAction

        pose = np.asarray(tick.obs.base, dtype=float)
        place, wired = self._place(tick)
        here = pose[:2]
        if self._route is None:
            self._plan(here, place, wired)
        delta = np.array([place.x, place.y]) - here
        left = float(np.hypot(*delta))
        turn = wrap_angle(place.theta - float(pose[2])) if not wired else 0.0
        if left <= self.base_tolerance and abs(turn) <= HEADING_TOLERANCE:
            stop = ManipAction(twist=np.zeros(6), base=np.zeros(3))
            return Step(Status.SUCCESS, stop, {"reached": _place_of(pose)})
        if left <= DOCK:
            c, s = math.cos(pose[2]), math.sin(pose[2])
            local = np.array([c * delta[0] + s * delta[1], -s * delta[0] + c * delta[1]])
            velocity = _clip(DOCK_GAIN * local, DOCK_SPEED)
            omega = float(np.clip(DOCK_GAIN * turn, -BASE_TURN, BASE_TURN))
            base = np.array([velocity[0], velocity[1], omega])
            return Step(Status.RUNNING, ManipAction(twist=np.zeros(6), base=base))
        pull = _pull(self._target(here) - here, float(pose[2]))
        vector = pull + AVOID_GAIN * _laser_avoid(tick.robot, distance=0.6)
        speed = min(BASE_SPEED, 0.05 + 0.6 * left)
        command = vector_to_command(vector, speed=speed, omega_max=BASE_TURN)
        base = np.array([command.v, 0.0, command.omega])
        return Step(Status.RUNNING, ManipAction(twist=np.zeros(6), base=base))


def _clip(vector: np.ndarray, limit: float) -> np.ndarray:
    norm = float(np.linalg.norm(vector))
    return vector if norm <= limit else vector * (limit / norm)


def _pull(delta: np.ndarray, theta: float) -> np.ndarray:
    """The unit direction to a target ``delta`` away (world), in the robot frame at ``theta``."""
    c, s = math.cos(theta), math.sin(theta)
    return unit(np.array([c * delta[0] + s * delta[1], -s * delta[0] + c * delta[1]]))


def _laser_avoid(robot: Any, distance: float) -> np.ndarray:
    """The avoid field (as ``behaviors.navigation.Avoid``) from the manipulator base's laser."""
    from repertoire.world.manipulator.laser import laser_angles

    ranges = np.asarray(robot.laser(), dtype=float)
    angles = laser_angles(len(ranges))
    near = ranges < distance
    if not near.any():
        return np.zeros(2)
    d = ranges[near]
    points = np.column_stack([np.cos(angles[near]), np.sin(angles[near])])
    push = -(points * (1.0 / d - 1.0 / distance)[:, None]).sum(axis=0)
    return unit(push) * min(1.0, (distance - float(d.min())) / (distance / 2))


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
