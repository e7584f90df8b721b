"""The values of the ``repertoire`` command's options that several commands share.

    >>> seed("7"), seeds_list("0,1,1,2")
    (7, [0, 1, 2])
    >>> bool(NEGATIVE_VALUE.match("-2,-0.5,0"))          # a value, not an unknown option
    True

A seed is checked by the parser, so every command refuses ``--seed -1`` or ``--seed 2**32`` in
one line before any work, with the same words.
"""

from __future__ import annotations

import argparse
import re

#: an argument that starts with a minus and a digit (or a point and a digit) is a value, never an
#: option: ``--start -2,-0.5,0`` (ROS maps often have negative origins), ``--goal -1.5,3``
NEGATIVE_VALUE = re.compile(r"^-\.?\d")

#: the most seeds one ``experiment`` may repeat a scenario for (each seed records, learns and
#: tests anew, a few minutes each)
MAX_SEEDS = 100

#: what a seed may be, in the words of every message about one
SEED_RULE = f"an integer from 0 to {2**32 - 1}"


def seed(text: str) -> int:
    """``--seed``: an integer from 0 to 2**32 - 1 (what NumPy and scikit-learn accept)."""
    try:
        value = int(text)
    except ValueError:
        value = -1
    if not 0 <= value < 2**32:
        raise argparse.ArgumentTypeError(f"a seed is {SEED_RULE}, got {text!r}")
    return value


def seeds_list(text: str) -> list[int]:
    """``--seed`` of an experiment: one seed or a comma-separated list of at most MAX_SEEDS."""
    try:
        seeds = [int(v) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"--seed takes an integer or a comma-separated list such as 0,1,2, got {text!r}"
        ) from None
    bad = [s for s in seeds if not 0 <= s < 2**32]
    if bad:
        raise argparse.ArgumentTypeError(f"a seed is {SEED_RULE}, got {bad[0]}")
    seeds = list(dict.fromkeys(seeds))
    if len(seeds) > MAX_SEEDS:
        raise argparse.ArgumentTypeError(
            f"at most {MAX_SEEDS} seeds per experiment, got {len(seeds)}; split the list"
        )
    return seeds
