"""The ``Primitive`` contract: a precondition and a vote, computed from one observation.

A primitive is stateless; its tuning lives in dataclass fields, so ``Primitive.params()`` and
``make(name, **params)`` round-trip through a policy file.

    >>> p = make("avoid", distance=0.8)
    >>> p.precondition(obs), p.vote(obs)      # (True, array([-0.12, 0.59]))

A vote is a 2-D vector in the robot frame: its direction is where the primitive pulls, its
length in [0, 1] how strongly (the potential field's strength); fusion weights scale it.

User hooks, written by each primitive: ``precondition`` and ``vote``.
Framework methods, not overridden: ``params``, ``evaluate`` and the registry functions.

The registry: a subclass with a ``name`` registers itself when its class statement runs, so
primitives are known by name wherever they are defined, and this module imports none of them.
The built-in ones (``navigation``) are imported by the ``repertoire.behaviors`` package itself,
which Python runs before any of its modules, so ``make`` and ``names`` always know them; a
user's own primitive is known once the module defining it is imported.
"""

from __future__ import annotations

import abc
import dataclasses
from typing import ClassVar

import numpy as np

from repertoire.errors import ParameterError, UnknownNameError
from repertoire.world.observation import Observation

_REGISTRY: dict[str, type[Primitive]] = {}


@dataclasses.dataclass(frozen=True)
class Primitive(abc.ABC):
    """A behavior schema: when it applies (precondition) and which way it pulls (vote)."""

    name: ClassVar[str] = ""

    def __init_subclass__(cls, **kwargs: object) -> None:
        super().__init_subclass__(**kwargs)
        if cls.name:
            _REGISTRY[cls.name] = cls

    # -- user hooks --------------------------------------------------------------------------
    @abc.abstractmethod
    def precondition(self, obs: Observation) -> bool:
        """True when the primitive applies to this observation."""

    @abc.abstractmethod
    def vote(self, obs: Observation) -> np.ndarray:
        """Where and how hard the primitive pulls: a robot-frame 2-D vector of length <= 1."""

    # -- framework ---------------------------------------------------------------------------
    def params(self) -> dict[str, float]:
        """The primitive's parameters as a JSON-ready dict."""
        return dataclasses.asdict(self)

    def evaluate(self, obs: Observation) -> tuple[bool, np.ndarray]:
        """Precondition and vote together, as recorded in every demonstration row."""
        return bool(self.precondition(obs)), np.asarray(self.vote(obs), dtype=float)


def names() -> list[str]:
    """Names of every registered primitive, in registration order (the built-in ones first)."""
    return list(_REGISTRY)


def make(name: str, **params: float) -> Primitive:
    """Build the primitive called ``name`` with ``params`` overriding its defaults."""
    known = names()
    if name not in _REGISTRY:
        raise UnknownNameError(f"unknown primitive {name!r}; choose one of: {', '.join(known)}")
    cls = _REGISTRY[name]
    fields = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(params) - fields)
    if unknown:
        raise ParameterError(
            f"primitive {name!r} has no parameter {unknown[0]!r}; its parameters are: "
            f"{', '.join(sorted(fields)) or 'none'}"
        )
    return cls(**params)
