"""A person teaching MOVE_ARM by dragging the gripper by hand, and the robot's drag law.

    >>> robot = MobileManipulator("table")
    >>> home = robot.reset(seed=0)
    >>> targets = [(home.ee_pos + [0.1, 0.0, -0.06], home.ee_quat)]
    >>> demo = drag_demonstration(robot, targets, seed=0, out=Path("drag.parquet"))
    >>> MoveArm().train(Path("drag.parquet"))          # MOVE_ARM replays the dragged path

The paper (section V-B, "Arm Control"): a force/torque sensor sits between the last link and
the gripper; the arm configuration is used to subtract gravity from its reading, the wrench is
transformed to the base frame, and if force and torque are inside a dead band the arm stands
still, else the Cartesian velocity is proportional to the force and the angular velocity to the
torque. One control step of a drag demonstration::

    obs_i --the person (HandDrag): pull toward the target, twist toward its orientation-->
          hand wrench_i (world frame, about the tool site) = ManipAction.hand_force
    robot.raw_ft() at obs_i --gravity_compensate (tool mass, COM, sensor orientation)-->
          --shift to the tool site, rotate to the world frame (WristSensor)--> measured wrench
          --Admittance: dead bands, v = gain_lin * f, w = gain_ang * tau--> twist_i
    ManipAction(twist_i, gripper, hand_force=wrench_i) --robot.step--> obs_{i+1}

So the recorded twist (``cmd.*``) is the robot's response and the recorded wrench (``wrench.*``,
tool frame) is what the wrist felt of the person's hand. The world frame stands in for the
paper's base frame: it is the frame the whole-body controller takes twists in.

The person (``DragStyle.from_seed``) pulls with a spring saturated at a human hand force, whose
gain wanders slowly, with a 1-3 Hz tremor of a few tenths of a newton; at each target they go a
little past it and back, then pause briefly (and may close or open the gripper there). Later a
real person in a browser will play the hand: only ``HandDrag`` is the script.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from repertoire.demonstration.dataset import Demonstration
from repertoire.demonstration.record_manip import ManipLog, steps_for
from repertoire.demonstration.recorder import Recorder
from repertoire.errors import ParameterError, RepertoireError
from repertoire.world.geometry import quaternion_matrix, unit
from repertoire.world.manipulator.control import (
    admittance_twist,
    gravity_compensate,
    rotation_error,
    saturate,
    shift_wrench,
    wrench_tool_to_world,
)
from repertoire.world.manipulator.observation import ManipAction, ManipObservation

if TYPE_CHECKING:
    from repertoire.world.manipulator.robot import MobileManipulator

log = logging.getLogger(__name__)

LABEL = "drag-arm"  # the label of every row (the kind of demonstration MOVE_ARM asks for)
GRIPPER_SETTLE = 0.8  # [s] the person waits this long for the fingers after a gripper command
NO_OVERSHOOT = 0.03  # [m] a target nearer than this is approached without going past it
STILL_SPEED, STILL_TURN = 0.002, 0.01  # [m/s], [rad/s] below these the person sees the arm rest
#: a target and its orientation: position (3,) [m] and quaternion (4,) w, x, y, z, world frame
Target = tuple[Sequence[float] | np.ndarray, Sequence[float] | np.ndarray]


class DragError(RepertoireError):
    """A dragging person could not bring the tool to a target in the time given."""


@dataclass(frozen=True)
class Admittance:
    """The robot's drag law: radial dead bands, then velocity proportional to the wrench.

    ``control.admittance_twist``: the force and the torque each pass their own radial dead
    band (the paper zeroes all joint speeds when both are inside; here a pure twist also does
    not translate), then ``v = gain_lin * (|f| - band) f/|f|`` and the same for the torque. The
    defaults let a relaxed hand (under 2 N, 0.2 N m) and sensor noise move nothing, and a firm
    20 N pull move the tool at 0.18 m/s.
    """

    dead_band_force: float = 2.0  # [N]
    dead_band_torque: float = 0.2  # [N m]
    gain_lin: float = 0.01  # [m/s per N]
    gain_ang: float = 0.25  # [rad/s per N m]

    def __post_init__(self) -> None:
        for name, value in asdict(self).items():
            if not (math.isfinite(value) and value >= 0):
                raise ParameterError(f"admittance {name} must be a finite number >= 0, got {value}")

    def twist(self, wrench_world: np.ndarray) -> np.ndarray:
        """The tool twist (world frame) that yields to ``wrench_world`` (about the tool site)."""
        return admittance_twist(
            wrench_world,
            self.dead_band_force,
            self.dead_band_torque,
            self.gain_lin,
            self.gain_ang,
        )


class WristSensor:
    """The paper's measured wrench: the raw wrist F/T, tool weight out, in the world frame.

    Reads ``robot.raw_ft()`` (MuJoCo's convention: the wrench the wrist exerts on the tool,
    about the ``ft`` site, in its frame), removes the tool subtree's weight with its mass and
    centre of mass from the model in the current configuration (``control.gravity_compensate``),
    moves it to the tool site and rotates it into the world frame. Callable as a ``HandDrag``
    sensor; it ignores the observation and reads the robot's state, which is the observation's.
    """

    def __init__(self, robot: MobileManipulator) -> None:
        self.robot = robot

    def tool_load(self) -> tuple[float, np.ndarray]:
        """The tool's mass [kg] and centre of mass in the sensor frame [m], from the model."""
        robot = self.robot
        data, body, site = robot.data, robot.scene.ids["tool_body"], robot.scene.ids["ft_site"]
        rot = data.site_xmat[site].reshape(3, 3)
        com = rot.T @ (data.subtree_com[body] - data.site_xpos[site])
        return float(robot.model.body_subtreemass[body]), com

    def __call__(self, obs: ManipObservation | None = None) -> np.ndarray:
        """The gravity-compensated wrench on the tool, world frame, about the tool site."""
        robot = self.robot
        data, ids = robot.data, robot.scene.ids
        site = ids["ft_site"]
        rot = data.site_xmat[site].reshape(3, 3)
        mass, com = self.tool_load()
        g = -float(robot.model.opt.gravity[2])
        external = gravity_compensate(robot.raw_ft(), rot, mass, com, g)
        tool_point = rot.T @ (data.site_xpos[ids["tool_site"]] - data.site_xpos[site])
        return wrench_tool_to_world(shift_wrench(external, np.zeros(3), tool_point), rot)


