"""Hypothesis strategies for malformed input: mutated bytes, random JSON, extreme numbers.

Every fuzz test draws from these and asserts one property: the loader returns a valid object
or raises a ``RepertoireError``, never any other exception, within the test's deadline.
"""

from __future__ import annotations

import copy
import math
import os
from datetime import timedelta
from typing import Any

from hypothesis import HealthCheck, settings
from hypothesis import strategies as st

#: One settings object for every fuzz test: a bounded number of examples each, so that all of
#: tests/fuzz runs in about a minute on two cores, and a generous per-example deadline (a
#: loader that takes seconds on a few-KB file is a bug; timing noise of a shared machine is
#: not). No example database, so a CI run never depends on an earlier one. A longer hunt:
#: REPERTOIRE_FUZZ_EXAMPLES=2000 python -m pytest tests/fuzz
FUZZ = settings(
    max_examples=int(os.environ.get("REPERTOIRE_FUZZ_EXAMPLES", "100")),
    deadline=timedelta(seconds=5),
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
    database=None,
)

#: Numbers at the edges: overflow, underflow, NaN, signed zeros, integers past 64 bits.
EXTREME_NUMBERS = st.sampled_from(
    [
        0,
        -1,
        1,
        2**31,
        2**63,
        -(2**63),
        10**19,
        10**25,
        0.0,
        -0.0,
        1e-320,
        1e308,
        -1e308,
        math.inf,
        -math.inf,
        math.nan,
        True,
        False,
    ]
)

JSON_SCALARS = (
    st.none()
    | st.booleans()
    | st.integers(min_value=-(10**19), max_value=10**19)
    | st.floats(allow_nan=True, allow_infinity=True)
    | st.text(max_size=12)
    | EXTREME_NUMBERS
)

#: Random JSON-like values: nested lists and objects of scalars.
JSON_VALUES = st.recursive(
    JSON_SCALARS,
    lambda inner: (
        st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=8), inner, max_size=4)
    ),
    max_leaves=12,
)


@st.composite
def mutated_bytes(draw: Any, data: bytes, max_edits: int = 4) -> bytes:
    """``data`` with 1 to ``max_edits`` random edits: flips, deletions, insertions, cuts."""
    out = bytearray(data)
    for _ in range(draw(st.integers(1, max_edits))):
        op = draw(st.sampled_from(["flip", "delete", "insert", "truncate", "repeat", "set"]))
        at = draw(st.integers(0, max(len(out) - 1, 0)))
        if op == "flip" and out:
            out[at] ^= 1 << draw(st.integers(0, 7))
        elif op == "set" and out:
            out[at] = draw(st.integers(0, 255))
        elif op == "delete":
            del out[at : at + draw(st.integers(1, 16))]
        elif op == "insert":
            out[at:at] = draw(st.binary(min_size=1, max_size=16))
        elif op == "truncate":
            del out[at:]
        elif op == "repeat":
            out[at:at] = out[at : at + draw(st.integers(1, 64))] * draw(st.integers(1, 8))
    return bytes(out)


def _paths(value: Any, prefix: tuple = ()) -> list[tuple]:
    """Every path (tuple of keys and indices) inside a JSON-like value, the root included."""
    found = [prefix]
    if isinstance(value, dict):
        for key, item in value.items():
            found += _paths(item, (*prefix, key))
    elif isinstance(value, list):
        for index, item in enumerate(value[:8]):
            found += _paths(item, (*prefix, index))
    return found


@st.composite
def replaced_field(draw: Any, document: Any, values: Any = None) -> Any:
    """A deep copy of ``document`` with one field (any depth) replaced, or deleted."""
    doc = copy.deepcopy(document)
    path = draw(st.sampled_from(_paths(doc)))
    new = draw(values if values is not None else (JSON_VALUES | EXTREME_NUMBERS))
    if not path:
        return new
    parent = doc
    for key in path[:-1]:
        parent = parent[key]
    if isinstance(parent, dict) and draw(st.booleans()) and draw(st.booleans()):
        del parent[path[-1]]
    else:
        parent[path[-1]] = new
    return doc
