"""Constraint-based manipulator behaviors and their fusion with the operator's twist.

    >>> b = make_behavior("turning", torque=1.5)
    >>> b.describe()      # {'frame': 'tool', 'formula': 't_z,ee = const, v_z,ee = 0',
    ...                   #  'vz': 'velocity 0', 'tz': 'force 1.5'}
    >>> fuse(b, operator_twist, obs)      # (6,) world-frame tool twist for MobileManipulator.step

Each behavior of the mobile-manipulation paper (*Behavior-based task learning by demonstration
for mobile manipulators*, "Door opening" and "Window cleaning") constrains some axes of one frame,
the world frame {w} or the tool frame {ee}, to a velocity or a force set point; every other axis
is free and takes the operator's 6-D twist (the spacemouse). This is the constraint-based
behavior fusion mechanism (CBFM) in its simplest form: one active behavior plus the operator.

Axes, in order: x, y, z (linear: velocity v, force f), rx, ry, rz (angular: rate omega, torque t).

Sign conventions (all SI, right-handed):

- The operator twist and the fused twist are the tool's twist in the **world** frame
  ``(vx, vy, vz, wx, wy, wz)``, the tool point's linear velocity and the angular velocity.
- The measured wrench ``obs.wrench`` is in the **tool** frame and is the force and torque the
  environment (or a hand) exerts **on** the tool, gravity compensated.
- A force set point is the force (torque) the tool exerts **on** the environment. In
  equilibrium the environment pushes back with the opposite wrench, so the admittance law is
  ``v_i = gain * deadband(w_i + s_i)``: zero when ``w_i = -s_i``, moving along a hand's push when
  ``s_i = 0`` (force following), backing off when the contact pushes harder than asked.
- The tool frame's z axis points out of the gripper toward the object (the approach axis);
  ``obs.ee_rot`` maps tool-frame vectors into the world frame.

The behaviors and their constraints (paper notation; everything not listed is free):

==================  =====  =====================================================================
behavior            frame  constraints
==================  =====  =====================================================================
stand-still (B1)    {w}    v_x = v_y = v_z = 0, omega_x = omega_y = omega_z = 0
force-following     {w}    f_x = f_y = f_z = 0, omega_x = omega_y = omega_z = 0
(B2)
turning (B3)        {ee}   t_z = const (``torque``), v_z = 0
pulling (B4)        {ee}   f_z = const (``force``), omega_x = 0
plane-move (B5)     {ee}   v_z = const (``speed``), f_x = f_y = 0; the z motion is guarded:
                           it stops once the tool presses ``press_limit`` (see below)
moving-back (B6)    {w}    identical to force-following (the paper says so); its own label
==================  =====  =====================================================================

A velocity axis may carry a force guard ``limit`` L (only plane-move uses one): its velocity is
``sign(s) * min(|s|, guard_gain * (sign(s) * w_i + L))``, the set speed in free space, zero when
the tool presses L against a surface, backing off beyond. Without it, v_z = const into a rigid
pane winds the stiff arm servos up to hundreds of newtons within a second; with ``speed`` = 0 the
sponge loses the pane as soon as the tool rotates. This is our reading of the paper's "v_z,ee =
const" for wiping: a constant approach speed that a contact force ends.

Framework functions (not overridden): ``fuse``, ``make_behavior``, ``behavior_names``.
User hook, written by each behavior: ``constraints()``.
"""

from __future__ import annotations

import abc
import dataclasses
import functools
import math
from dataclasses import dataclass
from typing import Any, ClassVar, Literal, Protocol

import numpy as np

from repertoire.errors import ParameterError, UnknownNameError

Frame = Literal["world", "tool"]
Kind = Literal["free", "velocity", "force"]

#: Axis names of a twist and of a wrench, in the order of the 6-vectors.
TWIST_AXES = ("vx", "vy", "vz", "wx", "wy", "wz")
WRENCH_AXES = ("fx", "fy", "fz", "tx", "ty", "tz")

_REGISTRY: dict[str, type[ConstraintBehavior]] = {}


