"""Scripted manipulation teachers: a simulated person teaching the paper's door and window tasks.

    >>> from repertoire.demonstration.teachers import make_teacher
    >>> from repertoire.world.manipulator import MobileManipulator
    >>> robot, teacher = MobileManipulator("door"), make_teacher("door", seed=4)
    >>> obs = robot.reset(seed=4); teacher.reset(seed=4)
    >>> while not teacher.done:
    ...     obs = robot.step(teacher(obs))
    >>> obs.task["door.angle"]         # about 1.2 rad; a recorder logs each action's label

Each teacher is a ``world.base.CommandSource``: ``reset(seed)``, then ``teacher(obs)`` once per
control step, returning a ``ManipAction``. It is a state machine over the paper's behavior
sequence (``SEQUENCES``); at every step it picks the active behavior (the label the operator
selected), moves the spacemouse (the free axes), puts a hand on the tool (how force-following
and moving-back drag the arm) and commands the gripper, and fuses behavior and spacemouse
itself (``behaviors.constraints.fuse``). The action carries the fused twist, the hand wrench,
the gripper, the label and the raw spacemouse twist (``operator``, logged as ``cmd.*``).
The teacher reads the room from ``obs.fixtures`` (where the handle, the hinge and the pane
are), as a person sees it, never from the robot. The phases:

=================  =============================================================================
phase (label)      what the person does; the phase ends (after a reaction delay) when ...
=================  =============================================================================
stand-still        nothing; ... a few seconds have passed
force-following    drags the tool by hand to the handle (pre-grasp, then grasp point; closes the
                   gripper) or to the pane (pre-contact, then presses); ... grasped / pressing
turning            spacemouse idle, the behavior's torque turns the handle; ... unlatched
pulling            steers the free axes along the door's arc; ... the door is open past a target
plane-move         guides the sponge by hand over the wipe region in lanes; ... region covered
moving-back        drags the tool away from the pane by hand; ... far enough
=================  =============================================================================

Human-like variation comes from ``ManipulationStyle.from_seed``: speed scale, hand tremor and
spacemouse jitter, hesitation pauses, late switches (the label changes a reaction time after the
physical event that ends a phase), grasp point offsets, press force, door target angle,
stand-still times. On free axes the simulated operator also yields to the strain it feels (the
paper's semi-haptic display, ``behaviors.guidance.yield_twist``), so a door's arc or a handle's
lever does not build up force against the velocity-controlled axes. The hand's drag, the wipe
lanes and the door's arc are ``behaviors.guidance``, shared with the diagram executor.

Seeding (``world.base``): ``reset(seed)`` draws the person (style), the tremor and the
spacemouse jitter from ``seed``; ``reset()`` keeps the person and goes on drawing from the
generator (a constructed teacher is seeded with its ``seed``, 0 by default).
"""

from __future__ import annotations

import abc
import logging
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from typing import Any, ClassVar

import numpy as np