@dataclass(frozen=True)
class DragStyle:
    """One person's way of dragging the gripper, drawn from a seed (``from_seed``)."""

    stiffness: float = 170.0  # [N/m] the pull per metre still to go
    max_force: float = 24.0  # [N] the hand pulls at most this hard
    min_force: float = 5.5  # [N] at least this while the tool is short of the target
    torsion: float = 5.5  # [N m/rad] the twist per radian still to turn
    max_torque: float = 2.0  # [N m]
    min_torque: float = 0.5  # [N m]
    wander: float = 0.18  # relative std of the slowly wandering pull gain
    wander_time: float = 1.8  # [s] correlation time of that wander
    tremor: float = 0.3  # [N] amplitude of the hand's tremor on each axis
    tremor_torque: float = 0.02  # [N m]
    tremor_hz: float = 2.0  # the tremor's frequency (about 1-3 Hz)
    overshoot: tuple[float, float] = (0.006, 0.013)  # [m] how far past a target the hand aims
    # (the tool stops a few millimetres short of that aim: it goes 2-10 mm past)
    onset: float = 0.12  # [s] time constant of the hand's force building up (muscle lag)
    pause: tuple[float, float] = (0.3, 0.8)  # [s] the pause at each target, the arm at rest
    start_delay: float = 0.4  # [s] before the hand takes the gripper
    reach: float = 0.004  # [m] the tool counts as at the target this close
    reach_angle: float = math.radians(1.5)  # [rad] and turned this close

    def __post_init__(self) -> None:
        if self.max_force < self.min_force or self.max_torque < self.min_torque:
            raise ParameterError(
                "a drag style's max_force and max_torque must not be below min_force and "
                "min_torque; raise the maxima"
            )
        if not (self.reach > 0 and self.reach_angle > 0):
            raise ParameterError("a drag style's reach and reach_angle must be > 0")

    @classmethod
    def from_seed(cls, seed: int) -> DragStyle:
        """A plausible person: every parameter drawn from a seeded generator."""
        rng = np.random.default_rng([int(seed), 5023])
        return cls(
            stiffness=float(rng.uniform(120.0, 220.0)),
            max_force=float(rng.uniform(18.0, 30.0)),
            min_force=float(rng.uniform(5.0, 6.5)),  # also carrying a held object (1-2 N)
            torsion=float(rng.uniform(4.0, 7.0)),
            max_torque=float(rng.uniform(1.5, 2.5)),
            min_torque=float(rng.uniform(0.45, 0.6)),
            wander=float(rng.uniform(0.1, 0.25)),
            wander_time=float(rng.uniform(1.0, 2.5)),
            tremor=float(rng.uniform(0.2, 0.45)),
            tremor_torque=float(rng.uniform(0.01, 0.03)),
            tremor_hz=float(rng.uniform(1.2, 2.8)),
            overshoot=(0.006, float(rng.uniform(0.01, 0.016))),
            onset=float(rng.uniform(0.08, 0.16)),
            pause=(0.3, float(rng.uniform(0.5, 0.9))),
            start_delay=float(rng.uniform(0.2, 0.7)),
        )


