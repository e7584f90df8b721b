"""The learned coordination policy: fusion weights per precondition context (paper eq. 1).

A ``FusionPolicy`` evaluates every primitive of its repertoire, takes the set of active ones as
the context, looks up that context's weights and sums the weighted votes; its ``Controller``
turns the fused direction into a velocity command. A policy is a command source (observation
in, command out), and it saves to and loads from a JSON file (``policy_file``), so a policy
file alone (primitives, their parameters, the weights) can drive a robot.

    >>> from repertoire.behaviors.policy import FusionPolicy, hand_tuned_policy
    >>> policy = hand_tuned_policy()
    >>> path = policy.save("policy.json")
    >>> FusionPolicy.load(path).default["attract"]
    1.5
    >>> policy(obs)                  # Command(v=..., omega=...) for one simulator observation
"""

from __future__ import annotations

import itertools
import math
import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from repertoire.behaviors import policy_file
from repertoire.behaviors.controller import _ZERO, Controller, _is_number
from repertoire.behaviors.primitive import Primitive, make
from repertoire.errors import PolicyError
from repertoire.world.geometry import wrap_angle
from repertoire.world.observation import Command, Observation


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
            _is_number(self.coverage_margin) and 0.0 <= self.coverage_margin <= math.pi
        ):
            raise PolicyError(
                f"coverage margin {self.coverage_margin!r} must be in [0, pi] rad "
                "(or None to use every context's weights wherever it comes up)"
            )
        self.coverage = {
            frozenset(c): self._checked_cones(frozenset(c), cones)
            for c, cones in self.coverage.items()
        }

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

    def _checked_cones(
        self, context: frozenset[str], cones: Mapping[str, Any]
    ) -> dict[str, tuple[float, float]]:
        """``cones`` of ``context`` as (centre, half width) floats, each checked."""
        where = f"coverage of context [{', '.join(sorted(context))}]"
        if context not in self.contexts:
            raise PolicyError(
                f"{where}: the context has no weights; list it under contexts or drop its coverage"
            )
        checked = {}
        for name, cone in cones.items():
            if name not in context:
                raise PolicyError(f"{where}: {name!r} is not active in the context; remove it")
            centre, half = (
                cone if isinstance(cone, (list, tuple)) and len(cone) == 2 else (None, None)
            )
            if not (
                _is_number(centre)
                and _is_number(half)
                and math.isfinite(centre)
                and 0.0 <= half <= math.pi
            ):
                raise PolicyError(
                    f"{where}: {name!r} needs a finite centre bearing and a half "
                    f"width in [0, 180] deg, got {cone!r}"
                )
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
        outside = np.zeros(len(votes), dtype=bool)
        margin = self.coverage_margin
        if margin is None:
            return outside
        for name, (centre, half) in (self.coverage.get(context) or {}).items():
            vote = votes[:, self.names.index(name)]
            off = np.abs(wrap_angle(np.arctan2(vote[:, 1], vote[:, 0]) - centre))
            outside |= (np.hypot(vote[:, 0], vote[:, 1]) > _ZERO) & (off > half + margin)
        return outside

    def _default_in(self, active: np.ndarray) -> np.ndarray:
        """The default weights (N,) of the active primitives, 0 for the others."""
        return np.array(
            [
                self.default.get(n, 0.0) if on else 0.0
                for n, on in zip(self.names, active, strict=True)
            ]
        )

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

    # -- files (the format and its checks: policy_file) ----------------------------------------
    def to_dict(self) -> dict[str, Any]:
        """The policy as a JSON-ready dict in the ``repertoire.fusion-policy/1`` format."""
        return policy_file.to_dict(self)

    @classmethod
    def from_dict(cls, data: Any, *, source: str = "the policy") -> FusionPolicy:
        """Build and validate a policy from ``to_dict`` output; ``source`` names it in errors."""
        return policy_file.from_dict(cls, data, source=source)

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write the policy as JSON (atomically, with provenance) and return the path."""
        return policy_file.save(self, path)

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> FusionPolicy:
        """Read and validate a policy file; raises PolicyError saying what is wrong and the fix."""
        return policy_file.load(cls, path)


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