class PoseObservation(Protocol):
    """What fusion reads from an observation: the tool orientation and the wrist wrench."""

    @property
    def ee_rot(self) -> np.ndarray:
        """(3, 3) world <- tool."""
        ...

    @property
    def wrench(self) -> np.ndarray:
        """(6,) wrench on the tool, tool frame."""
        ...


@dataclass(frozen=True)
class Axis:
    """One axis of a behavior: free (operator), a velocity set point or a force set point."""

    kind: Kind = "free"
    value: float = 0.0  # [m/s, rad/s] for velocity; [N, N m] exerted by the tool for force
    limit: float = math.inf  # velocity axes: stop pushing once the tool exerts this [N, N m]

    def __str__(self) -> str:
        if self.kind == "free":
            return "free"
        guard = f" until {self.limit:g}" if math.isfinite(self.limit) else ""
        return f"{self.kind} {self.value:g}{guard}"


FREE = Axis()


def velocity(value: float = 0.0, limit: float = math.inf) -> Axis:
    """A velocity (or angular rate) set point on one axis, optionally guarded by a force limit."""
    return Axis("velocity", float(value), float(limit))


def force(value: float = 0.0) -> Axis:
    """A force (or torque) set point on one axis: what the tool exerts on the environment."""
    return Axis("force", float(value))


@dataclass(frozen=True)
class ConstraintBehavior(abc.ABC):
    """A behavior: per-axis constraints in one frame, and the admittance gains of force axes."""

    name: ClassVar[str] = ""
    frame: ClassVar[Frame] = "world"
    formula: ClassVar[str] = ""  # the paper's constraint, for metadata and reports

    force_gain: float = 0.005  # [m/s per N] admittance of force axes (stable on stiff contact)
    torque_gain: float = 0.15  # [rad/s per N m] admittance of torque axes
    force_dead_band: float = 2.0  # [N] force errors below this move nothing (sensor noise)
    torque_dead_band: float = 0.15  # [N m]
    max_speed: float = 0.3  # [m/s] limit of a force axis' velocity
    max_rate: float = 1.0  # [rad/s] limit of a torque axis' angular rate
    guard_gain: float = 0.0015  # [m/s per N] back-off of a guarded velocity axis in contact

    def __init_subclass__(cls, **kwargs: object) -> None:
        super().__init_subclass__(**kwargs)
        if cls.name:
            _REGISTRY[cls.name] = cls

    def __post_init__(self) -> None:
        for field in (
            "force_gain",
            "torque_gain",
            "force_dead_band",
            "torque_dead_band",
            "max_speed",
            "max_rate",
            "guard_gain",
        ):
            value = getattr(self, field)
            if not (np.isfinite(value) and value >= 0):
                raise ParameterError(
                    f"behavior {self.name!r}: {field} must be a finite number >= 0, got {value!r}"
                )

    # -- user hook ---------------------------------------------------------------------------
    @abc.abstractmethod
    def constraints(self) -> tuple[Axis, Axis, Axis, Axis, Axis, Axis]:
        """The six axes x, y, z, rx, ry, rz of ``frame``: free, velocity or force set points."""

    # -- framework ---------------------------------------------------------------------------
    def params(self) -> dict[str, float]:
        """The behavior's parameters as a JSON-ready dict."""
        return dataclasses.asdict(self)

    def describe(self) -> dict[str, Any]:
        """Frame, formula and the constrained axes, for metadata (free axes are left out)."""
        axes = {}
        for i, axis in enumerate(self.constraints()):
            if axis.kind != "free":
                axes[(TWIST_AXES if axis.kind == "velocity" else WRENCH_AXES)[i]] = str(axis)
        return {"frame": self.frame, "formula": self.formula, **axes}

    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Masks of velocity and force axes, their set points and the guards, as (6,) arrays."""
        axes = self.constraints()
        vel = np.array([a.kind == "velocity" for a in axes])
        frc = np.array([a.kind == "force" for a in axes])
        values = np.array([a.value for a in axes], dtype=float)
        limits = np.array([a.limit if a.kind == "velocity" else math.inf for a in axes])
        return vel, frc, np.where(vel, values, 0.0), np.where(frc, values, 0.0), limits


def axis_dead_band(error: np.ndarray, band: np.ndarray) -> np.ndarray:
    """Shrink each axis of ``error`` toward zero by its ``band``; zero inside the band.

    Per axis, as the admittance of each force axis needs (a radial band that keeps a vector's
    direction is ``world.manipulator.control.radial_dead_band``).
    """
    return np.sign(error) * np.maximum(np.abs(error) - band, 0.0)


@functools.lru_cache(maxsize=256)
def _compiled(behavior: ConstraintBehavior) -> tuple[np.ndarray, ...]:
    """The behavior's per-axis masks, set points, gains, bands and limits, computed once."""
    vel, frc, v_set, f_set, guard = behavior.arrays()
    b = behavior
    gain = np.array([b.force_gain] * 3 + [b.torque_gain] * 3)
    band = np.array([b.force_dead_band] * 3 + [b.torque_dead_band] * 3)
    limit = np.array([b.max_speed] * 3 + [b.max_rate] * 3)
    guarded = np.isfinite(guard)
    sign = np.where(v_set >= 0, 1.0, -1.0)
    return vel, frc, v_set, f_set, gain, band, limit, guarded, np.where(guarded, guard, 0.0), sign


