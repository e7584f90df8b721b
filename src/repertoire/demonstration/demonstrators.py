"""Scripted demonstrators: a simulated person teaching the paper's door and window tasks.

    >>> demonstrator = make_demonstrator("door", seed=4)
    >>> run = ManipRecorder(MobileManipulator(task="door")).record(demonstrator, seed=4)
    >>> run.labels    # ['stand-still', 'force-following', 'turning', 'pulling', 'stand-still']

Each demonstrator is a state machine over the paper's behavior sequence (``SEQUENCES``). At every
control step it reads the observation and returns an ``Act``: the active behavior (the label the
operator selected), the operator's spacemouse twist (free axes), the force the person's hand
puts on the tool (``MobileManipulator.apply_hand_force``: how force-following and moving-back
drag the arm) and the gripper command. The phases:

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

Human-like variation comes from ``Style.from_seed``: speed scale, hand tremor and spacemouse
jitter, hesitation pauses, late switches (the label changes a reaction time after the physical
event that ends a phase), grasp point offsets, press force, door target angle, stand-still times.
On free axes the simulated operator also yields to the strain it feels (the paper's semi-haptic
display): its twist includes ``yield_gain`` times the measured wrench, so a door's arc or a
handle's lever does not build up force against the velocity-controlled axes.
"""

from __future__ import annotations

import abc
import logging
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from typing import Any, Protocol

import numpy as np

from repertoire.behaviors.constraints import (
    SEQUENCES,
    ConstraintBehavior,
    from_frame,
    make_behavior,
)
from repertoire.demonstration.teleop import ScriptedTwist, SpaceMouse
from repertoire.errors import ParameterError, UnknownNameError

log = logging.getLogger(__name__)

TASKS = tuple(SEQUENCES)
#: [m/s per N] admittance of force-following: low enough not to bounce on the glass
#: (the arm's servo lags about 0.1 s; 0.005 chatters on a pane at 10-20 N)
FOLLOW_GAIN = 0.0025


class Scene(Protocol):
    """What a demonstrator asks the robot about the task (the person can see the room)."""

    def handle_grasp_pose(self) -> tuple[np.ndarray, np.ndarray]: ...

    def window_region(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]: ...

    def door_hinge(self) -> tuple[np.ndarray, np.ndarray]: ...

    def handle_axis(self) -> tuple[np.ndarray, np.ndarray]: ...

    @property
    def dt(self) -> float: ...


@dataclass(frozen=True)
class Act:
    """What the demonstrator does at one control step."""

    behavior: ConstraintBehavior  # the behavior in control; its name is the row's label
    operator: np.ndarray  # (6,) spacemouse twist, world frame
    hand_force: np.ndarray  # (3,) the person's hand on the tool, world frame [N]
    hand_torque: np.ndarray  # (3,) [N m]
    gripper: float | None  # 1 open, 0 closed, None unchanged


@dataclass(frozen=True)
class Style:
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
    def from_seed(cls, seed: int) -> Style:
        """A plausible person: every parameter drawn from a seeded generator."""
        rng = np.random.default_rng([seed, 7321])
        return cls(
            speed=float(rng.uniform(0.75, 1.3)),
            tremor=float(rng.uniform(0.2, 1.0)),
            jitter=float(rng.uniform(0.005, 0.04)),
            hesitation_rate=float(rng.uniform(0.0, 0.3)),
            pause=(0.2, float(rng.uniform(0.4, 1.0))),
            reaction=(0.1, float(rng.uniform(0.3, 0.7))),
            grasp_offset=(float(rng.uniform(-0.015, 0.015)), float(rng.uniform(-0.004, 0.004)),
                          float(rng.uniform(-0.005, 0.005))),
            press_force=float(rng.uniform(10.0, 20.0)),
            door_target=float(rng.uniform(1.15, 1.4)),
            pull_force=float(rng.uniform(22.0, 32.0)),
            turn_torque=float(rng.uniform(2.8, 3.4)),
            still=(float(rng.uniform(0.6, 1.6)), float(rng.uniform(0.6, 1.6))),
            lane_overlap=float(rng.uniform(0.2, 0.45)),
        )


def _unit(v: np.ndarray) -> np.ndarray:
    n = float(np.linalg.norm(v))
    return v / n if n > 1e-12 else np.zeros_like(v)


@dataclass
class _Phase:
    """One phase of the plan: its label and the controller that runs it."""

    label: str
    run: Callable[[Any, _PhaseState], tuple[Act, bool]]
    name: str


