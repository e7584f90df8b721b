"""Execute a behavior diagram: the recognised sequence, run by the robot itself, no operator.

    >>> diagram = BehaviorDiagram.from_xml("door.xml")      # with learned switching conditions
    >>> robot = MobileManipulator("door", seed=12)          # a door placed elsewhere
    >>> run = DiagramExecutor(diagram, robot).run()
    >>> run.summary()            # {"door_angle": 1.19, "completed": true, "segments": [...]}

Each segment of the diagram becomes a *skill*: the segment's constraint-based behavior
(``constraints.make_behavior`` with the set points the demonstration used) plus an autonomous
drive of what the operator drove in the demonstration::

    obs --skill.act--> behavior, free-axis twist, guide force, gripper
         fuse(behavior, twist, obs + guide) --> robot.step(...) --> obs'
         skill.done(obs') (the learned condition)  or  timeout --> next segment

- stand-still: nothing to drive; ends after the demonstrated duration.
- force-following / moving-back constrain every axis, so the drive enters where a hand's push
  did: a *guide force*, a virtual spring toward the goal added to the measured wrench before the
  admittance law (the same spring the scripted person pulls with). The goal is relative to the
  task: this door's handle grasp pose plus the learned grasp offset, the pane in front of the
  first wipe lane, or the learned retreat distance along the approach axis.
- turning applies the learned torque (sign from this door's handle axis) and yields on its free
  axes to the strain it feels; pulling pulls with the learned force and steers the free axes
  along this door's arc about its hinge at the door's own rate.
- plane-move presses with the guarded approach speed and is guided over the wipe region in
  lanes; it ends at the demonstrated wiped fraction.

A segment that has not met its condition after ``timeout_factor`` times its demonstrated
duration plus ``timeout_margin`` seconds is ended anyway (``ended_by: "timeout"``) and the run is
then not ``completed``. Conditions are documented in ``learning/switching.py``.

Framework: ``DiagramExecutor.run``; user hooks of a skill: ``begin``, ``act``, ``done``.
"""

from __future__ import annotations

import abc
import logging
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from repertoire.behaviors.constraints import ConstraintBehavior, fuse, make_behavior
from repertoire.errors import ParameterError, UnknownNameError
from repertoire.files import provenance

log = logging.getLogger(__name__)

GOAL_HANDLE, GOAL_PANE = 1.0, 2.0  # as in learning.switching (not imported: layers go one way)
#: The guide spring, as the demonstrators' dragging hand: stiffness [N/m], cap [N], lead [N].
GUIDE_STIFFNESS, GUIDE_CAP, GUIDE_LEAD = 400.0, 40.0, 2.5
YIELD_GAIN, YIELD_GAIN_ROT = 0.002, 0.05  # [m/s per N], [rad/s per N m] give on free axes
PRE_GRASP = 0.09  # [m] the pre-grasp point lies this far back along the handle's approach axis
PRE_CONTACT = 0.07  # [m] in front of the pane before pressing
LANE_OVERLAP = 0.3  # fraction of the sponge width that wipe lanes overlap
REGRASP_AFTER = 0.6  # [s] a close that caught nothing is opened again after this


@dataclass(frozen=True)
class _Felt:
    """What fusion reads: the tool orientation and the wrench felt (measured + guide)."""

    ee_rot: np.ndarray
    wrench: np.ndarray


@dataclass(frozen=True)
class Command:
    """One step of a skill: the behavior in control and its autonomous drive."""

    behavior: ConstraintBehavior
    twist: np.ndarray  # (6,) free-axis twist, world frame (what the operator drove)
    guide: np.ndarray  # (3,) virtual guide force on the tool, world frame [N]
    gripper: float | None  # 1 open, 0 closed, None unchanged


def _unit(v: np.ndarray) -> np.ndarray:
    n = float(np.linalg.norm(v))
    return v / n if n > 1e-12 else np.zeros_like(v)


