"""The fusion policy file: a policy as JSON, so that a file alone can drive a robot.

A policy file lists the primitives with their parameters, the weights per context, the default
weights, the controller settings and how the policy was made. Writing is atomic and stamps the
software version; reading checks every part and raises one ``PolicyError`` naming the first
problem and its fix. ``FusionPolicy.save``, ``load``, ``to_dict`` and ``from_dict`` call the
functions here.

    >>> from repertoire.behaviors.policy import FusionPolicy, hand_tuned_policy
    >>> path = hand_tuned_policy().save("policy.json")
    >>> FusionPolicy.load(path).default["attract"]
    1.5

The format (``repertoire.fusion-policy/1``)::

    {"format": "repertoire.fusion-policy/1",
     "primitives": [{"name": "avoid", "params": {"distance": 1.0}}, {"name": "attract"}],
     "contexts": [{"active": ["avoid", "attract"], "weights": {"avoid": 1.0, "attract": 2.0},
                   "votes": {"avoid": {"bearing_deg": 170.0, "half_width_deg": 35.0}}}],
     "default": {"weights": {"avoid": 1.0, "attract": 1.5}},
     "coverage": {"margin_deg": 20.0},
     "controller": {"speed": 0.4}, "metadata": {"learned_by": "..."}, "provenance": {...}}

"votes" (optional) is a context's coverage: the cone of vote bearings its weights were learned
on; with "coverage", a row whose vote leaves its cone by more than the margin is fused with the
default weights (``FusionPolicy``). "params", "contexts", "default", "coverage", "controller"
and "metadata" may be left out.
"""

from __future__ import annotations

import dataclasses
import json
import logging
import math
import os
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

from repertoire.behaviors.controller import Controller, _is_number
from repertoire.behaviors.primitive import Primitive, make, names
from repertoire.errors import ParameterError, PolicyError, UnknownNameError
from repertoire.files import provenance, write_text
from repertoire.validation import check_number, parse_json, read_text, shown

if TYPE_CHECKING:  # the policy calls this module; this module only builds what it is handed
    from repertoire.behaviors.policy import FusionPolicy

logger = logging.getLogger(__name__)

FORMAT = "repertoire.fusion-policy/1"
#: Largest policy file read (4 MiB): a policy is a few KB, even with hundreds of contexts.
MAX_POLICY_BYTES = 4 * 1024 * 1024
_TOP_KEYS = {
    "format",
    "primitives",
    "contexts",
    "default",
    "controller",
    "metadata",
    "provenance",
    "coverage",
}


def to_dict(policy: FusionPolicy) -> dict[str, Any]:
    """``policy`` as a JSON-ready dict in the ``repertoire.fusion-policy/1`` format."""
    order = {name: i for i, name in enumerate(policy.names)}

    def ordered(weights: Mapping[str, float]) -> dict[str, float]:
        return {name: weights[name] for name in sorted(weights, key=order.__getitem__)}

    def context_entry(active: frozenset[str], weights: Mapping[str, float]) -> dict[str, Any]:
        entry: dict[str, Any] = {
            "active": sorted(active, key=order.__getitem__),
            "weights": ordered(weights),
        }
        cones = policy.coverage.get(active)
        if cones:
            entry["votes"] = {
                name: {
                    "bearing_deg": round(math.degrees(cones[name][0]), 6),
                    "half_width_deg": round(math.degrees(cones[name][1]), 6),
                }
                for name in sorted(cones, key=order.__getitem__)
            }
        return entry

    data = {
        "format": FORMAT,
        "primitives": [{"name": p.name, "params": p.params()} for p in policy.primitives],
        "contexts": [context_entry(active, weights) for active, weights in policy.contexts.items()],
        "default": {"weights": ordered(policy.default)},
        "controller": dataclasses.asdict(policy.controller),
        "metadata": policy.metadata,
    }
    if policy.coverage_margin is not None:
        data["coverage"] = {"margin_deg": round(math.degrees(policy.coverage_margin), 6)}
    return data