@dataclass
class _PhaseState:
    """Bookkeeping of the running phase."""

    start: float = 0.0
    done_at: float | None = None  # when its physical goal was first met
    switch_at: float | None = None  # when the operator switches (late)
    step: int = 0
    memo: dict[str, Any] = field(default_factory=dict)


class Demonstrator(abc.ABC):
    """A scripted person running the paper's behavior sequence of ``task`` on the robot."""

    task: str = ""
    yield_gain: float = 0.002  # [m/s per N] how readily the operator gives way on free axes
    yield_gain_rot: float = 0.05  # [rad/s per N m] (higher gains oscillate against a weld)
    hand_stiffness: float = 400.0  # [N/m] the dragging hand's spring (times the speed scale)
    max_hand_force: float = 40.0  # [N]
    hand_lead: float = 2.5  # [N] force above the admittance dead band the hand always gives
    handle_down: float = 0.5  # [rad] the person turns the lever at least this far (all the way)

    def __init__(self, seed: int = 0, style: Style | None = None) -> None:
        self._fixed_style = style
        self._seed(seed)
        self.done = False
        self._plan: list[_Phase] = []
        self._index = 0
        self._state = _PhaseState()
        self._pause_until = -1.0
        self._gripper = 1.0
        self._tremor = np.zeros(3)
        self._last_hand = np.zeros(3)
        self.scene: Any = None
        self._tool_z: np.ndarray | None = None
        self._behavior_set: dict[str, ConstraintBehavior] = {}

    # -- interface used by the recorder ------------------------------------------------------
    @property
    def name(self) -> str:
        """The demonstrator's name, as written in the metadata."""
        return f"{self.task}-demonstrator"

    @property
    def sequence(self) -> tuple[str, ...]:
        """The paper's behavior sequence this demonstrator performs."""
        return SEQUENCES[self.task]

    def _seed(self, seed: int) -> None:
        """Draw the person (style), the tremor generator and the spacemouse from ``seed``."""
        self.seed = int(seed)
        self.style = self._fixed_style or Style.from_seed(self.seed)
        self.rng = np.random.default_rng([self.seed, 1709])
        # a well-adjusted spacemouse: 3 % dead zone, so a gentle give on free axes gets through
        self.device = ScriptedTwist(SpaceMouse(dead_zone=0.03), jitter=self.style.jitter,
                                    rng=self.rng)

    def reset(self, scene: Scene, obs: Any, seed: int | None = None) -> None:
        """Start over in front of ``scene`` (the robot) from observation ``obs``."""
        self._seed(self.seed if seed is None else seed)
        self.scene = scene
        self.done = False
        self._plan = self.plan()
        self._index = 0
        self._state = _PhaseState(start=float(obs.t))
        self._pause_until = -1.0
        self._gripper = 1.0
        self._tremor = np.zeros(3)
        self._last_hand = np.zeros(3)
        self._tool_z = np.asarray(obs.ee_rot, dtype=float)[:, 2]
        self._behavior_set = self._behaviors()
        labels = tuple(p.label for p in self._plan)
        if labels != self.sequence:  # a plan that strays from the paper is a bug, not input
            raise AssertionError(f"{self.name} plans {labels}, the paper says {self.sequence}")

    def describe(self) -> dict[str, Any]:
        """Name, seed and style, for the metadata."""
        return {"name": self.name, "seed": self.seed, "sequence": list(self.sequence),
                "style": asdict(self.style)}

    def behaviors(self) -> dict[str, dict[str, Any]]:
        """Each behavior used, with its constraints and parameters, for the metadata."""
        return {name: {**b.describe(), "params": b.params()}
                for name, b in self._behavior_set.items()}

    def act(self, obs: Any) -> Act:
        """The act at this control step; advances the phase after a late switch."""
        if self.done:
            return self._still(obs)
        phase = self._plan[self._index]
        state = self._state
        act, reached = phase.run(obs, state)
        state.step += 1
        t = float(obs.t)
        if reached and state.done_at is None:
            state.done_at = t
            state.switch_at = t + float(self.rng.uniform(*self.style.reaction))
            log.debug("%s: %s reached at %.2f s", self.name, phase.name, t)
        if state.switch_at is not None and t >= state.switch_at:
            self._index += 1
            self._state = _PhaseState(start=t)
            if self._index >= len(self._plan):
                self.done = True
        return act

    # -- the plan ----------------------------------------------------------------------------
    @abc.abstractmethod
    def plan(self) -> list[_Phase]:
        """The phases of this task, one per label of the paper's sequence."""

    def _behaviors(self) -> dict[str, ConstraintBehavior]:
        s = self.style
        return {
            "stand-still": make_behavior("stand-still"),
            "force-following": make_behavior("force-following", force_gain=FOLLOW_GAIN),
            "turning": make_behavior("turning", torque=self._turn_sign() * s.turn_torque),
            "pulling": make_behavior("pulling", force=-s.pull_force),
            "plane-move": make_behavior("plane-move", speed=0.01, press_limit=s.press_force,
                                        force_gain=0.01),
            "moving-back": make_behavior("moving-back", force_gain=FOLLOW_GAIN),
        }

    def _turn_sign(self) -> float:
        """Which way about the tool's z axis turns the handle down (+1 or -1), from its axis."""
        axis = getattr(self.scene, "handle_axis", None)
        if axis is None or self._tool_z is None:
            return 1.0
        try:
            _, direction = axis()
        except ParameterError:  # a scene without a door: the turning behavior is never used
            return 1.0
        return 1.0 if float(np.dot(direction, self._tool_z)) >= 0 else -1.0

    # -- helpers shared by phases ------------------------------------------------------------
    def _act(self, label: str, obs: Any, operator: np.ndarray | None = None,
             hand: np.ndarray | None = None, gripper: float | None = None) -> Act:
        """An act of behavior ``label`` with tremor added and spacemouse jitter applied."""
        if gripper is not None:
            self._gripper = gripper
        self.device.command(np.zeros(6) if operator is None else operator)
        twist = self.device.read().twist
        force = np.zeros(3) if hand is None else np.asarray(hand, dtype=float)
        if hand is not None:  # tremor: a slowly wandering force while the hand is on the arm
            self._tremor = 0.9 * self._tremor + self.rng.normal(0.0, self.style.tremor * 0.44, 3)
            force = force + self._tremor
        self._last_hand = force
        return Act(self._behavior_set[label], twist, force, np.zeros(3), self._gripper)

    def _still(self, obs: Any) -> Act:
        return self._act("stand-still", obs)

    def _paused(self, obs: Any) -> bool:
        """Whether the person hesitates now (a pause starts at random, lasts a moment)."""
        t = float(obs.t)
        if t < self._pause_until:
            return True
        dt = float(self.scene.dt)
        if self.rng.random() < self.style.hesitation_rate * dt:
            self._pause_until = t + float(self.rng.uniform(*self.style.pause))
            return True
        return False

    def _drag(self, obs: Any, target: np.ndarray, cap: float | None = None) -> np.ndarray:
        """The hand force that drags the tool toward ``target``: a capped spring plus a lead."""
        error = np.asarray(target, dtype=float) - obs.ee_pos
        distance = float(np.linalg.norm(error))
        if distance < 1e-4:
            return np.zeros(3)
        cap = (cap or self.max_hand_force) * self.style.speed
        k = self.hand_stiffness * self.style.speed
        lead = self.hand_lead * min(1.0, distance / 0.004)
        return _unit(error) * min(lead + k * distance, cap)

    def _yield(self, obs: Any) -> np.ndarray:
        """The operator's give on free axes: move along the strain felt in the wrist (world)."""
        w = obs.wrench_world() if hasattr(obs, "wrench_world") else from_frame(
            np.asarray(obs.wrench, dtype=float), obs.ee_rot)
        w = np.nan_to_num(w)
        return np.concatenate((self.yield_gain * w[:3], self.yield_gain_rot * w[3:]))

    # -- phases ------------------------------------------------------------------------------
    def _stand_still(self, seconds: float, gripper: float | None = None) -> Callable[..., Any]:
        def run(obs: Any, state: _PhaseState) -> tuple[Act, bool]:
            return (self._act("stand-still", obs, gripper=gripper),
                    float(obs.t) - state.start >= seconds)
        return run

    def _approach_handle(self, label: str = "force-following") -> Callable[..., Any]:
        """Drag the open gripper to a pre-grasp point, then the grasp point; close; grasped."""

        def run(obs: Any, state: _PhaseState) -> tuple[Act, bool]:
            if "grasp" not in state.memo:
                pos, rot = self.scene.handle_grasp_pose()
                grasp = np.asarray(pos, float) + np.asarray(rot, float) @ np.asarray(
                    self.style.grasp_offset)
                state.memo.update(grasp=grasp, pre=grasp - 0.09 * np.asarray(rot)[:, 2],
                                  stage="pre")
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

    def _turn_handle(self) -> Callable[..., Any]:
        """The behavior's torque turns the handle; the operator only yields; ends unlatched."""

        def run(obs: Any, state: _PhaseState) -> tuple[Act, bool]:
            latched = bool(obs.task.get("door.latched", 1.0))
            down = float(obs.task.get("handle.angle", 0.0)) >= self.handle_down
            return (self._act("turning", obs, operator=self._yield(obs), gripper=0.0),
                    down and not latched)

        return run

    def _pull_door(self) -> Callable[..., Any]:
        """Follow the door's arc on the free axes while the behavior pulls; ends opened.

        The person watches the door: the spacemouse turns the tool about the hinge axis at the
        door's own (filtered) rate and moves it along the arc; once the door is clear of the
        latch the lever is let back and the tool levelled (tool x horizontal), because the
        behavior holds omega_x,ee = 0 and a rolled tool could not turn with the door.
        """

        def run(obs: Any, state: _PhaseState) -> tuple[Act, bool]:
            memo = state.memo
            angle = float(obs.task.get("door.angle", 0.0))
            if "hinge" not in memo:
                pos, axis = self.scene.door_hinge()
                memo.update(hinge=np.asarray(pos, float), axis=_unit(np.asarray(axis, float)),
                            last=angle, rate=0.0)
            dt = float(self.scene.dt)
            memo["rate"] = 0.8 * memo["rate"] + 0.2 * (angle - memo["last"]) / dt
            memo["last"] = angle
            operator = self._yield(obs)
            if not self._paused(obs):
                omega = max(memo["rate"], 0.0) * memo["axis"]
                arc = np.cross(omega, obs.ee_pos - memo["hinge"])
                operator = operator + np.concatenate((arc, omega))
            z = obs.ee_rot[:, 2]
            if angle > 0.08:  # clear of the latch: level the tool about its z axis
                tilt = float(obs.ee_rot[2, 0])  # tool x . world z
                operator = operator - np.concatenate((np.zeros(3), 1.5 * tilt * z))
            else:  # still near the frame: keep the lever down (no give about tool z)
                operator[3:] -= np.dot(operator[3:], z) * z
            opened = abs(angle) >= self.style.door_target
            return self._act("pulling", obs, operator=operator, gripper=0.0), opened

        return run

    def _approach_pane(self) -> Callable[..., Any]:
        """Drag the sponge in front of the first lane, then press it on; ends when it stalls."""

        def run(obs: Any, state: _PhaseState) -> tuple[Act, bool]:
            memo = state.memo
            if "lanes" not in memo:
                memo.update(self._wipe_plan(obs))
                memo.update(stage="pre", stalled=0.0)
            normal, start = memo["normal"], memo["lanes"][0]
            if memo["stage"] == "pre":
                target = start + 0.07 * normal
                if float(np.linalg.norm(target - obs.ee_pos)) < 0.015:
                    memo["stage"] = "press"
                hand = None if self._paused(obs) else self._drag(obs, target)
                return self._act("force-following", obs, hand=hand), False
            # press: push into the pane, a light spring keeps the sponge over the lane's start;
            # the person feels the glass push back (the wrist reads hand + contact)
            in_plane = start - obs.ee_pos
            in_plane -= np.dot(in_plane, normal) * normal
            hand = -self.style.press_force * normal + 150.0 * in_plane
            contact = float(np.dot(obs.wrench_world()[:3] - self._last_hand, normal))
            held = contact >= 0.6 * self.style.press_force
            memo["stalled"] = memo["stalled"] + float(self.scene.dt) if held else 0.0
            return self._act("force-following", obs, hand=hand), memo["stalled"] >= 0.3

        return run

    def _wipe_plan(self, obs: Any) -> dict[str, Any]:
        """Lane waypoints covering the wipe region (boustrophedon), in the pane's plane."""
        centre, normal, half, tangents = (np.asarray(v, float) for v in self.scene.window_region())
        normal = _unit(normal)
        if np.dot(normal, obs.ee_pos - centre) < 0:  # make it point toward the robot
            normal = -normal
        u, v = _unit(tangents[0]), _unit(tangents[1])
        from repertoire.world.manipulator.scene import SPONGE_HALF

        width = 2.0 * SPONGE_HALF
        spacing = max(0.02, width * (1.0 - self.style.lane_overlap))
        margin = 0.35 * width
        hu, hv = max(float(half[0]) - margin, 0.0), max(float(half[1]) - margin, 0.0)
        n_lanes = max(2, int(np.ceil(2 * hv / spacing)) + 1)
        offsets = np.linspace(hv, -hv, n_lanes)
        points = []
        for k, off in enumerate(offsets):
            ends = (-hu, hu) if k % 2 == 0 else (hu, -hu)
            for end in ends:
                points.append(centre + end * u + off * v)
        return {"lanes": points, "normal": normal, "u": u, "v": v, "centre": centre}

    def _wipe(self, memo_from: dict[str, Any]) -> Callable[..., Any]:
        """Square the sponge to the pane, then guide it by hand along the lanes."""

        def run(obs: Any, state: _PhaseState) -> tuple[Act, bool]:
            memo = state.memo
            if "lanes" not in memo:
                memo.update(lanes=memo_from["lanes"], normal=memo_from["normal"], k=1)
            lanes, normal = memo["lanes"], memo["normal"]
            align = self._align(obs, normal)
            press = np.zeros(3)  # the behavior presses (guarded v_z); the hand only guides
            if memo["k"] >= len(lanes):
                return self._act("plane-move", obs, operator=align, hand=press), True
            square = float(np.linalg.norm(np.cross(obs.ee_rot[:, 2], -normal)))
            if not memo.get("squared") and square > 0.02:
                return self._act("plane-move", obs, operator=align, hand=press), False
            memo["squared"] = True
            target = lanes[memo["k"]]
            error = target - obs.ee_pos
            error = error - np.dot(error, normal) * normal
            if float(np.linalg.norm(error)) < 0.02:
                memo["k"] += 1
            hand = press
            if not self._paused(obs):
                hand = hand + self._drag(obs, obs.ee_pos + error, cap=25.0)
            return self._act("plane-move", obs, operator=align, hand=hand), False

        return run

    def _align(self, obs: Any, normal: np.ndarray) -> np.ndarray:
        """Spacemouse rotation that keeps the tool's z axis into the pane (free rotations)."""
        z = obs.ee_rot[:, 2]
        return np.concatenate((np.zeros(3), 1.5 * np.cross(z, -normal)))

    def _move_back(self, memo_from: dict[str, Any], label: str = "moving-back",
                   distance: float = 0.2) -> Callable[..., Any]:
        """Drag the tool straight away from the pane; ends at ``distance`` from it."""

        def run(obs: Any, state: _PhaseState) -> tuple[Act, bool]:
            normal, centre = memo_from["normal"], memo_from["centre"]
            if "target" not in state.memo:
                off = obs.ee_pos - centre
                state.memo["target"] = obs.ee_pos + (distance - np.dot(off, normal)) * normal
            away = float(np.dot(obs.ee_pos - centre, normal))
            hand = None if self._paused(obs) else self._drag(obs, state.memo["target"])
            return self._act(label, obs, hand=hand, gripper=1.0), away >= distance - 0.02

        return run