def fuse(
    behavior: ConstraintBehavior, operator_twist: np.ndarray, obs: PoseObservation
) -> np.ndarray:
    """The world-frame tool twist: set points on constrained axes, the operator on free ones."""
    operator_twist = np.asarray(operator_twist, dtype=float)
    if operator_twist.shape != (6,) or not np.isfinite(operator_twist).all():
        raise ParameterError(
            f"the operator twist must be 6 finite numbers (vx, vy, vz, wx, wy, "
            f"wz), got {operator_twist!r}"
        )
    vel, frc, v_set, f_set, gain, band, limit, guarded, guard, sign = _compiled(behavior)
    tool_rot = np.asarray(obs.ee_rot, dtype=float)
    wrench = np.asarray(obs.wrench, dtype=float)
    wrench = np.where(np.isfinite(wrench), wrench, 0.0)  # a glitched reading moves nothing
    if behavior.frame == "tool":
        rot = tool_rot
        operator = (rot.T @ operator_twist.reshape(2, 3).T).T.ravel()
    else:
        rot = None
        wrench = (tool_rot @ wrench.reshape(2, 3).T).T.ravel()
        operator = operator_twist
    error = wrench + f_set
    admittance = np.clip(gain * axis_dead_band(error, band), -limit, limit)
    if guarded.any():  # a guarded move: the set speed, but never push harder than the limit
        backoff = behavior.guard_gain * (sign * wrench + guard)
        v_set = np.where(guarded, sign * np.minimum(np.abs(v_set), backoff), v_set)
    local = np.where(vel, v_set, np.where(frc, admittance, operator))
    return local if rot is None else (rot @ local.reshape(2, 3).T).T.ravel()


# -- the six behaviors of the paper ----------------------------------------------------------
@dataclass(frozen=True)
class StandStill(ConstraintBehavior):
    """B1: hold the tool still in the world, whatever the operator or a hand does."""

    name: ClassVar[str] = "stand-still"
    frame: ClassVar[Frame] = "world"
    formula: ClassVar[str] = "v_x,w = v_y,w = v_z,w = 0, omega_x,w = omega_y,w = omega_z,w = 0"

    def constraints(self) -> tuple[Axis, Axis, Axis, Axis, Axis, Axis]:
        """All six world axes at zero velocity."""
        return (velocity(),) * 6


@dataclass(frozen=True)
class ForceFollowing(ConstraintBehavior):
    """B2: the tool follows the force a hand applies, without rotating (guiding by hand)."""

    name: ClassVar[str] = "force-following"
    frame: ClassVar[Frame] = "world"
    formula: ClassVar[str] = "f_x,w = f_y,w = f_z,w = 0, omega_x,w = omega_y,w = omega_z,w = 0"

    def constraints(self) -> tuple[Axis, Axis, Axis, Axis, Axis, Axis]:
        """Zero-force admittance on the world's linear axes, zero rate on its angular axes."""
        return (force(), force(), force(), velocity(), velocity(), velocity())


