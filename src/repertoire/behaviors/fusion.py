"""Linear behavior fusion (paper eq. 1) with weights per precondition context, and its file.

A ``FusionPolicy`` evaluates every primitive of its repertoire, takes the set of active ones as
the context, looks up that context's weights and sums the weighted votes; its ``Controller``
turns the fused direction into a velocity command. Policies save to and load from JSON, so a
policy file alone (primitives, their parameters, the weights) can drive a robot.

    >>> from repertoire.behaviors.fusion import FusionPolicy, hand_tuned_policy
    >>> policy = hand_tuned_policy()
    >>> path = policy.save("policy.json")
    >>> FusionPolicy.load(path).default["attract"]
    1.5
    >>> policy(obs)                  # Command(v=..., omega=...) for one simulator observation

The policy file (``repertoire.fusion-policy/1``)::

    {"format": "repertoire.fusion-policy/1",
     "primitives": [{"name": "avoid", "params": {"distance": 1.0}}, {"name": "attract"}],
     "contexts": [{"active": ["avoid", "attract"], "weights": {"avoid": 1.0, "attract": 2.0},
                   "votes": {"avoid": {"bearing_deg": 170.0, "half_width_deg": 35.0}}}],
     "default": {"weights": {"avoid": 1.0, "attract": 1.5}},
     "coverage": {"margin_deg": 20.0},
     "controller": {"speed": 0.4}, "metadata": {"learned_by": "..."}, "provenance": {...}}

"votes" (optional) is a context's coverage: the cone of vote bearings its weights were learned
on; with "coverage", a row whose vote leaves its cone by more than the margin is fused with the
default weights (``FusionPolicy``).

Votes and velocities meet in exactly one place, ``vector_to_command`` and its inverse
``command_vector``; everything else works with vectors in the robot frame: votes whose length in
[0, 1] is the strength of a primitive's field (navigation.py), the fused sum, and the
demonstrated command as a unit direction. Between fusion and motors sits one reflex layer
(``Controller.reflex``) that vetoes motion into what the sensors see.
"""

from __future__ import annotations

import dataclasses
import itertools
import json
import logging
import math
import numbers
import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from repertoire.behaviors.primitive import Primitive, make, names
from repertoire.errors import ParameterError, PolicyError, UnknownNameError
from repertoire.files import provenance, write_text
from repertoire.world.observation import Command, Observation

logger = logging.getLogger(__name__)

FORMAT = "repertoire.fusion-policy/1"
HEADING_GAIN = 1.5  # [1/s] turn rate per radian of heading error
_ZERO = 1e-9  # vectors shorter than this have no direction


# -- votes <-> velocities -------------------------------------------------------------------------
def vector_to_command(
    vector: np.ndarray, *, speed: float, heading_gain: float = HEADING_GAIN, omega_max: float
) -> Command:
    """Turn a fused direction into (v, omega): steer onto it, drive only when roughly facing it.

    phi = atan2(y, x); omega = clip(heading_gain * phi, -omega_max, omega_max);
    v = speed * max(0, cos phi). Only the direction counts (the paper normalises the fused
    vector, eq. 8; the votes' lengths have already shaped that direction); a (near) zero vector
    gives Command(0, 0). Inverse of ``command_vector`` in direction for
    |phi| <= omega_max / heading_gain.
    """
    x, y = float(vector[0]), float(vector[1])
    if math.hypot(x, y) < _ZERO:
        return Command(0.0, 0.0)
    phi = math.atan2(y, x)
    omega = min(max(heading_gain * phi, -omega_max), omega_max)
    return Command(speed * max(0.0, math.cos(phi)), omega)


def command_vector(command: Command, heading_gain: float = HEADING_GAIN) -> np.ndarray:
    """A demonstrated command in the voting convention: the unit direction it steers toward.

    phi = clip(omega / heading_gain, -pi, pi); returns (cos phi, sin phi). Unit length, because
    the paper compares directions only; a stopped robot (omega = 0) reads as straight ahead.
    """
    phi = min(max(command.omega / heading_gain, -math.pi), math.pi)
    return np.array([math.cos(phi), math.sin(phi)])