class DoorDemonstrator(Demonstrator):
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


class WindowDemonstrator(Demonstrator):
    """Window cleaning: stand-still, force-following, plane-move, moving-back, stand-still."""

    task = "window"

    def plan(self) -> list[_Phase]:
        """Bring the sponge to the pane by hand, wipe it in lanes, pull back, stand still."""
        return [*self._window_phases(),
                _Phase("stand-still", self._stand_still(self.style.still[1]), "rest")]

    def _window_phases(self) -> list[_Phase]:
        """Wait, bring the sponge to the pane, wipe, leave the pane (B1, B2, B5, B6)."""
        approach = self._approach_pane()
        shared: dict[str, Any] = {}  # where the pane was met, for wiping and leaving

        def approach_and_share(obs: Any, state: _PhaseState) -> tuple[Act, bool]:
            act, done = approach(obs, state)
            shared.update(state.memo)
            return act, done

        return [
            _Phase("stand-still", self._stand_still(self.style.still[0], gripper=1.0), "wait"),
            _Phase("force-following", approach_and_share, "reach pane"),
            _Phase("plane-move", self._wipe(shared), "wipe"),
            _Phase("moving-back", self._move_back(shared), "leave pane"),
        ]


class HouseholdDemonstrator(WindowDemonstrator):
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


DEMONSTRATORS: dict[str, type[Demonstrator]] = {
    "door": DoorDemonstrator, "window": WindowDemonstrator, "household": HouseholdDemonstrator,
}


def make_demonstrator(task: str, seed: int = 0) -> Demonstrator:
    """The scripted demonstrator of ``task`` with the style of ``seed``."""
    if task not in DEMONSTRATORS:
        raise UnknownNameError(f"unknown task {task!r}; choose one of: "
                               f"{', '.join(DEMONSTRATORS)}")
    return DEMONSTRATORS[task](seed)
