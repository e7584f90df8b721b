"""Record a run: step a robot under any command source and log every channel.

    >>> robot = DiffDriveRobot(load_world("two-corridors"))
    >>> run = Recorder(robot, navigation_repertoire()).record(make_teacher("keep-right"), seed=1)
    >>> run.demonstration.write("keep-right.parquet"); run.summary()

The loop, one row per control step::

    obs_i --> source(obs_i) --> cmd_i --> robot.step(cmd_i) --> obs_{i+1}
      |                           |
      +-- every primitive's ------+--> row i: pose_i, obs_i, votes_i, active_i, cmd_i
          (precondition, vote)

The command source is a teacher or a FusionPolicy: anything with ``reset(seed)`` and
``__call__(obs) -> Command``. Recording stops early when the robot reaches a goal target.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

from repertoire.behaviors.fusion import HEADING_GAIN, command_vector
from repertoire.behaviors.primitive import Primitive, make, names
from repertoire.demonstration.dataset import Demonstration, list_array, vote_columns
from repertoire.evaluation.trajectory import min_clearance, path_length
from repertoire.files import provenance
from repertoire.world.mobile import DiffDriveRobot
from repertoire.world.observation import Command, Observation


class CommandSource(Protocol):
    """Anything that drives a robot: a teacher, a fusion policy, a joystick."""

    def reset(self, seed: int | None = None) -> None:
        """Forget state from a previous run."""

    def __call__(self, obs: Observation) -> Command:
        """The command to issue from this observation."""


def navigation_repertoire(primitive_names: Sequence[str] | None = None) -> list[Primitive]:
    """The primitives to log with default parameters: all nine unless names are given."""
    return [make(name) for name in (primitive_names or names())]


@dataclass
class Run:
    """A finished run: its demonstration table and the figures a user checks first."""

    demonstration: Demonstration
    reached_goal: bool
    collisions: int
    steps: int
    path_length_m: float
    min_clearance_m: float
    final_pose: list[float]
    extra: dict[str, Any] = field(default_factory=dict)

    def summary(self) -> dict[str, Any]:
        """The run's figures as a JSON-ready dict."""
        return {
            "reached_goal": self.reached_goal,
            "collisions": self.collisions,
            "steps": self.steps,
            "path_length_m": round(self.path_length_m, 3),
            "min_clearance_m": round(self.min_clearance_m, 3),
            "final_pose": [round(v, 3) for v in self.final_pose],
            **self.extra,
        }


class Recorder:
    """Steps a robot under a command source and logs each step as a demonstration row."""

    def __init__(self, robot: DiffDriveRobot, repertoire: Sequence[Primitive],
                 goal_radius: float = 0.5, heading_gain: float = HEADING_GAIN) -> None:
        self.robot = robot
        self.repertoire = list(repertoire)
        self.goal_radius = goal_radius
        self.heading_gain = heading_gain

    def record(self, source: CommandSource, *, steps: int = 3000, seed: int | None = None,
               start: np.ndarray | None = None, meta: dict[str, Any] | None = None,
               on_step: Callable[[int], None] | None = None) -> Run:
        """Drive up to ``steps`` control steps (or until a goal is reached) and log them."""
        robot = self.robot
        obs = robot.reset(seed=seed, start=start)
        source.reset(seed)
        n_prims = len(self.repertoire)
        n_beams, n_sonar = len(obs.laser), len(obs.sonar)
        poses = np.zeros((steps, 3))
        times = np.zeros(steps)
        cmds = np.zeros((steps, 2))
        votes = np.zeros((steps, n_prims, 2))
        active = np.zeros((steps, n_prims), dtype=bool)
        laser = np.zeros((steps, n_beams), dtype=np.float32)
        sonar = np.zeros((steps, n_sonar), dtype=np.float32)
        collision = np.zeros(steps, dtype=bool)
        blobs: list[list[dict[str, Any]]] = []
        targets = [(t.x, t.y) for t in robot.world.targets]
        reached = False
        n = 0
        for i in range(steps):
            for k, primitive in enumerate(self.repertoire):
                active[i, k], votes[i, k] = primitive.evaluate(obs)
            command = source(obs)
            poses[i], times[i], cmds[i] = obs.pose, obs.t, command
            laser[i], sonar[i], collision[i] = obs.laser, obs.sonar, obs.collision
            blobs.append([{"color": b.color, "bearing": b.bearing, "range": b.range}
                          for b in obs.blobs])
            n = i + 1
            obs = robot.step(command)
            if on_step is not None:
                on_step(n)
            if any(robot.distance_to(x, y) <= self.goal_radius for x, y in targets):
                reached = True
                break

        columns: dict[str, Any] = {
            "t": times[:n], "pose.x": poses[:n, 0], "pose.y": poses[:n, 1],
            "pose.theta": poses[:n, 2], "cmd.v": cmds[:n, 0], "cmd.omega": cmds[:n, 1],
        }
        directions = np.array([command_vector(Command(*c), self.heading_gain)
                               for c in cmds[:n]]).reshape(n, 2)
        columns["cmd.x"], columns["cmd.y"] = directions[:, 0], directions[:, 1]
        for k, primitive in enumerate(self.repertoire):
            x, y, a = vote_columns(primitive.name)
            columns[x], columns[y], columns[a] = votes[:n, k, 0], votes[:n, k, 1], active[:n, k]
        columns["obs.laser"] = list_array(laser[:n])
        columns["obs.sonar"] = list_array(sonar[:n])
        columns["obs.blobs"] = blobs
        columns["collision"] = collision[:n]

        world = robot.world
        metadata = {
            "kind": "nav",
            "rate": robot.rate,
            "robot": robot.spec.name,
            "world": world.name,
            "world_source": world.source,
            "targets": [{"x": t.x, "y": t.y, "color": t.color} for t in world.targets],
            "teacher": getattr(source, "spec", type(source).__name__),
            "seed": seed,
            "sensor_noise": robot.sensor_noise,
            "heading_gain": self.heading_gain,
            "primitives": [{"name": p.name, "params": p.params()} for p in self.repertoire],
            "sensors": robot.spec.sensors(),
            "units": {"length": "m", "angle": "rad", "time": "s"},
            "final_pose": [float(v) for v in robot.pose],  # the pose after the last command
            **provenance(),
            **(meta or {}),
        }
        demo = Demonstration.from_columns(columns, metadata)
        final = np.vstack((poses[:n], robot.pose[None, :]))
        return Run(
            demonstration=demo, reached_goal=reached, collisions=robot.collisions, steps=n,
            path_length_m=path_length(final),
            min_clearance_m=min_clearance(world.grid, final, robot.spec),
            final_pose=[float(v) for v in robot.pose],
        )