class HandDrag:
    """A person dragging the gripper through ``targets``, and the robot yielding to the hand.

    A command source for ``Recorder`` (``reset``, ``__call__``, ``done``). Each target is a
    position (3,) [m] and a quaternion (4,) w, x, y, z (world <- tool, normalised here), in the
    world frame of the layout the recording resets to. ``gripper`` maps a target's index to the
    opening (1 open, 0 closed) the person commands once the tool is there. ``sensor`` gives
    the measured world wrench about the tool site (``WristSensor(robot)``, what
    ``drag_demonstration`` uses); None reads ``obs.wrench_world()``, the simulator's own
    gravity-free wrench. ``style`` fixes the person; None draws it from the seed.

    Seeding (``world.base``): ``reset(seed)`` draws the person and their tremor from ``seed``;
    ``reset()`` keeps the person and goes on drawing.
    """

    spec = "hand-drag"

    def __init__(
        self,
        targets: Sequence[Target],
        seed: int,
        *,
        gripper: Mapping[int, float] | None = None,
        style: DragStyle | None = None,
        admittance: Admittance | None = None,
        sensor: Callable[[ManipObservation], np.ndarray] | None = None,
    ) -> None:
        self.positions, self.quaternions = _check_targets(targets)
        self.rotations = quaternion_matrix(self.quaternions)
        self.gripper_at = _check_gripper(gripper, len(self.positions))
        self.admittance = admittance or Admittance()
        self.sensor = sensor
        self._fixed_style = style
        self._seed(seed)
        self._clear()

    # -- the command source ------------------------------------------------------------------
    @property
    def done(self) -> bool:
        """Whether every target has been reached and its pause is over."""
        return self._index >= len(self.positions)

    @property
    def reached(self) -> int:
        """How many targets the tool has reached so far."""
        return min(len(self.positions), self._index + (self._phase == "pause"))

    @property
    def error(self) -> tuple[float, float]:
        """At the last step: distance [m] and angle [rad] from the tool to its current target."""
        return self._error

    def reset(self, seed: int | None = None) -> None:
        """Start a new run; an integer ``seed`` draws a new person (see the class docstring)."""
        if seed is not None:
            self._seed(seed)
        self._clear()

    def __call__(self, obs: ManipObservation) -> ManipAction:
        """The robot's response to the wrench it measures, and the person's hand for this step."""
        measured = self.sensor(obs) if self.sensor is not None else obs.wrench_world()
        twist = self.admittance.twist(measured)
        hand = self._hand(obs)
        return ManipAction(twist=twist, gripper=self._gripper, hand_force=hand, label=LABEL)

    def describe(self) -> dict[str, Any]:
        """Name, seed, targets, gripper commands, the person and the drag law, for the metadata."""
        return {
            "name": self.spec,
            "seed": self.seed,
            "targets": [
                {"position": p.tolist(), "quaternion": q.tolist()}
                for p, q in zip(self.positions, self.quaternions, strict=True)
            ],
            "gripper": {str(k): v for k, v in self.gripper_at.items()},
            "style": asdict(self.style),
        }

    def params(self) -> dict[str, Any]:
        """Seed and style, JSON-ready."""
        return {"seed": self.seed, "style": asdict(self.style)}

    def behaviors(self) -> dict[str, dict[str, Any]]:
        """The drag law the robot ran, with its parameters, for the metadata."""
        return {
            LABEL: {
                "name": LABEL,
                "law": "admittance: radial dead bands, v = gain_lin f, w = gain_ang tau",
                "params": asdict(self.admittance),
            }
        }

    # -- the person --------------------------------------------------------------------------
    def _seed(self, seed: int) -> None:
        self.seed = int(seed)
        self.style = self._fixed_style or DragStyle.from_seed(self.seed)
        self.rng = np.random.default_rng([self.seed, 8117])
        # each axis trembles near the person's frequency, force axes first, then torque axes
        self._tremor_hz = self.style.tremor_hz * self.rng.uniform(0.9, 1.1, 6)

    def _clear(self) -> None:
        self._index = 0
        self._phase = "start"  # start | past (aiming beyond the target) | back | pause
        self._aim = np.zeros(3)
        self._until = -math.inf
        self._pause = 0.0  # [s] the pause at the target reached, once the arm is at rest
        self._wander = 0.0
        self._phases = self.rng.uniform(0.0, 2 * math.pi, 6)
        self._gripper: float | None = None
        self._error = (math.nan, math.nan)
        self._last = np.zeros(6)  # the hand's wrench at the previous step (zero: hands off)

    def _hand(self, obs: ManipObservation) -> np.ndarray | None:
        """The person's wrench on the tool this step (None: hands off): what they mean to
        apply, built up with the lag of a hand's muscles, and their tremor."""
        wanted = self._intent(obs)
        if wanted is None:
            self._last = np.zeros(6)
            return None
        dt = float(obs.dt)
        self._last = self._last + (wanted - self._last) * (1.0 - math.exp(-dt / self.style.onset))
        return self._last + self._tremor(float(obs.t), dt)

    def _intent(self, obs: ManipObservation) -> np.ndarray | None:
        """The wrench the person means to apply (None: hands off), advancing their plan."""
        t, dt = float(obs.t), float(obs.dt)
        if self.done:
            return None
        target, rot = self.positions[self._index], self.rotations[self._index]
        turn = rotation_error(rot, obs.ee_rot)
        if self._phase == "start":
            if self._until == -math.inf:
                self._until = t + self.style.start_delay
            if t < self._until:
                return None
            self._approach(obs.ee_pos)
        if self._phase == "pause":
            moving = (
                float(np.linalg.norm(obs.ee_twist[:3])) > STILL_SPEED
                or float(np.linalg.norm(obs.ee_twist[3:])) > STILL_TURN
            )
            if moving:  # the pause counts from when the arm has come to rest
                self._until = max(self._until, t + self._pause)
            if t < self._until:
                return None
            self._index += 1
            if self.done:
                log.debug("hand drag done at %.2f s", t)
                return None
            self._approach(obs.ee_pos)
            target, rot = self.positions[self._index], self.rotations[self._index]
            turn = rotation_error(rot, obs.ee_rot)
        if self._phase == "past" and self._gone_past(obs.ee_pos, target):
            self._phase, self._aim = "back", target
        distance, angle = float(np.linalg.norm(target - obs.ee_pos)), float(np.linalg.norm(turn))
        self._error = (distance, angle)
        if self._phase == "back" and distance < self.style.reach and angle < self.style.reach_angle:
            self._arrive(t)
            return None
        return self._pull(obs.ee_pos, turn, dt)

    def _approach(self, pos: np.ndarray) -> None:
        """Head for the current target, aiming a little past it along the way there."""
        target = self.positions[self._index]
        gap = target - pos
        if float(np.linalg.norm(gap)) < NO_OVERSHOOT:
            self._phase, self._aim = "back", target
            return
        past = float(self.rng.uniform(*self.style.overshoot))
        self._phase, self._aim = "past", target + past * unit(gap)

    def _gone_past(self, pos: np.ndarray, target: np.ndarray) -> bool:
        """Whether the tool is at the aim beyond the target, or most of the way past it."""
        beyond = self._aim - target
        length = float(np.linalg.norm(beyond))
        along = float(np.dot(pos - target, beyond)) / max(length, 1e-9)
        return float(np.linalg.norm(self._aim - pos)) < self.style.reach or along > 0.7 * length

    def _arrive(self, t: float) -> None:
        """Let go at the target: a short pause, with the gripper command if there is one."""
        self._pause = float(self.rng.uniform(*self.style.pause))
        command = self.gripper_at.get(self._index)
        if command is not None:
            self._gripper = command
            self._pause += GRIPPER_SETTLE
        self._phase, self._until = "pause", t + self._pause
        log.debug("hand drag reached target %d at %.2f s", self._index, t)

    def _pull(self, pos: np.ndarray, turn: np.ndarray, dt: float) -> np.ndarray:
        """A saturated spring toward the aim and a twist toward the orientation; the gain of
        both wanders slowly (an Ornstein-Uhlenbeck process)."""
        s = self.style
        decay = math.exp(-dt / s.wander_time)
        self._wander = decay * self._wander + s.wander * math.sqrt(1 - decay**2) * float(
            self.rng.normal()
        )
        gain = 1.0 + float(np.clip(self._wander, -0.4, 0.4))
        force = _spring(self._aim - pos, gain * s.stiffness, s.min_force, s.max_force, s.reach)
        torque = _spring(turn, gain * s.torsion, s.min_torque, s.max_torque, s.reach_angle)
        return np.concatenate((force, torque))

    def _tremor(self, t: float, dt: float) -> np.ndarray:
        """The hand's tremor: near the person's frequency on each axis, its phase drifting."""
        self._phases += self.rng.normal(0.0, 1.0, 6) * math.sqrt(dt)
        shake = np.sin(2 * math.pi * self._tremor_hz * t + self._phases)
        shake[:3] *= self.style.tremor
        shake[3:] *= self.style.tremor_torque
        return shake


