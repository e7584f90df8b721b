"""Port types, declared once as data: what a primitive's inputs and outputs carry.

The same table drives validation (may this output feed that input?), storage (the text form of
a literal written in a program file) and the editor's palette (a port's colour and tooltip)::

    PORT_TYPES["HandImage"].is_a("Image")           True: a hand image is an image
    accepts("Image", "HandImage")                   True: an Image input takes a HandImage
    accepts("Pose", "Image")                        False: the editor greys that input out
    PORT_TYPES["Place"].parse("2.5,1.0,0")          Place(x=2.5, y=1.0, theta=0.0)

``Any`` connects to everything, both ways, as BehaviorTree.CPP's ``AnyTypeAllowed``.
Types a user can write as literals (Bool, Number, Text, Pose, Place) have a ``parse`` and a
``format`` that round-trip; learned things (ObjectModel, ImageModel) and images do not.
Third-party types are added with ``PORT_TYPES.register(PortType(...))``.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np

from repertoire.errors import RepertoireError


class PortError(RepertoireError):
    """A port, a port type, a literal or a wire is wrong; the message names the port."""


ANY = "Any"


@dataclass(frozen=True)
class Place:
    """A place the mobile base can drive to: a map pose [m, m, rad] and an optional name."""

    x: float
    y: float
    theta: float = 0.0
    name: str = ""


@dataclass(frozen=True)
class Pose:
    """An end-effector pose: position [m] and orientation as a unit quaternion (w, x, y, z)."""

    position: tuple[float, float, float]
    quaternion: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)


@dataclass(frozen=True)
class Trajectory:
    """Timed end-effector poses: ``times`` [s] (n,), ``positions`` [m] (n, 3)."""

    times: np.ndarray
    positions: np.ndarray


@dataclass(frozen=True)
class PortType:
    """A named type of data on a port: its supertype, what it means, how to check and write it."""

    name: str
    parent: str | None
    doc: str
    check: Callable[[Any], bool] = lambda value: True
    parse_text: Callable[[str], Any] | None = None
    format_value: Callable[[Any], str] | None = None
    example: str = ""

    @property
    def literal(self) -> bool:
        """Whether a value of this type can be written in a program file as text."""
        return self.parse_text is not None

    def is_a(self, other: str) -> bool:
        """Whether this type is ``other`` or one of its subtypes."""
        return other in PORT_TYPES.ancestors(self.name)

    def parse(self, text: str) -> Any:
        """The value a literal's text stands for; a ``PortError`` shows a good one."""
        if self.parse_text is None:
            raise PortError(
                f"a {self.name} cannot be written as a literal; wire it from an output instead"
            )
        try:
            value = self.parse_text(text.strip())
        except (ValueError, TypeError) as exc:
            hint = f" (for example {self.example!r})" if self.example else ""
            raise PortError(f"{text.strip()[:40]!r} is not a {self.name}{hint}: {exc}") from None
        return value

    def format(self, value: Any) -> str:
        """The literal text of ``value``; ``parse(format(v)) == v``."""
        if self.format_value is None:
            raise PortError(f"a {self.name} has no text form")
        return self.format_value(value)


def _floats(text: str, counts: tuple[int, ...]) -> list[float]:
    parts = list(text.replace(",", " ").split())
    if len(parts) not in counts:
        raise ValueError(f"expected {' or '.join(map(str, counts))} numbers, got {len(parts)}")
    values = [float(p) for p in parts]
    if not all(math.isfinite(v) for v in values):
        raise ValueError("numbers must be finite")
    return values


def _number(text: str) -> float:
    value = float(text)
    if not math.isfinite(value):
        raise ValueError("a number must be finite")
    return value


def _bool(text: str) -> bool:
    lowered = text.lower()
    if lowered in ("true", "1", "yes"):
        return True
    if lowered in ("false", "0", "no"):
        return False
    raise ValueError("write true or false")


def _place(text: str) -> Place:
    name, _, coords = text.rpartition(":") if ":" in text else ("", "", text)
    x, y, *theta = _floats(coords, (2, 3))
    return Place(x, y, theta[0] if theta else 0.0, name.strip())


def _format_place(place: Place) -> str:
    coords = f"{_g(place.x)},{_g(place.y)},{_g(place.theta)}"
    return f"{place.name}:{coords}" if place.name else coords


def _pose(text: str) -> Pose:
    values = _floats(text, (3, 7))
    quaternion = tuple(values[3:]) if len(values) == 7 else (1.0, 0.0, 0.0, 0.0)
    norm = math.sqrt(sum(q * q for q in quaternion))
    if norm < 1e-9:
        raise ValueError("the quaternion (w, x, y, z) must not be zero")
    q = tuple(c / norm for c in quaternion)
    return Pose((values[0], values[1], values[2]), (q[0], q[1], q[2], q[3]))


def _format_pose(pose: Pose) -> str:
    return ",".join(_g(v) for v in (*pose.position, *pose.quaternion))


def _g(value: float) -> str:
    return repr(float(value))


def _is_image(value: Any) -> bool:
    return (
        isinstance(value, np.ndarray)
        and value.dtype == np.uint8
        and value.ndim == 3
        and value.shape[2] == 3
    )


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)


