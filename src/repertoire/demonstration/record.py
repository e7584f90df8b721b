"""Navigation demonstrations: what the mobile robot logs at every step, and its run's figures.

    >>> robot = DiffDriveRobot(load_world("two-corridors"))
    >>> run = Recorder(robot, NavLog(navigation_repertoire())).record(
    ...     make_teacher("keep-right"), steps=600, seed=1, start=(2.0, 5.0, 0.0))
    >>> run.demonstration.write("keep-right.parquet"); run.summary()   # {"reached_goal": ...}

``NavLog`` is the step log the generic ``recorder.Recorder`` drives (``recorder.StepLog``)::

    obs_i --> source(obs_i) --> cmd_i --> robot.step(cmd_i) --> obs_{i+1}
      |                           |
      +-- every primitive's ------+--> row i: pose_i, obs_i, votes_i, active_i, cmd_i
          (precondition, vote)

The row's columns are ``columns.NAV`` bound to the repertoire's primitives. The command source
is a teacher or a FusionPolicy: anything with ``reset(seed)`` and ``__call__(obs) -> Command``.
Recording stops early when the robot reaches a goal target.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from repertoire.behaviors.controller import HEADING_GAIN, command_vector
from repertoire.behaviors.primitive import Primitive, make, names
from repertoire.demonstration.columns import NAV
from repertoire.demonstration.dataset import Demonstration
from repertoire.demonstration.recorder import Recorder, Recording
from repertoire.demonstration.schema import Schema
from repertoire.world.base import describe_source
from repertoire.world.mobile import DiffDriveRobot
from repertoire.world.observation import Command, Observation
from repertoire.world.trajectory import min_clearance, path_length

__all__ = ["NavLog", "Recorder", "Run", "navigation_repertoire", "repertoire_for"]


def navigation_repertoire(primitive_names: Sequence[str] | None = None) -> list[Primitive]:
    """The primitives to log with default parameters: all nine unless names are given."""
    return [make(name) for name in (primitive_names or names())]


def repertoire_for(source: Any) -> list[Primitive]:
    """What to log for ``source``: its own primitives (a policy's, with its parameters) first,
    then every other navigation primitive with default parameters."""
    own = list(getattr(source, "primitives", None) or [])
    known = {p.name for p in own}
    return own + [p for p in navigation_repertoire() if p.name not in known]


@dataclass
class Run(Recording):
    """A finished navigation run: its demonstration and the figures a user checks first."""

    reached_goal: bool
    collisions: int
    path_length_m: float
    min_clearance_m: float
    final_pose: list[float]

    def figures(self) -> dict[str, Any]:
        """Goal, collisions, length, clearance and final pose, rounded to millimetres."""
        return {
            "reached_goal": self.reached_goal,
            "collisions": self.collisions,
            "steps": self.steps,
            "path_length_m": round(self.path_length_m, 3),
            "min_clearance_m": round(self.min_clearance_m, 3),
            "final_pose": [round(v, 3) for v in self.final_pose],
        }


class NavLog:
    """The navigation step log: pose, command, every primitive's vote and precondition, sensors.

    ``goal_radius`` [m]: the run is over once the robot is this close to a goal target;
    ``heading_gain`` [1/s]: maps ``cmd.omega`` to the direction logged in ``cmd.x/y``.
    """

    def __init__(
        self,
        repertoire: Sequence[Primitive],
        goal_radius: float = 0.5,
        heading_gain: float = HEADING_GAIN,
    ) -> None:
        self.repertoire = list(repertoire)
        self.goal_radius = goal_radius
        self.heading_gain = heading_gain
        self._schema = NAV.bind(primitive=[p.name for p in self.repertoire])
        self._pose = self._schema.group("pose")
        self._cmd = self._schema.group("cmd")
        self._direction = self._schema.group("cmd.direction")
        self._primitives = [
            (p, self._schema.group("vote", p.name), self._schema.group("active", p.name).names[0])
            for p in self.repertoire
        ]

    @property
    def schema(self) -> Schema:
        """``NAV`` with the repertoire's vote and precondition columns."""
        return self._schema

    def begin(self, robot: DiffDriveRobot, source: Any, obs: Observation) -> None:
        """Nothing to note: the metadata is read from the robot at the end."""

    def row(self, obs: Observation, command: Command | tuple[float, float]) -> dict[str, Any]:
        """Row i: the observation at pose i, every primitive's evaluation, the command issued."""
        v, omega = (float(c) for c in command)
        row: dict[str, Any] = {
            "t": float(obs.t),
            **self._pose.values(obs.pose),
            **self._cmd.values((v, omega)),
            **self._direction.values(command_vector(Command(v, omega), self.heading_gain)),
        }
        for primitive, vote, active in self._primitives:
            holds, direction = primitive.evaluate(obs)
            row.update(vote.values(direction))
            row[active] = bool(holds)
        row["obs.laser"] = np.asarray(obs.laser, dtype=np.float32)
        row["obs.sonar"] = np.asarray(obs.sonar, dtype=np.float32)
        row["obs.blobs"] = [
            {"color": b.color, "bearing": b.bearing, "range": b.range} for b in obs.blobs
        ]
        row["collision"] = bool(obs.collision)
        return row

    def done(self, robot: DiffDriveRobot, source: Any, obs: Observation) -> bool:
        """Whether the robot is within ``goal_radius`` of a goal target."""
        return any(robot.distance_to(t.x, t.y) <= self.goal_radius for t in robot.world.targets)

    def metadata(self, robot: DiffDriveRobot, source: Any, demo: Demonstration) -> dict[str, Any]:
        """World, targets, teacher, sensors, primitives and the pose after the last command."""
        world = robot.world
        return {
            "kind": NAV.kind,
            "rate": robot.rate,
            "robot": robot.spec.name,
            "world": world.name,
            "world_source": world.source,
            "targets": [{"x": t.x, "y": t.y, "color": t.color} for t in world.targets],
            "teacher": describe_source(source),
            "sensor_noise": robot.sensor_noise,
            "heading_gain": self.heading_gain,
            "primitives": [{"name": p.name, "params": p.params()} for p in self.repertoire],
            "sensors": robot.spec.sensors(),
            "units": {"length": "m", "angle": "rad", "time": "s"},
            "final_pose": [float(v) for v in robot.pose],  # the pose after the last command
        }

    def result(
        self, demo: Demonstration, robot: DiffDriveRobot, source: Any, obs: Observation
    ) -> Run:
        """The run's figures: goal reached, collisions, path length and clearance."""
        final = np.vstack((demo.poses(), robot.pose[None, :]))
        return Run(
            demonstration=demo,
            steps=len(demo),
            reached_goal=self.done(robot, source, obs),
            collisions=robot.collisions,
            path_length_m=path_length(final),
            min_clearance_m=min_clearance(robot.world.grid, final, robot.spec),
            final_pose=[float(v) for v in robot.pose],
        )