def from_dict(cls: type[FusionPolicy], data: Any, *, source: str = "the policy") -> FusionPolicy:
    """A ``cls`` built and validated from ``to_dict`` output; ``source`` names it in errors."""
    try:
        return _parse(cls, data)
    except PolicyError as error:
        raise PolicyError(f"{source}: {error}") from None


def save(policy: FusionPolicy, path: str | os.PathLike[str]) -> Path:
    """Write ``policy`` as JSON (atomically, with provenance) and return the path."""
    data = to_dict(policy) | {"provenance": provenance()}
    try:
        text = json.dumps(data, indent=2, allow_nan=False)
    except (TypeError, ValueError) as error:
        raise PolicyError(
            f"cannot save the policy to {path}: {error}; keep metadata and parameters to "
            "JSON values (numbers, strings, lists, dicts)"
        ) from None
    logger.info("saving fusion policy with %d primitives to %s", len(policy.primitives), path)
    return write_text(path, text + "\n")


def load(cls: type[FusionPolicy], path: str | os.PathLike[str]) -> FusionPolicy:
    """Read and validate a policy file as a ``cls``; PolicyError says what is wrong and the fix."""
    path = Path(path)
    text = read_text(
        path, what="policy file", error=PolicyError, limit=MAX_POLICY_BYTES, hint="check the path"
    )
    data = parse_json(
        text,
        source=str(path),
        error=PolicyError,
        hint="fix the syntax or save the policy again",
    )
    policy = from_dict(cls, data, source=str(path))
    logger.debug("loaded fusion policy %s: %s", path, ", ".join(policy.names))
    return policy