class PortTypes:
    """The registry of port types: lookup with "did you mean", subtyping, compatibility."""

    def __init__(self) -> None:
        self._types: dict[str, PortType] = {}

    def register(self, port_type: PortType) -> PortType:
        """Add a type; its parent must already be registered (``None`` only for ``Any``)."""
        if port_type.name in self._types:
            raise PortError(f"port type {port_type.name} is already registered")
        if port_type.parent is not None and port_type.parent not in self._types:
            raise PortError(f"port type {port_type.name}: unknown parent {port_type.parent}")
        self._types[port_type.name] = port_type
        return port_type

    def __getitem__(self, name: str) -> PortType:
        try:
            return self._types[name]
        except KeyError:
            raise PortError(
                f"unknown port type {name!r}{did_you_mean(name, self._types)}"
            ) from None

    def __contains__(self, name: object) -> bool:
        return name in self._types

    def __iter__(self) -> Iterator[PortType]:
        return iter(self._types.values())

    def ancestors(self, name: str) -> list[str]:
        """``name`` and its supertypes, most specific first, ending in ``Any``."""
        chain = []
        current: str | None = name
        while current is not None:
            chain.append(current)
            current = self[current].parent
        return chain

    def accepts(self, input_type: str, output_type: str) -> bool:
        """Whether an input of ``input_type`` may be fed from an output of ``output_type``."""
        if ANY in (input_type, output_type):
            return True
        return input_type in self.ancestors(output_type)

    def table(self) -> list[dict[str, Any]]:
        """The types as rows (name, parent, doc, literal, example): docs and the editor's legend."""
        return [
            {
                "name": t.name,
                "parent": t.parent,
                "doc": t.doc,
                "literal": t.literal,
                "example": t.example,
            }
            for t in self
        ]


def did_you_mean(name: str, choices: Any) -> str:
    """`` (did you mean X?)`` for the closest of ``choices``, or them all when none is close."""
    options = sorted(str(c) for c in choices)
    close = difflib.get_close_matches(name, options, n=3, cutoff=0.5)
    if close:
        return f" (did you mean {' or '.join(close)}?)"
    if len(options) <= 12:
        return f" (known: {', '.join(options) or 'none'})"
    return ""


PORT_TYPES = PortTypes()
for _type in (
    PortType(ANY, None, "anything; connects to every port"),
    PortType(
        "Bool",
        ANY,
        "true or false: a decision, e.g. whether the object was recognised",
        check=lambda v: isinstance(v, bool | np.bool_),
        parse_text=_bool,
        format_value=lambda v: "true" if v else "false",
        example="true",
    ),
    PortType(
        "Number",
        ANY,
        "a finite real number in SI units",
        check=_is_number,
        parse_text=_number,
        format_value=_g,
        example="0.5",
    ),
    PortType(
        "Text",
        ANY,
        "a piece of text, such as a name",
        check=lambda v: isinstance(v, str),
        parse_text=str,
        format_value=str,
        example="rice",
    ),
    PortType(
        "Image",
        ANY,
        "an RGB camera image, height x width x 3, uint8",
        check=_is_image,
    ),
    PortType(
        "HandImage",
        "Image",
        "an image from the camera on the hand",
        check=_is_image,
    ),
    PortType(
        "Pose",
        ANY,
        "an end-effector pose: x,y,z [m] and optionally a quaternion w,x,y,z",
        check=lambda v: isinstance(v, Pose),
        parse_text=_pose,
        format_value=_format_pose,
        example="0.6,0.0,0.9",
    ),
    PortType(
        "Place",
        ANY,
        "a place in the map for the base: x,y[,theta] [m, m, rad], optionally name:x,y,theta",
        check=lambda v: isinstance(v, Place),
        parse_text=_place,
        format_value=_format_place,
        example="kitchen:2.0,1.5,0",
    ),
    PortType(
        "Trajectory",
        ANY,
        "timed end-effector positions, as demonstrated by dragging the arm",
        check=lambda v: isinstance(v, Trajectory),
    ),
    PortType("ObjectModel", ANY, "a learned model of one object (segmented views, features)"),
    PortType("ImageModel", ANY, "a learned model of a whole image (a reference view)"),
):
    PORT_TYPES.register(_type)


@dataclass(frozen=True)
class Port:
    """One input or output of a primitive or behavior: name, type, meaning, and whether it is
    mandatory (inputs only; an optional input may have a literal ``default``)."""

    name: str
    type: str
    doc: str = ""
    required: bool = True
    default: str | None = None

    def __post_init__(self) -> None:
        PORT_TYPES[self.type]  # refuses unknown type names at declaration

    def describe(self) -> dict[str, Any]:
        """The port as the editor's tooltip shows it."""
        return {
            "name": self.name,
            "type": self.type,
            "doc": self.doc,
            "required": self.required,
            "default": self.default,
        }


def find_port(ports: tuple[Port, ...], name: str, *, owner: str, direction: str) -> Port:
    """The port called ``name``; an unknown name is refused with the closest names."""
    for port in ports:
        if port.name == name:
            return port
    raise PortError(
        f"{owner} has no {direction} port {name!r}{did_you_mean(name, [p.name for p in ports])}"
    )


def accepts(input_type: str, output_type: str) -> bool:
    """Whether an input of ``input_type`` may be fed from an output of ``output_type``."""
    return PORT_TYPES.accepts(input_type, output_type)