def guide_force(pos: np.ndarray, target: np.ndarray, cap: float = GUIDE_CAP) -> np.ndarray:
    """A capped spring with a lead from ``pos`` toward ``target``: a hand dragging the tool."""
    error = np.asarray(target, dtype=float) - np.asarray(pos, dtype=float)
    distance = float(np.linalg.norm(error))
    if distance < 1e-4:
        return np.zeros(3)
    lead = GUIDE_LEAD * min(1.0, distance / 0.004)
    return _unit(error) * min(lead + GUIDE_STIFFNESS * distance, cap)


def yield_twist(obs: Any) -> np.ndarray:
    """Move along the strain felt in the wrist on free axes (world frame), so nothing winds up."""
    w = np.nan_to_num(obs.wrench_world())
    return np.concatenate((YIELD_GAIN * w[:3], YIELD_GAIN_ROT * w[3:]))


def wipe_lanes(region: tuple[np.ndarray, ...], ee_pos: np.ndarray,
               overlap: float = LANE_OVERLAP) -> dict[str, Any]:
    """Boustrophedon lane waypoints over the wipe region, and its normal toward the robot."""
    from repertoire.world.manipulator.scene import SPONGE_HALF

    centre, normal, half, tangents = (np.asarray(v, float) for v in region)
    normal = _unit(normal)
    if np.dot(normal, ee_pos - centre) < 0:
        normal = -normal
    u, v = _unit(tangents[0]), _unit(tangents[1])
    width = 2.0 * SPONGE_HALF
    spacing = max(0.02, width * (1.0 - overlap))
    margin = 0.35 * width
    hu, hv = max(float(half[0]) - margin, 0.0), max(float(half[1]) - margin, 0.0)
    n_lanes = max(2, int(np.ceil(2 * hv / spacing)) + 1)
    points = []
    for k, off in enumerate(np.linspace(hv, -hv, n_lanes)):
        for end in ((-hu, hu) if k % 2 == 0 else (hu, -hu)):
            points.append(centre + end * u + off * v)
    return {"lanes": points, "normal": normal, "centre": centre}


# -- skills -------------------------------------------------------------------------------------
class Skill(abc.ABC):
    """One diagram segment made executable: a behavior, an autonomous drive, an end condition."""

    def __init__(self, behavior: ConstraintBehavior, conditions: dict[str, float], robot: Any,
                 shared: dict[str, Any]) -> None:
        self.behavior = behavior
        self.conditions = conditions
        self.robot = robot
        self.shared = shared  # what one skill tells the next (the wipe plan, the pane normal)
        self.t0 = 0.0

    # -- user hooks ------------------------------------------------------------------------
    def begin(self, obs: Any) -> None:
        """Set up at the first step of the segment (read this scene's fixtures)."""
        self.t0 = float(obs.t)

    @abc.abstractmethod
    def act(self, obs: Any) -> Command:
        """The command at this step."""

    @abc.abstractmethod
    def done(self, obs: Any) -> bool:
        """Whether the learned switching condition holds."""

    # -- helpers ---------------------------------------------------------------------------
    def command(self, twist: np.ndarray | None = None, guide: np.ndarray | None = None,
                gripper: float | None = None, behavior: ConstraintBehavior | None = None
                ) -> Command:
        """A command of this skill's behavior; zero drive by default."""
        return Command(behavior or self.behavior, np.zeros(6) if twist is None else twist,
                       np.zeros(3) if guide is None else guide, gripper)


class StandStillSkill(Skill):
    """Hold still for the demonstrated duration."""

    def act(self, obs: Any) -> Command:
        """Nothing to drive."""
        return self.command()

    def done(self, obs: Any) -> bool:
        """The demonstrated time has passed."""
        return float(obs.t) - self.t0 >= self.conditions.get("duration", 1.0) - 1e-9