@dataclass
class Controller:
    """Turns fused votes into velocity commands, with a reflex layer between fusion and motors.

    The fused vector gives the wanted command (``vector_to_command``), slowed down near walls
    ahead (``slowdown``). The reflex (``reflex``) then checks it against the obstacles the robot
    sees now (laser hits, and sonar echoes spread over each beam's cone where the laser does not
    look, robot frame): it follows the commanded arc for ``horizon`` seconds with the robot's
    footprint (``length`` x ``width``) and never lets that footprint come nearer than
    ``margin`` to a seen point, nor nearer than it already is. A blocked command is slowed
    down; if no forward speed is safe the robot turns in place toward the fused direction, or,
    when that way is shut too, toward the free heading nearest to it, so it frees itself
    instead of pushing against a wall. ``horizon`` = 0 switches the reflex off. The learned
    weights never see the reflex: it only vetoes, it does not steer where the way is clear.
    """

    speed: float = 0.4  # [m/s] cruise speed when facing the fused direction
    heading_gain: float = HEADING_GAIN  # [1/s] omega per radian of heading error
    omega_max: float = 5.24  # [rad/s] turn-rate limit (Pioneer 3DX: 300 deg/s)
    slow_distance: float = 0.6  # [m] laser range ahead below which v is scaled down
    slow_floor: float = 0.2  # smallest speed factor when slowing, so the robot still creeps
    front_angle: float = math.pi / 3  # [rad] beams with |angle| below this look "ahead"
    horizon: float = 1.0  # [s] of the commanded arc the reflex checks; 0 turns it off
    margin: float = 0.05  # [m] clearance the reflex keeps between footprint and seen points
    length: float = 0.455  # [m] footprint along x, centred on the robot (Pioneer 3DX)
    width: float = 0.381  # [m] footprint along y, centred on the robot (Pioneer 3DX)

    def __post_init__(self) -> None:
        for name, value in dataclasses.asdict(self).items():
            if not _is_number(value) or not math.isfinite(value) or value < 0:
                raise ParameterError(
                    f"controller {name} must be a finite number >= 0, got {value!r}"
                )
        if self.heading_gain <= 0:
            raise ParameterError(f"controller heading_gain must be > 0, got {self.heading_gain!r}")
        if self.slow_floor > 1:
            raise ParameterError(
                f"controller slow_floor must be in [0, 1], got {self.slow_floor!r}"
            )

    def slowdown(self, obs: Observation) -> float:
        """Speed factor: nearest laser range ahead / slow_distance, clipped to [slow_floor, 1]."""
        ahead = (np.abs(obs.laser_angles) < self.front_angle) & (obs.laser < obs.laser_max_range)
        if self.slow_distance <= 0 or not np.any(ahead):
            return 1.0
        nearest = float(np.min(obs.laser[ahead]))
        return min(max(nearest / self.slow_distance, self.slow_floor), 1.0)

    def command(self, vector: np.ndarray, obs: Observation) -> Command:
        """The velocity command for the fused ``vector`` in the situation ``obs``."""
        command = vector_to_command(
            vector, speed=self.speed, heading_gain=self.heading_gain, omega_max=self.omega_max
        )
        wanted = Command(command.v * self.slowdown(obs), command.omega)
        if self.horizon <= 0 or math.hypot(float(vector[0]), float(vector[1])) < _ZERO:
            return wanted
        return self.reflex(wanted, obs)

    # -- the reflex layer ------------------------------------------------------------------------
    def reflex(self, wanted: Command, obs: Observation) -> Command:
        """``wanted`` if its arc is clear, else the nearest safe command (see the class doc).

        In order: ``wanted``; the same turn rate at 1/2, 1/4 and 1/10 of the speed; turning in
        place toward the free heading (straight path free for 1.5 footprint lengths) nearest
        the fused direction, which is the fused direction itself when that way is open, or,
        when that heading is straight ahead, driving straight on at the first safe speed of
        1, 1/2, 1/4 and 1/10 of cruise, so a blocked turn does not slow the robot to a crawl;
        the opposite turn; backing up slowly; standing still.
        """
        points = _seen_points(obs)
        if not len(points):
            return wanted
        floor = min(self.margin, self._clearance(points, np.zeros((1, 3)))[0]) - 1e-3

        def safe(v: float, omega: float) -> bool:
            return bool(self._clearance(points, self._arc(v, omega)).min() >= floor)

        if wanted.v > 0:
            for scale in (1.0, 0.5, 0.25, 0.1):
                if safe(wanted.v * scale, wanted.omega):
                    return Command(wanted.v * scale, wanted.omega)
        elif safe(wanted.v, wanted.omega):
            return wanted
        phi = wanted.omega / self.heading_gain
        free = self._free_headings(points)
        if free.size:
            target = float(free[np.argmin(np.abs(_wrap_angle(free - phi)))])
            omega = min(max(self.heading_gain * target, -self.omega_max), self.omega_max)
            if abs(target) < 0.05:
                for scale in (1.0, 0.5, 0.25, 0.1):
                    if safe(scale * self.speed, omega):
                        return Command(scale * self.speed, omega)
            for turn in (omega, -omega):
                if abs(turn) > 0 and safe(0.0, turn):
                    return Command(0.0, turn)
        if safe(-0.1 * self.speed, 0.0):
            return Command(-0.1 * self.speed, 0.0)
        return Command(0.0, 0.0)

    def _arc(self, v: float, omega: float, samples: int = 8) -> np.ndarray:
        """Poses (samples, 3) along the unicycle arc (v, omega) over the horizon, robot frame.

        A turn in place is followed for at most 0.5 rad, since the reflex looks again next step.
        """
        horizon = self.horizon
        if abs(v) < 1e-9 and abs(omega) > 1e-9:
            horizon = min(horizon, 0.5 / abs(omega))
        t = horizon * np.arange(1, samples + 1) / samples
        theta = omega * t
        if abs(omega) < 1e-9:
            x, y = v * t, np.zeros_like(t)
        else:
            x, y = v / omega * np.sin(theta), v / omega * (1.0 - np.cos(theta))
        return np.column_stack((x, y, theta))

    def _clearance(self, points: np.ndarray, poses: np.ndarray) -> np.ndarray:
        """Per pose (S,), the smallest signed distance from the footprint to any point [m]."""
        dx = points[None, :, 0] - poses[:, 0:1]
        dy = points[None, :, 1] - poses[:, 1:2]
        c, s = np.cos(poses[:, 2:3]), np.sin(poses[:, 2:3])
        qx = np.abs(c * dx + s * dy) - self.length / 2
        qy = np.abs(c * dy - s * dx) - self.width / 2
        outside = np.hypot(np.maximum(qx, 0.0), np.maximum(qy, 0.0))
        inside = np.minimum(np.maximum(qx, qy), 0.0)
        return (outside + inside).min(axis=1)

    def _free_headings(self, points: np.ndarray) -> np.ndarray:
        """Headings (every 10 deg around) whose straight path is free for one footprint length."""
        headings = np.radians(np.arange(-180.0, 180.0, 10.0))
        c, s = np.cos(headings), np.sin(headings)
        along = points[:, :1] * c + points[:, 1:] * s
        across = points[:, 1:] * c - points[:, :1] * s
        band = (along > 0.0) & (np.abs(across) < self.width / 2 + self.margin)
        free = np.where(band, along, np.inf).min(axis=0, initial=np.inf)
        return headings[free >= 1.5 * self.length + self.margin]


