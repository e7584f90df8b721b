"""Teachers by name: ``make_teacher("keep-right")``, ``make_teacher("fusion:policy.json")``.

The CLI, the studio and the experiments name a teacher by its spec string; this is where a spec
becomes a command source.

    >>> teacher_names()
    ['keep-right', 'keep-left', 'center', 'slalom']
    >>> make_teacher("keep-left", distance=0.8).params()["distance"]
    0.8
    >>> make_teacher("fusion:policy.json")           # drives by a saved fusion policy
    >>> make_teacher("door", seed=3)                 # the manipulator's door teacher

Every teacher satisfies ``repertoire.world.base.CommandSource`` and has ``spec`` (the string
that builds it again) and ``params()`` (for demonstration metadata).
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Callable
from typing import Any

from repertoire.demonstration.teachers.manipulation import TEACHERS as _MANIPULATION
from repertoire.demonstration.teachers.manipulation import make_manipulation_teacher
from repertoire.demonstration.teachers.policy import PolicyTeacher
from repertoire.demonstration.teachers.scripted import ScriptedTeacher
from repertoire.demonstration.teachers.styles import CorridorCenter, Slalom, WallFollower
from repertoire.errors import ParameterError, PolicyError, UnknownNameError
from repertoire.world.base import CommandSource
from repertoire.world.manipulator.observation import ManipAction, ManipObservation
from repertoire.world.observation import Command, Observation

_STYLES: dict[str, Callable[..., ScriptedTeacher]] = {
    "keep-right": functools.partial(WallFollower, side="right"),
    "keep-left": functools.partial(WallFollower, side="left"),
    "center": CorridorCenter,
    "slalom": Slalom,
}
_FUSION = "fusion:"


def teacher_names() -> list[str]:
    """The scripted styles; ``make_teacher`` also takes ``fusion:PATH`` (a policy file)."""
    return list(_STYLES)


def make_teacher(
    spec: str, **kwargs: Any
) -> CommandSource[Observation, Command] | CommandSource[ManipObservation, ManipAction]:
    """The teacher named ``spec`` (a style, or ``fusion:PATH``) with ``kwargs`` as parameters."""
    if spec.startswith(_FUSION):
        path = spec[len(_FUSION) :]
        if not path:
            raise PolicyError(
                "teacher 'fusion:' names no policy file; write fusion:PATH, e.g. fusion:policy.json"
            )
        if kwargs:
            raise ParameterError(
                f"teacher {spec!r} takes no parameters (the policy file holds "
                f"them), got {', '.join(sorted(kwargs))}"
            )
        return PolicyTeacher(path)
    if spec in _MANIPULATION:  # the manipulator's door / window / household person
        unknown = sorted(set(kwargs) - {"seed", "style"})
        if unknown:
            raise ParameterError(
                f"teacher {spec!r} has no parameter {unknown[0]!r}; its parameters are: seed, style"
            )
        return make_manipulation_teacher(spec, **kwargs)
    if spec not in _STYLES:
        raise UnknownNameError(
            f"unknown teacher {spec!r}; choose one of: {', '.join(_STYLES)}, or fusion:PATH "
            f"(a fusion policy file); manipulator tasks: {', '.join(_MANIPULATION)}"
        )
    factory = _STYLES[spec]
    cls = factory.func if isinstance(factory, functools.partial) else factory
    assert isinstance(cls, type) and dataclasses.is_dataclass(cls)  # every style is a dataclass
    fields = {f.name for f in dataclasses.fields(cls) if f.init} - {"side"}
    unknown = sorted(set(kwargs) - fields)
    if unknown:
        raise ParameterError(
            f"teacher {spec!r} has no parameter {unknown[0]!r}; its parameters "
            f"are: {', '.join(sorted(fields))}"
        )
    return factory(**kwargs)