class ReachHandleSkill(Skill):
    """Force-following guided to this door's handle: pre-grasp, grasp point, close; grasped."""

    def begin(self, obs: Any) -> None:
        """The grasp target: this handle's grasp pose plus the learned offset."""
        super().begin(obs)
        pos, rot = self.robot.handle_grasp_pose()
        offset = np.array([self.conditions.get(f"grasp_offset.{a}", 0.0) for a in "xyz"])
        self.grasp = np.asarray(pos, float) + np.asarray(rot, float) @ offset
        self.pre = self.grasp - PRE_GRASP * np.asarray(rot, float)[:, 2]
        self.stage = "pre"
        self.closed_at: float | None = None

    def act(self, obs: Any) -> Command:
        """Guide to the pre-grasp point, then the grasp point; close the gripper there."""
        if obs.grasped:
            return self.command(gripper=0.0)
        t = float(obs.t)
        if self.closed_at is not None:
            if t - self.closed_at < REGRASP_AFTER:
                return self.command(gripper=0.0)
            self.closed_at = None  # caught nothing: open and try again
            return self.command(gripper=1.0)
        target = self.pre if self.stage == "pre" else self.grasp
        error = float(np.linalg.norm(target - obs.ee_pos))
        if self.stage == "pre" and error < 0.02:
            self.stage = "grasp"
        if self.stage == "grasp" and error < self.conditions.get("close_distance", 0.008) \
                and obs.gripper > 0.9:
            self.closed_at = t
            return self.command(gripper=0.0)
        return self.command(guide=guide_force(obs.ee_pos, target), gripper=1.0)

    def done(self, obs: Any) -> bool:
        """The handle is held."""
        return obs.grasped is not None


class ReachPaneSkill(Skill):
    """Force-following guided in front of the first wipe lane, then pressed onto the pane."""

    def begin(self, obs: Any) -> None:
        """Plan the wipe lanes of this window (shared with plane-move)."""
        super().begin(obs)
        self.shared.update(wipe_lanes(self.robot.window_region(), obs.ee_pos))
        self.stage = "pre"
        self.held = 0.0
        self.press = self.conditions.get("contact_force", 9.0) / 0.6

    def act(self, obs: Any) -> Command:
        """Guide to the pre-contact point, then push into the pane over the lane's start."""
        normal, start = self.shared["normal"], self.shared["lanes"][0]
        if self.stage == "pre":
            target = start + PRE_CONTACT * normal
            if float(np.linalg.norm(target - obs.ee_pos)) < 0.015:
                self.stage = "press"
            return self.command(guide=guide_force(obs.ee_pos, target))
        in_plane = start - obs.ee_pos
        in_plane -= np.dot(in_plane, normal) * normal
        return self.command(guide=-self.press * normal + 150.0 * in_plane)

    def done(self, obs: Any) -> bool:
        """The pane pushes back with the learned contact force for the stall time."""
        if self.stage != "press":
            return False
        contact = float(np.dot(obs.wrench_world()[:3], self.shared["normal"]))
        held = contact >= self.conditions.get("contact_force", 9.0)
        self.held = self.held + float(self.robot.dt) if held else 0.0
        return self.held >= self.conditions.get("stall_time", 0.3)


class GuidedSkill(Skill):
    """Force-following without a known goal: hold (the drive seen cannot be reproduced)."""

    def act(self, obs: Any) -> Command:
        """No guide."""
        return self.command()

    def done(self, obs: Any) -> bool:
        """The demonstrated duration has passed."""
        return float(obs.t) - self.t0 >= self.conditions.get("duration", 1.0)


class MoveBackSkill(Skill):
    """Guided straight back from the surface along the approach axis by the learned retreat."""

    def begin(self, obs: Any) -> None:
        """The retreat direction: the pane's normal, else back along the tool's z axis."""
        super().begin(obs)
        self.normal = self.shared.get("normal", -np.asarray(obs.ee_rot)[:, 2])
        self.start = np.asarray(obs.ee_pos, float).copy()
        self.retreat = self.conditions.get("retreat", 0.15)
        self.target = self.start + self.retreat * self.normal

    def act(self, obs: Any) -> Command:
        """Open the gripper and guide the tool back."""
        return self.command(guide=guide_force(obs.ee_pos, self.target), gripper=1.0)

    def done(self, obs: Any) -> bool:
        """Back by the learned distance (within 2 cm)."""
        return float(np.dot(obs.ee_pos - self.start, self.normal)) >= self.retreat - 0.02