def _seen_points(obs: Observation, samples: int = 5) -> np.ndarray:
    """Laser hits and sonar echoes (readings below max range), robot frame (P, 2).

    A sonar reports the nearest echo anywhere in its beam, so where the laser does not look
    (beside and behind the robot) each echo is spread over its cone, ``samples`` points per
    sonar. Inside the laser's view the echo stays on the beam's axis: the laser already shows
    the walls there exactly, and a cone spread along a grazed wall would put echoes inside it.
    """
    laser = obs.laser_points()[obs.laser < obs.laser_max_range]
    heard = obs.sonar < obs.sonar_max_range
    cones = obs.sonar_cone_points(samples).reshape(-1, samples, 2)[heard]
    offset = cones - obs.laser_origin
    bearing = np.arctan2(offset[..., 1], offset[..., 0])
    in_view = (bearing >= obs.laser_angles.min()) & (bearing <= obs.laser_angles.max())
    in_view[:, samples // 2] = False  # the axis point always stays
    return np.vstack((laser, cones[~in_view]))


def _wrap_angle(angle: np.ndarray) -> np.ndarray:
    """Angles wrapped to (-pi, pi]."""
    return np.pi - np.mod(np.pi - angle, 2 * np.pi)


# -- the policy --------------------------------------------------------------------------------
@dataclass
class FusionPolicy:
    """Weights per precondition context over a repertoire of primitives (paper eq. 1).

    A context is the set of names of the active primitives. Its weights come from ``contexts``
    when listed there, else from ``default``; either way a primitive missing from the weight
    dict weighs 0 and an inactive primitive always weighs 0.

    A listed context may also carry ``coverage``: per primitive, the bearing (rad, robot frame)
    at the centre of the votes its demonstration showed and the half width of that cone. With a
    ``coverage_margin``, a row whose vote of such a primitive points more than half width +
    margin off the centre gets the default weights instead: a context's weights are fitted only
    on the vote directions it was shown, and a context (a set of active primitives) can come up
    where its votes point quite differently, as at a junction past the corner, where the wall
    spring that pulled sideways all through the demonstration points ahead at the far wall.
    """

    primitives: list[Primitive]  # the repertoire, in order; names must be unique
    contexts: dict[frozenset[str], dict[str, float]] = field(default_factory=dict)
    default: dict[str, float] = field(default_factory=dict)  # weights of unlisted contexts
    controller: Controller = field(default_factory=Controller)
    metadata: dict[str, Any] = field(default_factory=dict)  # free-form, e.g. how it was learned
    # context -> primitive -> (centre bearing, half width) [rad] of the demonstrated votes
    coverage: dict[frozenset[str], dict[str, tuple[float, float]]] = field(default_factory=dict)
    coverage_margin: float | None = None  # [rad] beyond the cone: default weights; None: off

    def __post_init__(self) -> None:
        self.primitives = list(self.primitives)
        if not self.primitives:
            raise PolicyError('the policy has no primitives; list at least one under "primitives"')
        seen = [p.name for p in self.primitives]
        for name in seen:
            if seen.count(name) > 1:
                raise PolicyError(
                    f"primitive {name!r} appears twice; weights are keyed by name, so keep one"
                )
        self.contexts = {
            frozenset(active): self._checked(
                weights, f"context [{', '.join(sorted(active))}]", active
            )
            for active, weights in self.contexts.items()
        }
        self.default = self._checked(self.default, "the default weights", None)
        if self.coverage_margin is not None and not (
                _is_number(self.coverage_margin) and 0.0 <= self.coverage_margin <= math.pi):
            raise PolicyError(f"coverage margin {self.coverage_margin!r} must be in [0, pi] rad "
                              "(or None to use every context's weights wherever it comes up)")
        self.coverage = {frozenset(c): self._checked_cones(frozenset(c), cones)
                         for c, cones in self.coverage.items()}

    def _checked(
        self, weights: Mapping[str, Any], where: str, active: Iterable[str] | None
    ) -> dict[str, float]:
        """``weights`` as floats after checking every name is a primitive and every value finite."""
        known = self.names
        for name in list(active or ()) + list(weights):
            if name not in known:
                raise PolicyError(
                    f"{where}: {name!r} is not one of the policy's primitives "
                    f'({", ".join(known)}); add it to "primitives" or remove it from {where}'
                )
        checked = {}
        for name, value in weights.items():
            if not _is_number(value) or not math.isfinite(value):
                raise PolicyError(
                    f"{where}: the weight of {name!r} is {value!r}; use a finite number such as 1.0"
                )
            checked[name] = float(value)
        return checked

    def _checked_cones(self, context: frozenset[str],
                       cones: Mapping[str, Any]) -> dict[str, tuple[float, float]]:
        """``cones`` of ``context`` as (centre, half width) floats, each checked."""
        where = f"coverage of context [{', '.join(sorted(context))}]"
        if context not in self.contexts:
            raise PolicyError(f"{where}: the context has no weights; list it under contexts or "
                              "drop its coverage")
        checked = {}
        for name, cone in cones.items():
            if name not in context:
                raise PolicyError(f"{where}: {name!r} is not active in the context; remove it")
            centre, half = cone if isinstance(cone, (list, tuple)) and len(cone) == 2 else (
                None, None)
            if not (_is_number(centre) and _is_number(half) and math.isfinite(centre)
                    and 0.0 <= half <= math.pi):
                raise PolicyError(f"{where}: {name!r} needs a finite centre bearing and a half "
                                  f"width in [0, 180] deg, got {cone!r}")
            checked[name] = (float(centre), float(half))
        return checked

    @property
    def names(self) -> list[str]:
        """Names of the primitives, in repertoire order."""
        return [p.name for p in self.primitives]

    @classmethod
    def uniform(cls, primitive_names: Iterable[str], weight: float = 1.0) -> FusionPolicy:
        """A policy over default-parameter primitives, all with the same default weight."""
        primitives = [make(name) for name in primitive_names]
        return cls(primitives, default={p.name: weight for p in primitives})

    # -- fusion --------------------------------------------------------------------------------
    def evaluate(self, obs: Observation) -> tuple[np.ndarray, np.ndarray]:
        """Preconditions (N,) bool and votes (N, 2) of every primitive, in repertoire order."""
        results = [p.evaluate(obs) for p in self.primitives]
        active = np.array([ok for ok, _ in results], dtype=bool)
        votes = np.array([vote for _, vote in results], dtype=float).reshape(len(results), 2)
        return active, votes

    def context(self, active: Sequence[bool] | np.ndarray) -> frozenset[str]:
        """The context of a precondition vector: the names of the active primitives."""
        return frozenset(name for name, on in zip(self.names, active, strict=True) if on)

    def weights_for(self, context: Iterable[str]) -> np.ndarray:
        """Weights (N,) in ``context``: its listed weights, else the default, 0 when inactive."""
        context = frozenset(context)
        weights = self.contexts.get(context, self.default)
        return np.array([weights.get(name, 0.0) if name in context else 0.0 for name in self.names])

    def weights_table(self, active: np.ndarray, votes: np.ndarray) -> np.ndarray:
        """Weights (T, N) of T rows of preconditions (T, N) and votes (T, N, 2).

        Each row gets its context's weights (``weights_for``), or the default ones where a
        vote leaves its context's coverage cone by more than ``coverage_margin``.
        """
        active = np.asarray(active, dtype=bool).reshape(-1, len(self.names))
        votes = np.asarray(votes, dtype=float).reshape(len(active), len(self.names), 2)
        table = np.zeros(active.shape)
        keys, which = np.unique(active, axis=0, return_inverse=True)
        which = which.reshape(-1)
        for k, key in enumerate(keys):
            rows = np.flatnonzero(which == k)
            context = self.context(key)
            table[rows] = self.weights_for(context)
            outside = self._outside(context, votes[rows])
            if outside.any():
                table[rows[outside]] = self._default_in(key)
        return table

    def fuse_votes(self, active: np.ndarray, votes: np.ndarray) -> np.ndarray:
        """sum_i w_i v_i over the active primitives, for preconditions and votes already known."""
        votes = np.asarray(votes, dtype=float).reshape(len(self.names), 2)
        context = self.context(active)
        checked = self.coverage_margin is not None and context in self.coverage
        if checked and self._outside(context, votes[None])[0]:
            return self._default_in(np.asarray(active, dtype=bool)) @ votes
        return self.weights_for(context) @ votes

    def _outside(self, context: frozenset[str], votes: np.ndarray) -> np.ndarray:
        """Per row of votes (R, N, 2) in ``context``: does a vote leave its coverage cone?"""
        cones = self.coverage.get(context) if self.coverage_margin is not None else None
        outside = np.zeros(len(votes), dtype=bool)
        for name, (centre, half) in (cones or {}).items():
            vote = votes[:, self.names.index(name)]
            off = np.abs(_wrap_angle(np.arctan2(vote[:, 1], vote[:, 0]) - centre))
            outside |= (np.hypot(vote[:, 0], vote[:, 1]) > _ZERO) & (
                off > half + self.coverage_margin)
        return outside

    def _default_in(self, active: np.ndarray) -> np.ndarray:
        """The default weights (N,) of the active primitives, 0 for the others."""
        return np.array([self.default.get(n, 0.0) if on else 0.0
                         for n, on in zip(self.names, active, strict=True)])

    def fuse(self, obs: Observation) -> np.ndarray:
        """The fused vote (2,) for one observation (paper eq. 1)."""
        return self.fuse_votes(*self.evaluate(obs))

    def command(self, obs: Observation) -> Command:
        """The velocity command for one observation."""
        return self.controller.command(self.fuse(obs), obs)

    def __call__(self, obs: Observation) -> Command:
        """A policy is a command source: observation in, command out."""
        return self.command(obs)

    def reset(self, seed: int | None = None) -> None:
        """Nothing to reset (the policy is stateless); here for the command-source protocol."""

    # -- files ---------------------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        """The policy as a JSON-ready dict in the ``repertoire.fusion-policy/1`` format."""
        order = {name: i for i, name in enumerate(self.names)}

        def ordered(weights: Mapping[str, float]) -> dict[str, float]:
            return {name: weights[name] for name in sorted(weights, key=order.__getitem__)}

        def context_entry(active: frozenset[str], weights: Mapping[str, float]) -> dict[str, Any]:
            entry: dict[str, Any] = {"active": sorted(active, key=order.__getitem__),
                                     "weights": ordered(weights)}
            cones = self.coverage.get(active)
            if cones:
                entry["votes"] = {name: {"bearing_deg": round(math.degrees(cones[name][0]), 6),
                                         "half_width_deg": round(math.degrees(cones[name][1]), 6)}
                                  for name in sorted(cones, key=order.__getitem__)}
            return entry

        data = {
            "format": FORMAT,
            "primitives": [{"name": p.name, "params": p.params()} for p in self.primitives],
            "contexts": [context_entry(active, weights)
                         for active, weights in self.contexts.items()],
            "default": {"weights": ordered(self.default)},
            "controller": dataclasses.asdict(self.controller),
            "metadata": self.metadata,
        }
        if self.coverage_margin is not None:
            data["coverage"] = {"margin_deg": round(math.degrees(self.coverage_margin), 6)}
        return data

    @classmethod
    def from_dict(cls, data: Any, *, source: str = "the policy") -> FusionPolicy:
        """Build and validate a policy from ``to_dict`` output; ``source`` names it in errors."""
        try:
            return _parse(cls, data)
        except PolicyError as error:
            raise PolicyError(f"{source}: {error}") from None

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write the policy as JSON (atomically, with provenance) and return the path."""
        data = self.to_dict() | {"provenance": provenance()}
        try:
            text = json.dumps(data, indent=2, allow_nan=False)
        except (TypeError, ValueError) as error:
            raise PolicyError(
                f"cannot save the policy to {path}: {error}; keep metadata and parameters to "
                "JSON values (numbers, strings, lists, dicts)"
            ) from None
        logger.info("saving fusion policy with %d primitives to %s", len(self.primitives), path)
        return write_text(path, text + "\n")

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> FusionPolicy:
        """Read and validate a policy file; raises PolicyError saying what is wrong and the fix."""
        path = Path(path)
        try:
            text = path.read_text(encoding="utf-8")
        except FileNotFoundError:
            raise PolicyError(f"policy file {path} does not exist; check the path") from None
        except (OSError, UnicodeDecodeError) as error:
            raise PolicyError(f"cannot read policy file {path}: {error}") from None
        try:
            data = json.loads(text)
        except json.JSONDecodeError as error:
            raise PolicyError(
                f"{path} is not valid JSON ({error.msg} at line {error.lineno} column "
                f"{error.colno}); fix the syntax or save the policy again"
            ) from None
        policy = cls.from_dict(data, source=str(path))
        logger.debug("loaded fusion policy %s: %s", path, ", ".join(policy.names))
        return policy


def _is_number(value: Any) -> bool:
    """True for int and float values (numpy included), False for bool, str and None."""
    return isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))


_TOP_KEYS = {"format", "primitives", "contexts", "default", "controller", "metadata", "provenance",
             "coverage"}


def _parse(cls: type[FusionPolicy], data: Any) -> FusionPolicy:
    """The policy in ``data``, or PolicyError naming the first problem and its fix."""
    if not isinstance(data, dict):
        raise PolicyError(
            f'expected a JSON object with "format": {FORMAT!r}, got {type(data).__name__}'
        )
    if data.get("format") != FORMAT:
        found = f"format {data['format']!r}" if "format" in data else 'no "format" key'
        raise PolicyError(f'not a fusion policy ({found}); expected "format": {FORMAT!r}')
    unknown = sorted(set(data) - _TOP_KEYS)
    if unknown:
        raise PolicyError(
            f"unknown key {unknown[0]!r}; the keys are: {', '.join(sorted(_TOP_KEYS))}"
        )

    primitives = [_primitive(entry, i) for i, entry in enumerate(_list(data, "primitives", None))]
    contexts: dict[frozenset[str], Any] = {}
    coverage: dict[frozenset[str], dict[str, tuple[Any, Any]]] = {}
    for i, entry in enumerate(_list(data, "contexts", [])):
        if (not isinstance(entry, dict) or not {"active", "weights"} <= set(entry)
                or not set(entry) <= {"active", "weights", "votes"}):
            raise PolicyError(f'context {i} must be an object with keys "active" and "weights" '
                              '(and optionally "votes")')
        active = entry["active"]
        if not isinstance(active, list) or not all(isinstance(n, str) for n in active):
            raise PolicyError(f'context {i}: "active" must be a list of primitive names')
        key = frozenset(active)
        if key in contexts:
            raise PolicyError(
                f"context [{', '.join(sorted(key))}] is listed twice; merge the two entries"
            )
        contexts[key] = _weights(entry["weights"], f"context {i}")
        if "votes" in entry:
            coverage[key] = _cones(entry["votes"], f"context {i}")
    default = data.get("default", {"weights": {}})
    if not isinstance(default, dict) or set(default) != {"weights"}:
        raise PolicyError('"default" must be an object with one key, "weights"')
    controller = data.get("controller", {})
    if not isinstance(controller, dict):
        raise PolicyError('"controller" must be an object of controller settings')
    known = [f.name for f in dataclasses.fields(Controller)]
    for key in controller:
        if key not in known:
            raise PolicyError(
                f"unknown controller setting {key!r}; the settings are: {', '.join(known)}"
            )
    metadata = data.get("metadata", {})
    if not isinstance(metadata, dict):
        raise PolicyError('"metadata" must be an object')
    margin = None
    if "coverage" in data:
        block = data["coverage"]
        if (not isinstance(block, dict) or set(block) != {"margin_deg"}
                or not _is_number(block["margin_deg"])):
            raise PolicyError('"coverage" must be an object with one number, "margin_deg", '
                              'such as {"margin_deg": 20}')
        margin = math.radians(block["margin_deg"])
    try:
        return cls(
            primitives,
            contexts=contexts,
            default=_weights(default["weights"], "default"),
            controller=Controller(**controller),
            metadata=metadata,
            coverage=coverage,
            coverage_margin=margin,
        )
    except ParameterError as error:
        raise PolicyError(str(error)) from None


def _list(data: dict[str, Any], key: str, missing: list[Any] | None) -> list[Any]:
    """``data[key]`` checked to be a list; ``missing`` when absent, or an error if that is None."""
    if key not in data:
        if missing is None:
            raise PolicyError(f'no "{key}" list; add one')
        return missing
    if not isinstance(data[key], list):
        raise PolicyError(f'"{key}" must be a list, got {type(data[key]).__name__}')
    return data[key]


def _cones(votes: Any, where: str) -> dict[str, tuple[Any, Any]]:
    """A context's "votes" entry as primitive -> (centre, half width) in radians."""
    rule = ('"votes" maps primitive names to {"bearing_deg": number, "half_width_deg": number}')
    if not isinstance(votes, dict):
        raise PolicyError(f"{where}: {rule}")
    cones = {}
    for name, cone in votes.items():
        if (not isinstance(cone, dict) or set(cone) != {"bearing_deg", "half_width_deg"}
                or not all(_is_number(v) for v in cone.values())):
            raise PolicyError(f"{where}: {rule}; {name!r} has {cone!r}")
        cones[name] = (math.radians(cone["bearing_deg"]), math.radians(cone["half_width_deg"]))
    return cones


def _weights(weights: Any, where: str) -> dict[str, Any]:
    """``weights`` checked to be an object of name -> weight (values are checked by the policy)."""
    if not isinstance(weights, dict):
        raise PolicyError(f'{where}: "weights" must be an object of primitive name -> number')
    return weights


def _primitive(entry: Any, index: int) -> Primitive:
    """The primitive described by one entry of the "primitives" list."""
    if not isinstance(entry, dict) or "name" not in entry or not set(entry) <= {"name", "params"}:
        raise PolicyError(f'primitive {index} must be an object with "name" and optional "params"')
    name, params = entry["name"], entry.get("params", {})
    if not isinstance(name, str):
        raise PolicyError(f'primitive {index}: "name" must be a string, got {name!r}')
    if not isinstance(params, dict):
        raise PolicyError(f'primitive {name!r}: "params" must be an object of parameter -> value')
    try:
        defaults = make(name).params()
        for key, value in params.items():
            expected = defaults.get(key)
            if key in defaults and _is_number(expected) != _is_number(value):
                kind = "a number" if _is_number(expected) else f"a {type(expected).__name__}"
                raise PolicyError(
                    f"primitive {name!r}: parameter {key!r} must be {kind}, got {value!r}"
                )
        return make(name, **params)
    except UnknownNameError:
        raise PolicyError(
            f"unknown primitive {name!r}; the known primitives are: {', '.join(names())}"
        ) from None
    except ParameterError as error:
        raise PolicyError(str(error)) from None


# -- a hand-written policy for the demo --------------------------------------------------------
HAND_TUNED_WEIGHTS = {
    "avoid": 2.0,
    "attract": 1.5,
    "wander": 2.0,
    "wall-attract-right": 0.4,
    "sonar-avoid": 0.5,
}
HAND_TUNED_PARAMS: dict[str, dict[str, Any]] = {}


def hand_tuned_policy() -> FusionPolicy:
    """A keep-right, go-to-the-goal policy written by hand, for demos before anything is learned.

    Default weights favour open space with a pull to the right wall; whenever the goal is in
    view (attract active) the goal weighs more and the wall pull fades, so the robot leaves the
    wall for the goal, as in the paper's Fig. 2.
    """
    # votes have lengths (navigation.py): in a 2 m corridor the right-wall spring and the push
    # of avoid, which grows as the wall comes closer, balance about 0.1 m right of the centre
    primitives = [make(name, **HAND_TUNED_PARAMS.get(name, {})) for name in HAND_TUNED_WEIGHTS]
    others = [name for name in HAND_TUNED_WEIGHTS if name != "attract"]
    goal_in_view = HAND_TUNED_WEIGHTS | {"attract": 3.0, "wall-attract-right": 0.05}
    contexts = {
        frozenset(subset) | {"attract"}: goal_in_view
        for size in range(len(others) + 1)
        for subset in itertools.combinations(others, size)
    }
    return FusionPolicy(
        primitives,
        contexts=contexts,
        default=dict(HAND_TUNED_WEIGHTS),
        metadata={"learned_by": "hand-tuned", "style": "keep right, head for the goal when seen"},
    )