@dataclass(frozen=True)
class Turning(ConstraintBehavior):
    """B3: twist about the tool's z axis with a constant torque (a door handle), not along it."""

    name: ClassVar[str] = "turning"
    frame: ClassVar[Frame] = "tool"
    formula: ClassVar[str] = "t_z,ee = const, v_z,ee = 0"

    torque: float = 1.5  # [N m] exerted by the tool about its z axis (sign: right-handed about z)

    def constraints(self) -> tuple[Axis, Axis, Axis, Axis, Axis, Axis]:
        """Torque set point about tool z, zero velocity along tool z, the rest free."""
        return (FREE, FREE, velocity(), FREE, FREE, force(self.torque))


@dataclass(frozen=True)
class Pulling(ConstraintBehavior):
    """B4: pull (or push) along the tool's z axis with a constant force, without rolling."""

    name: ClassVar[str] = "pulling"
    frame: ClassVar[Frame] = "tool"
    formula: ClassVar[str] = "f_z,ee = const, omega_x,ee = 0"

    force: float = -15.0  # [N] exerted by the tool along its z axis; negative pulls it back

    def constraints(self) -> tuple[Axis, Axis, Axis, Axis, Axis, Axis]:
        """Force set point along tool z, zero rate about tool x, the rest free."""
        return (FREE, FREE, force(self.force), velocity(), FREE, FREE)


@dataclass(frozen=True)
class PlaneMove(ConstraintBehavior):
    """B5: move in the tool's x-y plane where a hand guides it, at a set speed along tool z."""

    name: ClassVar[str] = "plane-move"
    frame: ClassVar[Frame] = "tool"
    formula: ClassVar[str] = "v_z,ee = const, f_x,ee = f_y,ee = 0"

    speed: float = 0.01  # [m/s] along tool z (toward the surface); 0 keeps the distance
    press_limit: float = 15.0  # [N] the tool z motion stops once it presses this hard (inf: never)

    def constraints(self) -> tuple[Axis, Axis, Axis, Axis, Axis, Axis]:
        """Zero-force admittance on tool x and y, a guarded speed along tool z, rest free."""
        return (force(), force(), velocity(self.speed, self.press_limit), FREE, FREE, FREE)


@dataclass(frozen=True)
class MovingBack(ForceFollowing):
    """B6: identical to force-following (the paper's words), labelled apart: leaving a surface."""

    name: ClassVar[str] = "moving-back"
    formula: ClassVar[str] = "as force-following: f_x,w = f_y,w = f_z,w = 0, omega_w = 0"


#: The paper's behavior sequences of each demonstrated task.
SEQUENCES: dict[str, tuple[str, ...]] = {
    "door": ("stand-still", "force-following", "turning", "pulling", "stand-still"),
    "window": ("stand-still", "force-following", "plane-move", "moving-back", "stand-still"),
    "household": (
        "stand-still",
        "force-following",
        "plane-move",
        "moving-back",
        "force-following",
        "turning",
        "pulling",
        "stand-still",
    ),
}


def behavior_names() -> list[str]:
    """Names of every registered behavior, in registration order (B1..B6 first)."""
    return list(_REGISTRY)


def make_behavior(name: str, **params: float) -> ConstraintBehavior:
    """Build the behavior called ``name`` with ``params`` overriding its defaults."""
    if name not in _REGISTRY:
        raise UnknownNameError(
            f"unknown behavior {name!r}; choose one of: {', '.join(behavior_names())}"
        )
    cls = _REGISTRY[name]
    fields = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(params) - fields)
    if unknown:
        raise ParameterError(
            f"behavior {name!r} has no parameter {unknown[0]!r}; its "
            f"parameters are: {', '.join(sorted(fields))}"
        )
    return cls(**params)