class TurnHandleSkill(Skill):
    """Turn the grasped lever with the learned torque until it is down and the door unlatched."""

    def begin(self, obs: Any) -> None:
        """Choose the torque's sign from this handle's axis and the tool's approach axis."""
        super().begin(obs)
        _, axis = self.robot.handle_axis()
        sign = 1.0 if float(np.dot(axis, np.asarray(obs.ee_rot)[:, 2])) >= 0 else -1.0
        self.behavior = make_behavior("turning", **{
            **_params(self.conditions), "torque": sign * abs(self.conditions.get(
                "param.torque", 3.0))})

    def act(self, obs: Any) -> Command:
        """The torque set point turns; the free axes give way to the lever's strain."""
        return self.command(twist=yield_twist(obs), gripper=0.0)

    def done(self, obs: Any) -> bool:
        """The lever is down as far as learned (and the latch is free, when asked)."""
        down = float(obs.task.get("handle.angle", 0.0)) >= self.conditions.get(
            "handle_angle", 0.45)
        free = self.conditions.get("unlatched", 0.0) < 0.5 or \
            float(obs.task.get("door.latched", 0.0)) < 0.5
        return down and free


class PullDoorSkill(Skill):
    """Pull with the learned force; the free axes follow this door's arc at its own rate."""

    def begin(self, obs: Any) -> None:
        """This door's hinge."""
        super().begin(obs)
        pos, axis = self.robot.door_hinge()
        self.hinge, self.axis = np.asarray(pos, float), _unit(np.asarray(axis, float))
        self.last = float(obs.task.get("door.angle", 0.0))
        self.rate = 0.0

    def act(self, obs: Any) -> Command:
        """Yield, turn about the hinge with the door, level the tool once clear of the latch."""
        angle = float(obs.task.get("door.angle", 0.0))
        dt = float(self.robot.dt)
        self.rate = 0.8 * self.rate + 0.2 * (angle - self.last) / dt
        self.last = angle
        omega = max(self.rate, 0.0) * self.axis
        twist = yield_twist(obs) + np.concatenate((np.cross(omega, obs.ee_pos - self.hinge),
                                                   omega))
        z = np.asarray(obs.ee_rot)[:, 2]
        if angle > 0.08:  # clear of the latch: keep tool x level (omega_x,ee is held at 0)
            tilt = float(obs.ee_rot[2, 0])
            twist = twist - np.concatenate((np.zeros(3), 1.5 * tilt * z))
        else:  # near the frame: keep the lever down (no give about tool z)
            twist[3:] -= np.dot(twist[3:], z) * z
        return self.command(twist=twist, gripper=0.0)

    def done(self, obs: Any) -> bool:
        """The door is open as far as learned."""
        return abs(float(obs.task.get("door.angle", 0.0))) >= self.conditions.get(
            "door_angle", 1.2)


class WipeSkill(Skill):
    """Plane-move guided over the wipe lanes, the sponge squared to the pane; ends wiped."""

    def begin(self, obs: Any) -> None:
        """Take the lanes planned when reaching the pane (or plan them now)."""
        super().begin(obs)
        if "lanes" not in self.shared:
            self.shared.update(wipe_lanes(self.robot.window_region(), obs.ee_pos))
        self.k = 1
        self.squared = False

    def act(self, obs: Any) -> Command:
        """Square the sponge (free rotations), then guide it from lane point to lane point."""
        normal, lanes = self.shared["normal"], self.shared["lanes"]
        z = np.asarray(obs.ee_rot)[:, 2]
        align = np.concatenate((np.zeros(3), 1.5 * np.cross(z, -normal)))
        if self.k >= len(lanes):
            return self.command(twist=align)
        if not self.squared and float(np.linalg.norm(np.cross(z, -normal))) > 0.02:
            return self.command(twist=align)
        self.squared = True
        error = lanes[self.k] - obs.ee_pos
        error = error - np.dot(error, normal) * normal
        if float(np.linalg.norm(error)) < 0.02:
            self.k += 1
        return self.command(twist=align, guide=guide_force(obs.ee_pos, obs.ee_pos + error,
                                                           cap=25.0))

    def done(self, obs: Any) -> bool:
        """The learned wiped fraction is reached, or every lane has been wiped."""
        wiped = float(obs.task.get("window.wiped", 0.0))
        return wiped >= 0.98 * self.conditions.get("wiped", 0.9) or \
            self.k >= len(self.shared["lanes"])