from repertoire.behaviors.constraints import SEQUENCES, ConstraintBehavior, fuse, make_behavior
from repertoire.behaviors.guidance import (
    HAND_CAP,
    HAND_LEAD,
    HAND_STIFFNESS,
    LANE_CAP,
    PRE_CONTACT,
    YIELD_GAIN,
    YIELD_GAIN_ROT,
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
from repertoire.demonstration.teleop import ScriptedTwist, SpaceMouse
from repertoire.errors import UnknownNameError
from repertoire.world.base import DEFAULT_SEED
from repertoire.world.geometry import unit
from repertoire.world.manipulator.observation import ManipAction, ManipObservation, fixture

log = logging.getLogger(__name__)

#: The tasks a manipulation teacher can demonstrate (``make_teacher("door")``, ...).
TASKS = tuple(SEQUENCES)
#: [m/s per N] admittance of force-following: low enough not to bounce on the glass
#: (the arm's servo lags about 0.1 s; 0.005 chatters on a pane at 10-20 N)
FOLLOW_GAIN = 0.0025


#: the speed scale range of the scripted people, and the wider one of the widened demonstrator
#: (`demonstration.sensor_effects`): slower and faster people than the paper's tests
SPEED_RANGE = (0.75, 1.3)
WIDE_SPEED_RANGE = (0.6, 1.6)


@dataclass(frozen=True)
class ManipulationStyle:
    """One person's way of demonstrating, drawn from a seed."""

    speed: float = 1.0  # scale of hand forces' stiffness and of intended speeds
    tremor: float = 0.6  # [N] std of the hand force's tremor
    jitter: float = 0.02  # spacemouse tremor, fraction of full deflection
    hesitation_rate: float = 0.15  # [1/s] how often the person pauses mid-phase
    pause: tuple[float, float] = (0.3, 0.9)  # [s] pause lengths
    reaction: tuple[float, float] = (0.15, 0.6)  # [s] late switch after the physical change
    grasp_offset: tuple[float, float, float] = (0.0, 0.0, 0.0)  # [m] in the handle's frame
    press_force: float = 15.0  # [N] how hard the sponge is pressed on the pane
    door_target: float = 1.25  # [rad] how far the door is opened
    pull_force: float = 27.0  # [N] pulling set point magnitude
    turn_torque: float = 3.0  # [N m] turning set point magnitude
    still: tuple[float, float] = (1.0, 1.0)  # [s] start and end stand-still
    lane_overlap: float = 0.3  # fraction of the sponge width lanes overlap

    @classmethod
    def from_seed(cls, seed: int, speed: tuple[float, float] = SPEED_RANGE) -> ManipulationStyle:
        """A plausible person: every parameter drawn from a seeded generator.

        ``speed`` is the range the person's speed scale is drawn from; ``WIDE_SPEED_RANGE``
        gives the slower and faster people of the widened demonstrator. The other parameters
        are the same for a seed whatever that range.
        """
        rng = np.random.default_rng([seed, 7321])
        return cls(
            speed=float(rng.uniform(*speed)),
            tremor=float(rng.uniform(0.2, 1.0)),
            jitter=float(rng.uniform(0.005, 0.04)),
            hesitation_rate=float(rng.uniform(0.0, 0.3)),
            pause=(0.2, float(rng.uniform(0.4, 1.0))),
            reaction=(0.1, float(rng.uniform(0.3, 0.7))),
            grasp_offset=(
                float(rng.uniform(-0.015, 0.015)),
                float(rng.uniform(-0.004, 0.004)),
                float(rng.uniform(-0.005, 0.005)),
            ),
            press_force=float(rng.uniform(10.0, 20.0)),
            door_target=float(rng.uniform(1.15, 1.4)),
            pull_force=float(rng.uniform(22.0, 32.0)),
            turn_torque=float(rng.uniform(2.8, 3.4)),
            still=(float(rng.uniform(0.6, 1.6)), float(rng.uniform(0.6, 1.6))),
            lane_overlap=float(rng.uniform(0.2, 0.45)),
        )


#: A phase's controller: (observation, its bookkeeping) -> (this step's action, goal reached).
PhaseRun = Callable[[ManipObservation, "_PhaseState"], tuple[ManipAction, bool]]


@dataclass
class _Phase:
    """One phase of the plan: its label and the controller that runs it."""

    label: str
    run: PhaseRun
    name: str


@dataclass
class _PhaseState:
    """Bookkeeping of the running phase."""

    start: float = 0.0
    done_at: float | None = None  # when its physical goal was first met
    switch_at: float | None = None  # when the operator switches (late)
    step: int = 0
    memo: dict[str, Any] = field(default_factory=dict)


class ManipulationTeacher(abc.ABC):
    """A scripted person running the paper's behavior sequence of ``task`` on the manipulator.

    Framework (not overridden): ``reset``, ``__call__``, ``describe``, ``behaviors``.
    User hook, written by each task: ``plan()``, the phases, one per label of the sequence.
    """

    task: ClassVar[str] = ""
    _done: bool
    _plan: list[_Phase] | None
    _index: int
    _state: _PhaseState
    yield_gain: float = YIELD_GAIN  # [m/s per N] how readily the operator gives way on free axes
    yield_gain_rot: float = YIELD_GAIN_ROT  # [rad/s per N m]
    hand_stiffness: float = HAND_STIFFNESS  # [N/m] the dragging hand's spring (times the speed)
    max_hand_force: float = HAND_CAP  # [N]
    hand_lead: float = HAND_LEAD  # [N] force above the admittance dead band the hand always gives
    handle_down: float = 0.5  # [rad] the person turns the lever at least this far (all the way)

    def __init__(self, seed: int = DEFAULT_SEED, style: ManipulationStyle | None = None) -> None:
        """A teacher seeded with ``seed`` (its first run's style); ``style`` fixes the person."""
        self._fixed_style = style
        self._seed(seed)
        self._clear()

    # -- framework: the command source -------------------------------------------------------
    @property
    def spec(self) -> str:
        """The ``make_teacher`` spec that builds this teacher (its task)."""
        return self.task

    @property
    def name(self) -> str:
        """The teacher's name, as written in the metadata."""
        return f"{self.task}-teacher"

    @property
    def sequence(self) -> tuple[str, ...]:
        """The paper's behavior sequence this teacher performs."""
        return SEQUENCES[self.task]

    @property
    def done(self) -> bool:
        """Whether the whole sequence has been performed (it then stands still)."""
        return self._done

    def reset(self, seed: int | None = None) -> None:
        """Start a new run; an integer ``seed`` draws a new person and new tremor (see the module
        docstring), None keeps the person and goes on drawing. The run starts at the next call."""
        if seed is not None:
            self._seed(seed)
        self._clear()

    def __call__(self, obs: ManipObservation) -> ManipAction:
        """The action at this control step; advances the phase after a late switch."""
        plan = self._plan if self._plan is not None else self._start(obs)
        if self._done:
            return self._still(obs)
        phase = plan[self._index]
        state = self._state
        action, reached = phase.run(obs, state)
        state.step += 1
        t = float(obs.t)
        if reached and state.done_at is None:
            state.done_at = t
            state.switch_at = t + float(self.rng.uniform(*self.style.reaction))
            log.debug("%s: %s reached at %.2f s", self.name, phase.name, t)
        if state.switch_at is not None and t >= state.switch_at:
            self._index += 1
            self._state = _PhaseState(start=t)
            if self._index >= len(plan):
                self._done = True
        return action

    def describe(self) -> dict[str, Any]:
        """Name, seed, sequence and style, for the metadata."""
        return {
            "name": self.name,
            "seed": self.seed,
            "sequence": list(self.sequence),
            "style": asdict(self.style),
        }

    def params(self) -> dict[str, Any]:
        """Seed and style, JSON-ready (``make_teacher(spec, seed=...)`` rebuilds the person)."""
        return {"seed": self.seed, "style": asdict(self.style)}

    def behaviors(self) -> dict[str, dict[str, Any]]:
        """Each behavior used, with its constraints and parameters, for the metadata."""
        return {
            name: {**b.describe(), "params": b.params()} for name, b in self._behavior_set.items()
        }

    # -- the plan (user hook) ----------------------------------------------------------------
    @abc.abstractmethod
    def plan(self) -> list[_Phase]:
        """The phases of this task, one per label of the paper's sequence."""

    # -- run bookkeeping ---------------------------------------------------------------------
    def _seed(self, seed: int) -> None:
        """Draw the person (style), the tremor generator and the spacemouse from ``seed``."""
        self.seed = int(seed)
        self.style = self._fixed_style or ManipulationStyle.from_seed(self.seed)
        self.rng = np.random.default_rng([self.seed, 1709])
        # a well-adjusted spacemouse: 3 % dead zone, so a gentle give on free axes gets through
        self.device = ScriptedTwist(
            SpaceMouse(dead_zone=0.03), jitter=self.style.jitter, rng=self.rng
        )

    def _clear(self) -> None:
        """Forget the previous run; the plan is made at the first observation of the next."""
        self._done = False
        self._plan = None
        self._index = 0
        self._state = _PhaseState()
        self._pause_until = -1.0
        self._gripper = 1.0
        self._tremor = np.zeros(3)
        self._last_hand = np.zeros(3)
        self._behavior_set: dict[str, ConstraintBehavior] = {}

    def _start(self, obs: ManipObservation) -> list[_Phase]:
        """Plan the run in front of the room ``obs`` shows (the first observation)."""
        self._state = _PhaseState(start=float(obs.t))
        self._behavior_set = self._behaviors(obs)
        self._plan = plan = self.plan()
        labels = tuple(p.label for p in plan)
        if labels != self.sequence:  # a plan that strays from the paper is a bug, not input
            raise AssertionError(f"{self.name} plans {labels}, the paper says {self.sequence}")
        return plan

    def _behaviors(self, obs: ManipObservation) -> dict[str, ConstraintBehavior]:
        s = self.style
        return {
            "stand-still": make_behavior("stand-still"),
            "force-following": make_behavior("force-following", force_gain=FOLLOW_GAIN),
            "turning": make_behavior("turning", torque=self._turn_sign(obs) * s.turn_torque),
            "pulling": make_behavior("pulling", force=-s.pull_force),
            "plane-move": make_behavior(
                "plane-move", speed=0.01, press_limit=s.press_force, force_gain=0.01
            ),
            "moving-back": make_behavior("moving-back", force_gain=FOLLOW_GAIN),
        }

    @staticmethod
    def _turn_sign(obs: ManipObservation) -> float:
        """Which way about the tool's z axis turns the handle down (+1 or -1), from its axis."""
        if "handle" not in obs.fixtures:  # no door: the turning behavior is never used
            return 1.0
        direction = fixture(obs.fixtures, "handle.axis")
        tool_z = np.asarray(obs.ee_rot, dtype=float)[:, 2]
        return 1.0 if float(np.dot(direction, tool_z)) >= 0 else -1.0

    # -- helpers shared by phases ------------------------------------------------------------
    def _act(
        self,
        label: str,
        obs: ManipObservation,
        operator: np.ndarray | None = None,
        hand: np.ndarray | None = None,
        gripper: float | None = None,
    ) -> ManipAction:
        """The action of behavior ``label``: spacemouse jitter and hand tremor added, fused."""
        if gripper is not None:
            self._gripper = gripper
        self.device.command(np.zeros(6) if operator is None else operator)
        twist = self.device.read().twist
        force = np.zeros(3) if hand is None else np.asarray(hand, dtype=float)
        if hand is not None:  # tremor: a slowly wandering force while the hand is on the arm
            self._tremor = 0.9 * self._tremor + self.rng.normal(0.0, self.style.tremor * 0.44, 3)
            force = force + self._tremor
        self._last_hand = force
        behavior = self._behavior_set[label]
        wrench = None if hand is None else np.concatenate((force, np.zeros(3)))
        return ManipAction(
            twist=fuse(behavior, twist, obs),
            gripper=self._gripper,
            hand_force=wrench,
            label=behavior.name,
            operator=twist,
        )

    def _still(self, obs: ManipObservation) -> ManipAction:
        return self._act("stand-still", obs)

    def _paused(self, obs: ManipObservation) -> bool:
        """Whether the person hesitates now (a pause starts at random, lasts a moment)."""
        t = float(obs.t)
        if t < self._pause_until:
            return True
        if self.rng.random() < self.style.hesitation_rate * float(obs.dt):
            self._pause_until = t + float(self.rng.uniform(*self.style.pause))
            return True
        return False

    def _drag(
        self, obs: ManipObservation, target: np.ndarray, cap: float | None = None
    ) -> np.ndarray:
        """The hand force that drags the tool toward ``target`` (a capped spring plus a lead)."""
        speed = self.style.speed
        return guide_force(
            obs.ee_pos,
            target,
            stiffness=self.hand_stiffness * speed,
            cap=(cap or self.max_hand_force) * speed,
            lead=self.hand_lead,
        )

    def _yield(self, obs: ManipObservation) -> np.ndarray:
        """The operator's give on free axes: move along the strain felt in the wrist (world)."""
        return yield_twist(obs.wrench_world(), self.yield_gain, self.yield_gain_rot)

    # -- phases ------------------------------------------------------------------------------
    def _stand_still(self, seconds: float, gripper: float | None = None) -> PhaseRun:
        def run(obs: ManipObservation, state: _PhaseState) -> tuple[ManipAction, bool]:
            return (
                self._act("stand-still", obs, gripper=gripper),
                float(obs.t) - state.start >= seconds,
            )

        return run

    def _approach_handle(self, label: str = "force-following") -> PhaseRun:
        """Drag the open gripper to a pre-grasp point, then the grasp point; close; grasped."""

        def run(obs: ManipObservation, state: _PhaseState) -> tuple[ManipAction, bool]:
            if "grasp" not in state.memo:
                grasp, pre = grasp_points(
                    fixture(obs.fixtures, "handle.grasp_pos"),
                    fixture(obs.fixtures, "handle.grasp_rot"),
                    self.style.grasp_offset,
                )
                state.memo.update(grasp=grasp, pre=pre, stage="pre")
            memo = state.memo
            if obs.grasped:
                return self._act(label, obs, hand=None, gripper=0.0), True
            target = memo["pre"] if memo["stage"] == "pre" else memo["grasp"]
            error = float(np.linalg.norm(target - obs.ee_pos))
            if memo["stage"] == "pre" and error < 0.02:
                memo["stage"] = "grasp"
            close = memo["stage"] == "grasp" and error < 0.008
            if close or memo.get("closing"):  # the hand lets go of the arm as the fingers close
                memo["closing"] = True
                return self._act(label, obs, gripper=0.0), False
            hand = None if self._paused(obs) else self._drag(obs, target)
            return self._act(label, obs, hand=hand, gripper=1.0), False

        return run

    def _turn_handle(self) -> PhaseRun:
        """The behavior's torque turns the handle; the operator only yields; ends unlatched."""

        def run(obs: ManipObservation, state: _PhaseState) -> tuple[ManipAction, bool]:
            latched = bool(obs.task.get("door.latched", 1.0))
            down = float(obs.task.get("handle.angle", 0.0)) >= self.handle_down
            return (
                self._act("turning", obs, operator=self._yield(obs), gripper=0.0),
                down and not latched,
            )

        return run

    def _pull_door(self) -> PhaseRun:
        """Follow the door's arc on the free axes while the behavior pulls; ends opened.

        The person watches the door: the spacemouse turns the tool about the hinge axis at the
        door's own (filtered) rate and moves it along the arc; once the door is clear of the
        latch the lever is let back and the tool levelled (``guidance.DoorArc``).
        """

        def run(obs: ManipObservation, state: _PhaseState) -> tuple[ManipAction, bool]:
            angle = float(obs.task.get("door.angle", 0.0))
            if "arc" not in state.memo:
                state.memo["arc"] = DoorArc(
                    fixture(obs.fixtures, "door.hinge"),
                    unit(fixture(obs.fixtures, "door.axis")),
                    last=angle,
                )
            arc: DoorArc = state.memo["arc"]
            arc.track(angle, float(obs.dt))
            operator = self._yield(obs)
            operator = arc.twist(
                operator, obs.ee_pos, obs.ee_rot, angle, steer=not self._paused(obs)
            )
            opened = abs(angle) >= self.style.door_target
            return self._act("pulling", obs, operator=operator, gripper=0.0), opened

        return run

    def _approach_pane(self) -> PhaseRun:
        """Drag the sponge in front of the first lane, then press it on; ends when it stalls."""

        def run(obs: ManipObservation, state: _PhaseState) -> tuple[ManipAction, bool]:
            memo = state.memo
            if "plan" not in memo:
                memo.update(plan=self._wipe_plan(obs), stage="pre", stalled=0.0)
            plan: WipePlan = memo["plan"]
            normal, start = plan.normal, plan.lanes[0]
            if memo["stage"] == "pre":
                target = start + PRE_CONTACT * normal
                if float(np.linalg.norm(target - obs.ee_pos)) < 0.015:
                    memo["stage"] = "press"
                hand = None if self._paused(obs) else self._drag(obs, target)
                return self._act("force-following", obs, hand=hand), False
            # press: push into the pane, a light spring keeps the sponge over the lane's start;
            # the person feels the glass push back (the wrist reads hand + contact)
            hand = press_force(obs.ee_pos, start, normal, self.style.press_force)
            contact = float(np.dot(obs.wrench_world()[:3] - self._last_hand, normal))
            held = contact >= 0.6 * self.style.press_force
            memo["stalled"] = memo["stalled"] + float(obs.dt) if held else 0.0
            return self._act("force-following", obs, hand=hand), memo["stalled"] >= 0.3

        return run

    def _wipe_plan(self, obs: ManipObservation) -> WipePlan:
        """Lane waypoints covering the wipe region (boustrophedon), in the pane's plane."""
        f = obs.fixtures
        return wipe_lanes(
            fixture(f, "window.centre"),
            fixture(f, "window.normal"),
            fixture(f, "window.half"),
            fixture(f, "window.tangents"),
            obs.ee_pos,
            sponge_half=float(fixture(f, "sponge.half")),
            overlap=self.style.lane_overlap,
        )

    def _wipe(self, shared: dict[str, Any]) -> PhaseRun:
        """Square the sponge to the pane, then guide it by hand along the lanes."""

        def run(obs: ManipObservation, state: _PhaseState) -> tuple[ManipAction, bool]:
            if "walk" not in state.memo:
                state.memo["walk"] = LaneWalk(shared["plan"])
            walk: LaneWalk = state.memo["walk"]
            align = square_to(obs.ee_rot, walk.plan.normal)
            press = np.zeros(3)  # the behavior presses (guarded v_z); the hand only guides
            error = walk.step(obs.ee_pos, obs.ee_rot)
            if error is None:  # finished, or still squaring the sponge
                return self._act("plane-move", obs, operator=align, hand=press), walk.finished
            hand = press
            if not self._paused(obs):
                hand = hand + self._drag(obs, obs.ee_pos + error, cap=LANE_CAP)
            return self._act("plane-move", obs, operator=align, hand=hand), False

        return run

    def _move_back(
        self, shared: dict[str, Any], label: str = "moving-back", distance: float = 0.2
    ) -> PhaseRun:
        """Drag the tool straight away from the pane; ends at ``distance`` from it."""

        def run(obs: ManipObservation, state: _PhaseState) -> tuple[ManipAction, bool]:
            plan: WipePlan = shared["plan"]
            normal, centre = plan.normal, plan.centre
            if "target" not in state.memo:
                off = obs.ee_pos - centre
                state.memo["target"] = obs.ee_pos + (distance - np.dot(off, normal)) * normal
            away = float(np.dot(obs.ee_pos - centre, normal))
            hand = None if self._paused(obs) else self._drag(obs, state.memo["target"])
            return self._act(label, obs, hand=hand, gripper=1.0), away >= distance - 0.02

        return run


class DoorTeacher(ManipulationTeacher):
    """Door opening: stand-still, force-following, turning, pulling, stand-still."""

    task = "door"

    def plan(self) -> list[_Phase]:
        """Grasp the handle by hand, turn it, pull the door open, stand still holding it."""
        s = self.style
        return [
            _Phase("stand-still", self._stand_still(s.still[0], gripper=1.0), "wait"),
            _Phase("force-following", self._approach_handle(), "reach handle"),
            _Phase("turning", self._turn_handle(), "turn handle"),
            _Phase("pulling", self._pull_door(), "pull door"),
            _Phase("stand-still", self._stand_still(s.still[1]), "hold"),
        ]


class WindowTeacher(ManipulationTeacher):
    """Window cleaning: stand-still, force-following, plane-move, moving-back, stand-still."""

    task = "window"

    def plan(self) -> list[_Phase]:
        """Bring the sponge to the pane by hand, wipe it in lanes, pull back, stand still."""
        return [
            *self._window_phases(),
            _Phase("stand-still", self._stand_still(self.style.still[1]), "rest"),
        ]

    def _window_phases(self) -> list[_Phase]:
        """Wait, bring the sponge to the pane, wipe, leave the pane (B1, B2, B5, B6)."""
        approach = self._approach_pane()
        shared: dict[str, Any] = {}  # the wipe plan made at the pane, for wiping and leaving

        def approach_and_share(
            obs: ManipObservation, state: _PhaseState
        ) -> tuple[ManipAction, bool]:
            action, done = approach(obs, state)
            shared["plan"] = state.memo["plan"]
            return action, done

        return [
            _Phase("stand-still", self._stand_still(self.style.still[0], gripper=1.0), "wait"),
            _Phase("force-following", approach_and_share, "reach pane"),
            _Phase("plane-move", self._wipe(shared), "wipe"),
            _Phase("moving-back", self._move_back(shared), "leave pane"),
        ]


class HouseholdTeacher(WindowTeacher):
    """Window then door: B1, B2, B5, B6, B2, B3, B4, B1 (the paper's household sequence)."""

    task = "household"

    def plan(self) -> list[_Phase]:
        """Clean the window, then walk the arm to the door handle and open the door."""
        return [
            *self._window_phases(),
            _Phase("force-following", self._approach_handle(), "reach handle"),
            _Phase("turning", self._turn_handle(), "turn handle"),
            _Phase("pulling", self._pull_door(), "pull door"),
            _Phase("stand-still", self._stand_still(self.style.still[1]), "hold"),
        ]


#: The teacher class of each task.
TEACHERS: dict[str, type[ManipulationTeacher]] = {
    "door": DoorTeacher,
    "window": WindowTeacher,
    "household": HouseholdTeacher,
}


def make_manipulation_teacher(
    task: str, seed: int = DEFAULT_SEED, style: ManipulationStyle | None = None
) -> ManipulationTeacher:
    """The scripted teacher of ``task`` with the style of ``seed`` (or the given ``style``)."""
    if task not in TEACHERS:
        raise UnknownNameError(
            f"unknown manipulation task {task!r}; choose one of: {', '.join(TEACHERS)}"
        )
    return TEACHERS[task](seed, style)