# -- parsing and its checks -------------------------------------------------------------------
def _parse(cls: type[FusionPolicy], data: Any) -> FusionPolicy:
    """The policy in ``data``, or PolicyError naming the first problem and its fix."""
    if not isinstance(data, dict):
        raise PolicyError(
            f'expected a JSON object with "format": {FORMAT!r}, got {type(data).__name__}'
        )
    if data.get("format") != FORMAT:
        found = f"format {shown(data['format'])}" if "format" in data else 'no "format" key'
        raise PolicyError(f'not a fusion policy ({found}); expected "format": {FORMAT!r}')
    unknown = sorted(set(data) - _TOP_KEYS)
    if unknown:
        raise PolicyError(
            f"unknown key {shown(unknown[0])}; the keys are: {', '.join(sorted(_TOP_KEYS))}"
        )

    primitives = [_primitive(entry, i) for i, entry in enumerate(_list(data, "primitives", None))]
    known_names = [p.name for p in primitives]
    contexts: dict[frozenset[str], Any] = {}
    coverage: dict[frozenset[str], dict[str, tuple[Any, Any]]] = {}
    for i, entry in enumerate(_list(data, "contexts", [])):
        if (
            not isinstance(entry, dict)
            or not {"active", "weights"} <= set(entry)
            or not set(entry) <= {"active", "weights", "votes"}
        ):
            raise PolicyError(
                f'context {i} must be an object with keys "active" and "weights" '
                '(and optionally "votes")'
            )
        active = entry["active"]
        if not isinstance(active, list) or not all(isinstance(n, str) for n in active):
            raise PolicyError(f'context {i}: "active" must be a list of primitive names')
        key = frozenset(active)
        if key in contexts:
            raise PolicyError(
                f"context [{', '.join(sorted(key))}] is listed twice; merge the two entries"
            )
        for name in active:
            _known(name, f"context {i}", known_names)
        contexts[key] = _weights(entry["weights"], f"context {i}", known_names)
        if "votes" in entry:
            coverage[key] = _cones(entry["votes"], f"context {i}")
    default = data.get("default", {"weights": {}})
    if not isinstance(default, dict) or set(default) != {"weights"}:
        raise PolicyError('"default" must be an object with one key, "weights"')
    controller = data.get("controller", {})
    if not isinstance(controller, dict):
        raise PolicyError('"controller" must be an object of controller settings')
    known = [f.name for f in dataclasses.fields(Controller)]
    for key, value in controller.items():
        if key not in known:
            raise PolicyError(
                f"unknown controller setting {shown(key)}; the settings are: {', '.join(known)}"
            )
        check_number(value, '"controller"', key, PolicyError, minimum=0.0)
    metadata = data.get("metadata", {})
    if not isinstance(metadata, dict):
        raise PolicyError('"metadata" must be an object')
    margin = None
    if "coverage" in data:
        block = data["coverage"]
        if (
            not isinstance(block, dict)
            or set(block) != {"margin_deg"}
            or not _is_number(block["margin_deg"])
        ):
            raise PolicyError(
                '"coverage" must be an object with one number, "margin_deg", '
                'such as {"margin_deg": 20}'
            )
        margin = math.radians(block["margin_deg"])
    try:
        return cls(
            primitives,
            contexts=contexts,
            default=_weights(default["weights"], "default", known_names),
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
    rule = '"votes" maps primitive names to {"bearing_deg": number, "half_width_deg": number}'
    if not isinstance(votes, dict):
        raise PolicyError(f"{where}: {rule}")
    cones = {}
    for name, cone in votes.items():
        if (
            not isinstance(cone, dict)
            or set(cone) != {"bearing_deg", "half_width_deg"}
            or not all(_is_number(v) for v in cone.values())
        ):
            raise PolicyError(f"{where}: {rule}; {shown(name)} has {shown(cone)}")
        cones[name] = (math.radians(cone["bearing_deg"]), math.radians(cone["half_width_deg"]))
    return cones


def _weights(weights: Any, where: str, known: list[str]) -> dict[str, Any]:
    """``weights`` checked to be an object of known primitive name -> finite number."""
    if not isinstance(weights, dict):
        raise PolicyError(f'{where}: "weights" must be an object of primitive name -> number')
    for name, value in weights.items():
        _known(name, where, known)
        check_number(value, where, f"the weight of {name!r}", PolicyError, hint="e.g. 1.0")
    return weights


def _known(name: Any, where: str, known: list[str]) -> None:
    """Refuse a name that is not one of the policy's primitives (quoted shortened)."""
    if name not in known:
        raise PolicyError(
            f"{where}: {shown(name)} is not one of the policy's primitives "
            f'({", ".join(known)}); add it to "primitives" or remove it'
        )


def _primitive(entry: Any, index: int) -> Primitive:
    """The primitive described by one entry of the "primitives" list."""
    if not isinstance(entry, dict) or "name" not in entry or not set(entry) <= {"name", "params"}:
        raise PolicyError(f'primitive {index} must be an object with "name" and optional "params"')
    name, params = entry["name"], entry.get("params", {})
    if not isinstance(name, str):
        raise PolicyError(f'primitive {index}: "name" must be a string, got {shown(name)}')
    if not isinstance(params, dict):
        raise PolicyError(
            f'primitive {shown(name)}: "params" must be an object of parameter -> value'
        )
    try:
        defaults = make(name).params()
        for key, value in params.items():
            if key not in defaults:
                raise PolicyError(
                    f"primitive {name!r}: unknown parameter {shown(key)}; its parameters are: "
                    f"{', '.join(defaults) or 'none'}"
                )
            expected = defaults.get(key)
            if key in defaults and _is_number(expected) != _is_number(value):
                kind = "a number" if _is_number(expected) else f"a {type(expected).__name__}"
                raise PolicyError(
                    f"primitive {name!r}: parameter {shown(key)} must be {kind}, got {shown(value)}"
                )
            if _is_number(value) and not math.isfinite(float(value)):
                raise PolicyError(
                    f"primitive {name!r}: parameter {shown(key)} must be a finite number, got "
                    f"{shown(value)}"
                )
        return make(name, **params)
    except UnknownNameError:
        raise PolicyError(
            f"unknown primitive {shown(name)}; the known primitives are: {', '.join(names())}"
        ) from None
    except ParameterError as error:
        raise PolicyError(str(error)) from None