def _params(conditions: dict[str, float]) -> dict[str, float]:
    """The ``param.*`` entries of a segment's conditions, as behavior parameters."""
    return {k[len("param."):]: v for k, v in conditions.items() if k.startswith("param.")}


def make_skill(label: str, conditions: dict[str, float], robot: Any,
               shared: dict[str, Any]) -> Skill:
    """The skill that executes a segment labelled ``label`` with these conditions."""
    params = _params(conditions)
    if label == "turning":
        params.pop("torque", None)  # its sign is chosen in begin()
    try:
        behavior = make_behavior(label, **params)
    except ParameterError:  # parameters of another version: the behavior's defaults
        log.warning("segment %s: ignoring unknown parameters %s", label, sorted(params))
        behavior = make_behavior(label)
    goal = conditions.get("goal", GOAL_HANDLE if label == "force-following" else 0.0)
    kinds: dict[str, type[Skill]] = {
        "stand-still": StandStillSkill, "turning": TurnHandleSkill, "pulling": PullDoorSkill,
        "plane-move": WipeSkill, "moving-back": MoveBackSkill,
        "force-following": (ReachHandleSkill if goal == GOAL_HANDLE else
                            ReachPaneSkill if goal == GOAL_PANE else GuidedSkill),
    }
    if label not in kinds:
        raise UnknownNameError(f"the diagram has a segment {label!r} that no skill executes; "
                               f"executable behaviors: {', '.join(kinds)}")
    return kinds[label](behavior, conditions, robot, shared)


# -- the executor -------------------------------------------------------------------------------
@dataclass
class ExecutionRun:
    """A finished execution: the logged run (a Demonstration) and the figures a user checks."""

    demonstration: Any
    segments: list[dict[str, Any]]
    door_angle: float
    handle_angle: float
    wiped: float
    steps: int
    seconds: float
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def completed(self) -> bool:
        """Every segment ended by its learned condition, none by its timeout."""
        return all(s["ended_by"] == "condition" for s in self.segments)

    def summary(self) -> dict[str, Any]:
        """The run's figures as a JSON-ready dict."""
        return {"completed": self.completed, "door_angle": round(self.door_angle, 4),
                "handle_angle": round(self.handle_angle, 4), "window_wiped": round(self.wiped, 4),
                "steps": self.steps, "seconds": round(self.seconds, 3),
                "sequence": [s["label"] for s in self.segments],
                "segments": self.segments, **self.extra}