def _spring(
    error: np.ndarray, stiffness: float, low: float, high: float, near: float
) -> np.ndarray:
    """Pull along ``error``: ``stiffness * |error|``, at least ``low`` (fading in over ``near``
    of the goal, so it never pushes through it), at most ``high``."""
    size = float(np.linalg.norm(error))
    if size < 1e-9:
        return np.zeros(3)
    floor = low * min(1.0, size / (1.25 * near))
    return saturate(unit(error) * max(stiffness * size, floor), high)


def _check_targets(targets: Sequence[Target]) -> tuple[np.ndarray, np.ndarray]:
    """Targets as positions (n, 3) and unit quaternions (n, 4) w first, or ParameterError."""
    if len(targets) == 0:
        raise ParameterError("a drag needs at least one target (position, quaternion w, x, y, z)")
    positions, quaternions = [], []
    for k, target in enumerate(targets):
        try:
            pos, quat = target
            p, q = np.asarray(pos, dtype=float), np.asarray(quat, dtype=float)
        except (TypeError, ValueError):
            p, q = np.zeros(0), np.zeros(0)
        if (
            p.shape != (3,)
            or q.shape != (4,)
            or not (np.isfinite(p).all() and np.isfinite(q).all())
        ):
            raise ParameterError(
                f"drag target {k} must be (position x, y, z, quaternion w, x, y, z) of finite "
                f"numbers; got {' '.join(repr(target).split())}"
            )
        norm = float(np.linalg.norm(q))
        if norm < 0.5:
            raise ParameterError(
                f"drag target {k} has a quaternion of length {norm:.3g}; give a unit quaternion"
            )
        positions.append(p)
        quaternions.append(q / norm)
    return np.array(positions), np.array(quaternions)


