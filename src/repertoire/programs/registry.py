"""The primitive registry: the built-in primitives, and third-party ones by entry point.

    >>> primitive_class("MOVE_TO").describe()["inputs"]     # the palette's view of a primitive
    >>> register_primitive(MyGrasp)                         # a class of your own, at run time

Third-party packages plug in through the ``repertoire.primitives`` entry point group::

    [project.entry-points."repertoire.primitives"]
    VISUAL_SERVO = "my_robot.primitives:VisualServo"

A plug-in that fails to load is logged and skipped, never fatal; a name already taken by
another class is refused.
"""

from __future__ import annotations

import logging
from importlib import metadata

from repertoire.errors import UnknownNameError
from repertoire.programs.actions import ActionPrimitive
from repertoire.programs.ports import PortError, did_you_mean

log = logging.getLogger(__name__)

ENTRY_POINT_GROUP = "repertoire.primitives"

_REGISTRY: dict[str, type[ActionPrimitive]] = {}
_ENTRY_POINTS_LOADED = False


def register_primitive(cls: type[ActionPrimitive]) -> type[ActionPrimitive]:
    """Add a primitive class to the registry (usable as a class decorator)."""
    name = getattr(cls, "name", None)
    if not isinstance(name, str) or not name:
        raise PortError(f"{cls.__qualname__} has no name; set the class attribute name")
    for ports, direction in ((cls.inputs, "input"), (cls.outputs, "output")):
        names = [p.name for p in ports]
        doubled = sorted({n for n in names if names.count(n) > 1})
        if doubled:
            raise PortError(f"{name} declares the {direction} {doubled[0]} twice")
    existing = _REGISTRY.get(name)
    if existing is not None and existing is not cls:
        raise PortError(f"a primitive called {name} is already registered ({existing.__module__})")
    _REGISTRY[name] = cls
    return cls


def _load_builtins() -> None:
    from repertoire.programs import (
        arm_actions,
        camera_actions,
        core_actions,
        mobile_actions,
        vision_actions,
    )

    for module in (core_actions, mobile_actions, arm_actions, camera_actions, vision_actions):
        for cls in module.BUILTINS:
            register_primitive(cls)


def _load_entry_points() -> None:
    global _ENTRY_POINTS_LOADED
    if _ENTRY_POINTS_LOADED:
        return
    _ENTRY_POINTS_LOADED = True
    _load_builtins()
    for entry in metadata.entry_points(group=ENTRY_POINT_GROUP):
        try:
            cls = entry.load()
            register_primitive(cls)
        except Exception as exc:  # a broken plug-in must not break the framework
            log.warning("primitive plug-in %s could not be loaded: %s", entry.value, exc)


def primitives() -> dict[str, type[ActionPrimitive]]:
    """Every registered primitive, built-in and plugged in, by name."""
    _load_entry_points()
    return dict(sorted(_REGISTRY.items()))


def primitive_class(name: str) -> type[ActionPrimitive]:
    """The primitive called ``name``; an unknown name is refused with the closest names."""
    _load_entry_points()
    try:
        return _REGISTRY[name]
    except KeyError:
        raise UnknownNameError(
            f"unknown primitive {name!r}{did_you_mean(name, _REGISTRY)}"
        ) from None
