"""Execute a behavior diagram: the recognised sequence, run by the robot itself, no operator.

    >>> diagram = BehaviorDiagram.from_xml("door.xml")      # with learned switching conditions
    >>> check_scene(diagram, "door")                         # the door scene has what it needs
    >>> run = DiagramExecutor(diagram, MobileManipulator("door")).run(seed=12)  # a new door
    >>> run.summary()            # {"door_angle": 1.19, "completed": true, "segments": [...]}

Each segment of the diagram becomes a *skill*: the segment's constraint-based behavior
(``constraints.make_behavior`` with the set points the demonstration used) plus an autonomous
drive of what the operator drove in the demonstration::

    obs --skill.act--> SkillStep: behavior, free-axis twist, guide force, gripper
         fuse(behavior, twist, obs + guide) --> robot.step(ManipAction) --> obs'
         skill.done(obs') (the learned condition)  or  timeout --> next segment

A skill reads the room from the observation (``obs.fixtures``: this door's handle and hinge,
this window's pane) and its time step from ``obs.dt``, as a teacher does; the drives are
``behaviors.guidance``, the same hand spring, yielding, wipe lanes and door arc the scripted
teachers use.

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
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from repertoire.behaviors.constraints import ConstraintBehavior, fuse, make_behavior
from repertoire.behaviors.guidance import (
    LANE_CAP,
    PRE_CONTACT,
    DoorArc,
    LaneWalk,
    WipePlan,
    grasp_points,
    guide_force,
    press_force,
    square_to,
    wipe_lanes,
    yield_twist,
)
from repertoire.demonstration.recorder import Recording
from repertoire.errors import ParameterError, UnknownNameError
from repertoire.files import provenance
from repertoire.learning.switching import GOAL_HANDLE, GOAL_NONE, GOAL_PANE
from repertoire.world.geometry import unit
from repertoire.world.manipulator.observation import ManipAction, ManipObservation, fixture

if TYPE_CHECKING:
    from repertoire.world.manipulator.robot import MobileManipulator

log = logging.getLogger(__name__)

REGRASP_AFTER = 0.6  # [s] a close that caught nothing is opened again after this
#: The fixture each behavior's skill needs in the scene (force-following by its goal).
NEEDS = {"turning": "door", "pulling": "door", "plane-move": "window"}
GOAL_NEEDS = {GOAL_HANDLE: "door", GOAL_PANE: "window"}


@dataclass(frozen=True)
class _Felt:
    """What fusion reads: the tool orientation and the wrench felt (measured + guide)."""

    ee_rot: np.ndarray
    wrench: np.ndarray


@dataclass(frozen=True)
class SkillStep:
    """One step of a skill: the behavior in control and its autonomous drive."""

    behavior: ConstraintBehavior
    twist: np.ndarray  # (6,) free-axis twist, world frame (what the operator drove)
    guide: np.ndarray  # (3,) virtual guide force on the tool, world frame [N]
    gripper: float | None  # 1 open, 0 closed, None unchanged


def check_scene(diagram: Any, task: str) -> None:
    """Raise unless the ``task`` scene has every fixture the diagram's segments need.

    UnknownNameError for a task without a scene; ParameterError naming the segment and the task
    to pick when, say, a turning segment meets a scene without a door.
    """
    from repertoire.world.manipulator.scene import TASKS

    if task not in TASKS:
        raise UnknownNameError(
            f"unknown manipulator task {task!r}; choose one of {', '.join(TASKS)}"
        )
    fixtures = set(TASKS[task])
    for segment in diagram.segments:
        label = str(segment.label)
        need = NEEDS.get(label)
        if label == "force-following":
            need = GOAL_NEEDS.get(float((segment.conditions or {}).get("goal", GOAL_HANDLE)))
        if need is not None and need not in fixtures:
            pick = "household" if task != "household" else need
            raise ParameterError(
                f"the diagram has a {label} segment but the {task!r} scene has "
                f"no {need}; pick a task with one (e.g. {pick})"
            )


# -- skills -------------------------------------------------------------------------------------
class Skill(abc.ABC):
    """One diagram segment made executable: a behavior, an autonomous drive, an end condition.

    User hooks: ``begin`` (once, at the segment's first step), ``act`` (every step), ``done``
    (before every step). A skill sees only observations (their ``fixtures`` and ``dt``).
    """

    def __init__(
        self, behavior: ConstraintBehavior, conditions: dict[str, float], shared: dict[str, Any]
    ) -> None:
        self.behavior = behavior
        self.conditions = conditions
        self.shared = shared  # what one skill tells the next (the wipe plan: "wipe")
        self.t0 = 0.0

    # -- user hooks ------------------------------------------------------------------------
    def begin(self, obs: ManipObservation) -> None:
        """Set up at the first step of the segment (read this scene's fixtures)."""
        self.t0 = float(obs.t)

    @abc.abstractmethod
    def act(self, obs: ManipObservation) -> SkillStep:
        """The step to take now."""

    @abc.abstractmethod
    def done(self, obs: ManipObservation) -> bool:
        """Whether the learned switching condition holds."""

    # -- helpers ---------------------------------------------------------------------------
    def command(
        self,
        twist: np.ndarray | None = None,
        guide: np.ndarray | None = None,
        gripper: float | None = None,
        behavior: ConstraintBehavior | None = None,
    ) -> SkillStep:
        """A step of this skill's behavior; zero drive by default."""
        return SkillStep(
            behavior or self.behavior,
            np.zeros(6) if twist is None else twist,
            np.zeros(3) if guide is None else guide,
            gripper,
        )


class StandStillSkill(Skill):
    """Hold still for the demonstrated duration."""

    def act(self, obs: ManipObservation) -> SkillStep:
        """Nothing to drive."""
        return self.command()

    def done(self, obs: ManipObservation) -> bool:
        """The demonstrated time has passed."""
        return float(obs.t) - self.t0 >= self.conditions.get("duration", 1.0) - 1e-9


class ReachHandleSkill(Skill):
    """Force-following guided to this door's handle: pre-grasp, grasp point, close; grasped."""

    def begin(self, obs: ManipObservation) -> None:
        """The grasp target: this handle's grasp pose plus the learned offset."""
        super().begin(obs)
        offset = np.array([self.conditions.get(f"grasp_offset.{a}", 0.0) for a in "xyz"])
        self.grasp, self.pre = grasp_points(
            fixture(obs.fixtures, "handle.grasp_pos"),
            fixture(obs.fixtures, "handle.grasp_rot"),
            offset,
        )
        self.stage = "pre"
        self.closed_at: float | None = None

    def act(self, obs: ManipObservation) -> SkillStep:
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
        if (
            self.stage == "grasp"
            and error < self.conditions.get("close_distance", 0.008)
            and obs.gripper > 0.9
        ):
            self.closed_at = t
            return self.command(gripper=0.0)
        return self.command(guide=guide_force(obs.ee_pos, target), gripper=1.0)

    def done(self, obs: ManipObservation) -> bool:
        """The handle is held."""
        return obs.grasped is not None


class ReachPaneSkill(Skill):
    """Force-following guided in front of the first wipe lane, then pressed onto the pane."""

    def begin(self, obs: ManipObservation) -> None:
        """Plan the wipe lanes of this window (shared with plane-move and moving-back)."""
        super().begin(obs)
        self.shared["wipe"] = plan_wipe(obs)
        self.stage = "pre"
        self.held = 0.0
        self.press = self.conditions.get("contact_force", 9.0) / 0.6

    def act(self, obs: ManipObservation) -> SkillStep:
        """Guide to the pre-contact point, then push into the pane over the lane's start."""
        plan: WipePlan = self.shared["wipe"]
        normal, start = plan.normal, plan.lanes[0]
        if self.stage == "pre":
            target = start + PRE_CONTACT * normal
            if float(np.linalg.norm(target - obs.ee_pos)) < 0.015:
                self.stage = "press"
            return self.command(guide=guide_force(obs.ee_pos, target))
        return self.command(guide=press_force(obs.ee_pos, start, normal, self.press))

    def done(self, obs: ManipObservation) -> bool:
        """The pane pushes back with the learned contact force for the stall time."""
        if self.stage != "press":
            return False
        contact = float(np.dot(obs.wrench_world()[:3], self.shared["wipe"].normal))
        held = contact >= self.conditions.get("contact_force", 9.0)
        self.held = self.held + float(obs.dt) if held else 0.0
        return self.held >= self.conditions.get("stall_time", 0.3)


class GuidedSkill(Skill):
    """Force-following without a known goal: hold (the drive seen cannot be reproduced)."""

    def act(self, obs: ManipObservation) -> SkillStep:
        """No guide."""
        return self.command()

    def done(self, obs: ManipObservation) -> bool:
        """The demonstrated duration has passed."""
        return float(obs.t) - self.t0 >= self.conditions.get("duration", 1.0)


class MoveBackSkill(Skill):
    """Guided straight back from the surface along the approach axis by the learned retreat."""

    def begin(self, obs: ManipObservation) -> None:
        """The retreat direction: the pane's normal, else back along the tool's z axis."""
        super().begin(obs)
        plan: WipePlan | None = self.shared.get("wipe")
        self.normal = plan.normal if plan is not None else -np.asarray(obs.ee_rot)[:, 2]
        self.start = np.asarray(obs.ee_pos, float).copy()
        self.retreat = self.conditions.get("retreat", 0.15)
        self.target = self.start + self.retreat * self.normal

    def act(self, obs: ManipObservation) -> SkillStep:
        """Open the gripper and guide the tool back."""
        return self.command(guide=guide_force(obs.ee_pos, self.target), gripper=1.0)

    def done(self, obs: ManipObservation) -> bool:
        """Back by the learned distance (within 2 cm)."""
        return float(np.dot(obs.ee_pos - self.start, self.normal)) >= self.retreat - 0.02


class TurnHandleSkill(Skill):
    """Turn the grasped lever with the learned torque until it is down and the door unlatched."""

    def begin(self, obs: ManipObservation) -> None:
        """Choose the torque's sign from this handle's axis and the tool's approach axis."""
        super().begin(obs)
        axis = fixture(obs.fixtures, "handle.axis")
        sign = 1.0 if float(np.dot(axis, np.asarray(obs.ee_rot)[:, 2])) >= 0 else -1.0
        self.behavior = make_behavior(
            "turning",
            **{
                **_params(self.conditions),
                "torque": sign * abs(self.conditions.get("param.torque", 3.0)),
            },
        )

    def act(self, obs: ManipObservation) -> SkillStep:
        """The torque set point turns; the free axes give way to the lever's strain."""
        return self.command(twist=yield_twist(obs.wrench_world()), gripper=0.0)

    def done(self, obs: ManipObservation) -> bool:
        """The lever is down as far as learned (and the latch is free, when asked)."""
        down = float(obs.task.get("handle.angle", 0.0)) >= self.conditions.get("handle_angle", 0.45)
        free = (
            self.conditions.get("unlatched", 0.0) < 0.5
            or float(obs.task.get("door.latched", 0.0)) < 0.5
        )
        return down and free


class PullDoorSkill(Skill):
    """Pull with the learned force; the free axes follow this door's arc at its own rate."""

    def begin(self, obs: ManipObservation) -> None:
        """This door's hinge."""
        super().begin(obs)
        self.arc = DoorArc(
            fixture(obs.fixtures, "door.hinge"),
            unit(fixture(obs.fixtures, "door.axis")),
            last=float(obs.task.get("door.angle", 0.0)),
        )

    def act(self, obs: ManipObservation) -> SkillStep:
        """Yield, turn about the hinge with the door, level the tool once clear of the latch."""
        angle = float(obs.task.get("door.angle", 0.0))
        self.arc.track(angle, float(obs.dt))
        twist = self.arc.twist(yield_twist(obs.wrench_world()), obs.ee_pos, obs.ee_rot, angle)
        return self.command(twist=twist, gripper=0.0)

    def done(self, obs: ManipObservation) -> bool:
        """The door is open as far as learned."""
        return abs(float(obs.task.get("door.angle", 0.0))) >= self.conditions.get("door_angle", 1.2)


class WipeSkill(Skill):
    """Plane-move guided over the wipe lanes, the sponge squared to the pane; ends wiped."""

    def begin(self, obs: ManipObservation) -> None:
        """Take the lanes planned when reaching the pane (or plan them now)."""
        super().begin(obs)
        if "wipe" not in self.shared:
            self.shared["wipe"] = plan_wipe(obs)
        self.walk = LaneWalk(self.shared["wipe"])

    def act(self, obs: ManipObservation) -> SkillStep:
        """Square the sponge (free rotations), then guide it from lane point to lane point."""
        align = square_to(obs.ee_rot, self.walk.plan.normal)
        error = self.walk.step(obs.ee_pos, obs.ee_rot)
        if error is None:  # every lane wiped, or the sponge is not square to the pane yet
            return self.command(twist=align)
        return self.command(
            twist=align, guide=guide_force(obs.ee_pos, obs.ee_pos + error, cap=LANE_CAP)
        )

    def done(self, obs: ManipObservation) -> bool:
        """The learned wiped fraction is reached, or every lane has been wiped."""
        wiped = float(obs.task.get("window.wiped", 0.0))
        return wiped >= 0.98 * self.conditions.get("wiped", 0.9) or self.walk.finished


def plan_wipe(obs: ManipObservation) -> WipePlan:
    """The wipe lanes over the window ``obs`` shows (``guidance.wipe_lanes``, default overlap)."""
    f = obs.fixtures
    return wipe_lanes(
        fixture(f, "window.centre"),
        fixture(f, "window.normal"),
        fixture(f, "window.half"),
        fixture(f, "window.tangents"),
        obs.ee_pos,
        sponge_half=float(fixture(f, "sponge.half")),
    )


def _params(conditions: dict[str, float]) -> dict[str, float]:
    """The ``param.*`` entries of a segment's conditions, as behavior parameters."""
    return {k[len("param.") :]: v for k, v in conditions.items() if k.startswith("param.")}


def make_skill(label: str, conditions: dict[str, float], shared: dict[str, Any]) -> Skill:
    """The skill that executes a segment labelled ``label`` with these conditions."""
    params = _params(conditions)
    if label == "turning":
        params.pop("torque", None)  # its sign is chosen in begin()
    try:
        behavior = make_behavior(label, **params)
    except ParameterError:  # parameters of another version: the behavior's defaults
        log.warning("segment %s: ignoring unknown parameters %s", label, sorted(params))
        behavior = make_behavior(label)
    goal = conditions.get("goal", GOAL_HANDLE if label == "force-following" else GOAL_NONE)
    kinds: dict[str, type[Skill]] = {
        "stand-still": StandStillSkill,
        "turning": TurnHandleSkill,
        "pulling": PullDoorSkill,
        "plane-move": WipeSkill,
        "moving-back": MoveBackSkill,
        "force-following": (
            ReachHandleSkill
            if goal == GOAL_HANDLE
            else ReachPaneSkill
            if goal == GOAL_PANE
            else GuidedSkill
        ),
    }
    if label not in kinds:
        raise UnknownNameError(
            f"the diagram has a segment {label!r} that no skill executes; "
            f"executable behaviors: {', '.join(kinds)}"
        )
    return kinds[label](behavior, conditions, shared)


# -- the executor -------------------------------------------------------------------------------
@dataclass
class ExecutionRun(Recording):
    """A finished execution: the logged run (a Demonstration) and the figures a user checks."""

    segments: list[dict[str, Any]]
    door_angle: float
    handle_angle: float
    wiped: float
    seconds: float

    @property
    def completed(self) -> bool:
        """Every segment ended by its learned condition, none by its timeout."""
        return all(s["ended_by"] == "condition" for s in self.segments)

    def figures(self) -> dict[str, Any]:
        """Completion, task state, duration and the segments as executed, rounded."""
        return {
            "completed": self.completed,
            "door_angle": round(self.door_angle, 4),
            "handle_angle": round(self.handle_angle, 4),
            "window_wiped": round(self.wiped, 4),
            "steps": self.steps,
            "seconds": round(self.seconds, 3),
            "sequence": [s["label"] for s in self.segments],
            "segments": self.segments,
        }


class DiagramExecutor:
    """Runs a diagram's segments in order on a robot with constraint-based behaviors."""

    def __init__(
        self,
        diagram: Any,
        robot: MobileManipulator,
        timeout_factor: float = 3.0,
        timeout_margin: float = 5.0,
    ) -> None:
        if not (
            timeout_factor > 0
            and math.isfinite(timeout_factor)
            and timeout_margin >= 0
            and math.isfinite(timeout_margin)
        ):
            raise ParameterError(
                f"timeout factor must be > 0 and margin >= 0, got "
                f"{timeout_factor} and {timeout_margin}"
            )
        if not list(diagram.segments):
            raise ParameterError("the diagram has no segments; recognise a demonstration first")
        self.diagram = diagram
        self.robot = robot
        self.timeout_factor = float(timeout_factor)
        self.timeout_margin = float(timeout_margin)

    def timeout(self, conditions: dict[str, float]) -> float:
        """The most a segment may run [s]: a multiple of its demonstrated duration plus a margin."""
        return self.timeout_factor * conditions.get("duration", 5.0) + self.timeout_margin

    def run(
        self, on_step: Callable[[int, int], None] | None = None, *, seed: int | None = None
    ) -> ExecutionRun:
        """Reset the robot (``reset(seed)``: None keeps its layout), execute every segment, and
        log each control step as a row."""
        from repertoire.demonstration.record_manip import ManipLog
        from repertoire.demonstration.recorder import Rows

        robot = self.robot
        obs = robot.reset(seed)
        step_log = ManipLog()  # the manipulator demonstration format, as a recording logs it
        step_log.begin(robot, self, obs)
        rows = Rows(step_log.schema)
        dt = float(robot.dt)
        plan = [(str(s.label), dict(s.conditions or {})) for s in self.diagram.segments]
        limit = sum(math.ceil(self.timeout(c) / dt) for _, c in plan) + 1
        shared: dict[str, Any] = {}
        report: list[dict[str, Any]] = []
        used: dict[str, ConstraintBehavior] = {}
        for label, conditions in plan:
            skill = make_skill(label, conditions, shared)
            skill.begin(obs)
            start, ended_by = float(obs.t), "timeout"
            for _ in range(math.ceil(self.timeout(conditions) / dt)):
                if skill.done(obs):
                    ended_by = "condition"
                    break
                cmd = skill.act(obs)
                used.setdefault(label, cmd.behavior)
                felt = _Felt(
                    obs.ee_rot,
                    obs.wrench
                    + np.concatenate((np.asarray(obs.ee_rot).T @ cmd.guide, np.zeros(3))),
                )
                twist = fuse(cmd.behavior, cmd.twist, felt)
                action = ManipAction(twist, gripper=cmd.gripper, label=label, operator=cmd.twist)
                rows.append(step_log.row(obs, action))
                obs = robot.step(action)
                if on_step is not None:
                    on_step(len(rows), limit)
            else:
                ended_by = "condition" if skill.done(obs) else "timeout"
            report.append(
                {
                    "label": label,
                    "start": round(start, 3),
                    "end": round(float(obs.t), 3),
                    "ended_by": ended_by,
                }
            )
            if ended_by == "timeout":
                log.warning("segment %s timed out after %.1f s", label, float(obs.t) - start)
        return self._finish(rows, step_log, report, used, obs)

    def _finish(
        self,
        rows: Any,
        step_log: Any,
        report: list[dict[str, Any]],
        used: dict[str, ConstraintBehavior],
        final: Any,
    ) -> ExecutionRun:
        """Build the run's table (the manipulator demonstration format) and its figures."""
        from repertoire.demonstration.dataset import Demonstration
        from repertoire.demonstration.record_manip import manip_metadata
        from repertoire.demonstration.schema import FORMAT

        robot = self.robot
        demo = Demonstration(rows.table(), {})
        teacher = {
            "name": "diagram-executor",
            "seed": robot.seed,
            "sequence": [s["label"] for s in report],
            "diagram": dict(getattr(self.diagram, "meta", None) or {}),
        }
        behaviors = {k: {**b.describe(), "params": b.params()} for k, b in used.items()}
        demo.meta = {
            "format": FORMAT,
            **manip_metadata(
                robot,
                demo,
                teacher=teacher,
                behaviors=behaviors,
                fixtures=step_log.fixtures,
                execution=report,
            ),
            **provenance(),
        }
        handle = demo.column("handle.angle")
        task = final.task
        return ExecutionRun(
            demonstration=demo,
            segments=report,
            door_angle=float(task.get("door.angle", math.nan)),
            handle_angle=float(np.nanmax(handle)) if len(handle) else 0.0,
            wiped=float(task.get("window.wiped", math.nan)),
            steps=len(demo),
            seconds=len(demo) * float(robot.dt),
        )