def _check_gripper(gripper: Mapping[int, float] | None, count: int) -> dict[int, float]:
    """Gripper commands by target index, or ParameterError."""
    out: dict[int, float] = {}
    for key, value in (gripper or {}).items():
        if not (isinstance(key, int) and 0 <= key < count):
            raise ParameterError(
                f"gripper command at target {key!r}: there are targets 0..{count - 1}; "
                "key the commands by target index"
            )
        if not (isinstance(value, int | float) and math.isfinite(value) and 0 <= value <= 1):
            raise ParameterError(
                f"gripper command {value!r} at target {key} must be in [0, 1] (1 open, 0 closed)"
            )
        out[key] = float(value)
    return out


def drag_demonstration(
    robot: MobileManipulator,
    targets: Sequence[Target],
    *,
    seed: int,
    out: Path | None = None,
    max_seconds: float = 60.0,
    gripper: Mapping[int, float] | None = None,
    style: DragStyle | None = None,
    admittance: Admittance | None = None,
    reset: bool = True,
) -> Demonstration:
    """Record a person dragging the gripper through ``targets``: MOVE_ARM's demonstration.

    The robot is reset to the layout of ``seed`` (give the targets in that layout) and the
    person is drawn from it; with ``reset=False`` the drag starts from where the robot is (a
    person teaching a paused program) and ``seed`` only draws the person. The robot measures
    the hand through its wrist sensor (``WristSensor``) and yields by the drag law
    (``Admittance``). With ``out`` the parquet is written atomically. Raises DragError when a
    target is not reached in ``max_seconds``.
    """
    source = HandDrag(
        targets,
        seed,
        gripper=gripper,
        style=style,
        admittance=admittance,
        sensor=WristSensor(robot),
    )
    run = Recorder(robot, ManipLog()).record(
        source, steps=steps_for(robot, max_seconds), seed=seed, reset=reset
    )
    if not source.done:
        distance, angle = source.error
        raise DragError(
            f"the person could not drag the tool to target {source.reached + 1} of "
            f"{len(source.positions)} within {max_seconds:g} s (still {distance * 100:.1f} cm "
            f"and {math.degrees(angle):.1f} deg off); allow more time (max_seconds) or choose "
            "a target the arm can reach"
        )
    demo = run.demonstration
    if out is not None:
        demo.write(out)
    log.info("dragged through %d targets in %.1f s", len(source.positions), run.seconds)
    return demo