class DiagramExecutor:
    """Runs a diagram's segments in order on a robot with constraint-based behaviors."""

    def __init__(self, diagram: Any, robot: Any, timeout_factor: float = 3.0,
                 timeout_margin: float = 5.0) -> None:
        if not (timeout_factor > 0 and math.isfinite(timeout_factor)
                and timeout_margin >= 0 and math.isfinite(timeout_margin)):
            raise ParameterError(f"timeout factor must be > 0 and margin >= 0, got "
                                 f"{timeout_factor} and {timeout_margin}")
        if not list(diagram.segments):
            raise ParameterError("the diagram has no segments; recognise a demonstration first")
        self.diagram = diagram
        self.robot = robot
        self.timeout_factor = float(timeout_factor)
        self.timeout_margin = float(timeout_margin)

    def timeout(self, conditions: dict[str, float]) -> float:
        """The most a segment may run [s]: a multiple of its demonstrated duration plus a margin."""
        return self.timeout_factor * conditions.get("duration", 5.0) + self.timeout_margin

    def run(self, on_step: Callable[[int, int], None] | None = None) -> ExecutionRun:
        """Reset the robot, execute every segment, and log each control step as a row."""
        from repertoire.demonstration.record_manip import ManipRecorder

        robot = self.robot
        obs = robot.reset()
        dt = float(robot.dt)
        plan = [(str(s.label), dict(s.conditions or {})) for s in self.diagram.segments]
        limit = sum(math.ceil(self.timeout(c) / dt) for _, c in plan) + 1
        floats = np.zeros((limit, 41))
        grasped: list[str | None] = []
        labels: list[str] = []
        shared: dict[str, Any] = {}
        report: list[dict[str, Any]] = []
        used: dict[str, ConstraintBehavior] = {}
        n = 0
        for label, conditions in plan:
            skill = make_skill(label, conditions, robot, shared)
            skill.begin(obs)
            start, ended_by = float(obs.t), "timeout"
            for _ in range(math.ceil(self.timeout(conditions) / dt)):
                if skill.done(obs):
                    ended_by = "condition"
                    break
                cmd = skill.act(obs)
                used.setdefault(label, cmd.behavior)
                felt = _Felt(obs.ee_rot, obs.wrench + np.concatenate(
                    (np.asarray(obs.ee_rot).T @ cmd.guide, np.zeros(3))))
                twist = fuse(cmd.behavior, cmd.twist, felt)
                ManipRecorder._log_row(floats[n], obs, cmd.twist)
                grasped.append(obs.grasped)
                labels.append(label)
                n += 1
                obs = robot.step(twist, gripper=cmd.gripper)
                if on_step is not None:
                    on_step(n, limit)
            else:
                ended_by = "condition" if skill.done(obs) else "timeout"
            report.append({"label": label, "start": round(start, 3),
                           "end": round(float(obs.t), 3), "ended_by": ended_by})
            if ended_by == "timeout":
                log.warning("segment %s timed out after %.1f s", label, float(obs.t) - start)
        return self._finish(floats[:n], grasped, labels, report, used, obs)

    def _finish(self, floats: np.ndarray, grasped: list[str | None], labels: list[str],
                report: list[dict[str, Any]], used: dict[str, ConstraintBehavior],
                final: Any) -> ExecutionRun:
        """Build the run's table (the manipulator demonstration format) and its figures."""
        from repertoire.demonstration.dataset import Demonstration
        from repertoire.demonstration.record_manip import (
            MANIP_COLUMNS,
            SENSORS,
            control_rate,
            label_sequence,
            manip_columns,
            physics_rate,
        )

        columns = manip_columns(floats, grasped, labels)
        robot = self.robot
        meta = {
            "kind": "manip", "rate": control_rate(robot), "physics_rate": physics_rate(robot),
            "robot": getattr(robot, "name", "mobile-manipulator"), "task": robot.task,
            "seed": robot.seed,
            "demonstrator": {"name": "diagram-executor", "seed": robot.seed,
                             "sequence": [s["label"] for s in report],
                             "diagram": dict(getattr(self.diagram, "meta", None) or {})},
            "labels": label_sequence(labels),
            "behaviors": {k: {**b.describe(), "params": b.params()} for k, b in used.items()},
            "execution": report, "sensors": SENSORS,
            "columns": {n: {"unit": u, "meaning": m} for n, (_, u, m) in MANIP_COLUMNS.items()},
            "units": {"length": "m", "angle": "rad", "time": "s", "force": "N",
                      "torque": "N m"},
            **provenance(),
        }
        demo = Demonstration.from_columns(columns, meta)
        task = final.task
        return ExecutionRun(
            demonstration=demo, segments=report,
            door_angle=float(task.get("door.angle", math.nan)),
            handle_angle=float(np.nanmax(floats[:, 37])) if len(floats) else 0.0,
            wiped=float(task.get("window.wiped", math.nan)), steps=len(labels),
            seconds=len(labels) * float(robot.dt))
