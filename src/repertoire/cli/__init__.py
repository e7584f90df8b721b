"""The ``repertoire`` command: a thin shell over the public API (``repertoire.api``).

    $ repertoire worlds
    $ repertoire record nav --world two-corridors --teacher keep-right --out demo.parquet
    $ repertoire learn fusion demo.parquet --out policy.json --report report/
    $ repertoire run nav --world corridor-floor --policy policy.json --out run.parquet
    $ repertoire show demo.parquet --out demo.png
    $ repertoire record manip --task door --out door.parquet --seed 3
    $ repertoire learn recognizer door.parquet window.parquet --out rec.model
    $ repertoire recognize rec.model household.parquet --json --diagram household.xml
    $ repertoire run diagram household.xml --task household --seed 12
    $ repertoire experiment recognition --out runs/recognition
    $ repertoire demo

Every command parses its arguments, calls one API function and prints its result; defaults
are the API's own (read from its signatures, so the two never disagree). Bad input (an unknown
name, a malformed file, an impossible pose) prints one line on stderr and exits with code 2;
every output path is checked before any work, so no output file is left half-written.
"""

from __future__ import annotations

import logging
import sys
from collections.abc import Sequence

from repertoire.cli.commands import COMMANDS
from repertoire.cli.parser import build_parser
from repertoire.errors import RepertoireError

__all__ = ["build_parser", "main"]

#: API parameters whose flag is not ``--`` + the name with dashes
_FLAGS = {
    "n_particles": "--particles",
    "random_state": "--seed",
    "seeds": "--seed",
    "real_map": "--map",
    "demos": "DEMOS",
    "svm": "--svm",
    "name": "--as",
    "objects": "--object",
}


def _in_flags(err: RepertoireError) -> str:
    """The error's message, led by the flag of the parameter at fault when it names one."""
    message = str(err)
    if err.param is None:
        return message
    flag = _FLAGS.get(err.param, "--" + err.param.replace("_", "-"))
    return message if flag in message else f"{flag}: {message}"


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``repertoire`` console script."""
    args = build_parser().parse_args(argv)
    logging.basicConfig(
        level=logging.INFO if args.verbose else logging.WARNING,
        format="%(levelname)s %(name)s: %(message)s",
    )
    try:
        return COMMANDS[args.command](args)
    except RepertoireError as err:
        print(f"repertoire: error: {_in_flags(err)}", file=sys.stderr)
        return 2
    except OSError as err:  # an output folder that cannot be created, a full disk, ...
        where = f"{err.filename}: " if err.filename else ""
        print(
            f"repertoire: error: cannot write {where}{err.strerror or err}; check the path "
            "and its permissions",
            file=sys.stderr,
        )
        return 2
    except KeyboardInterrupt:
        print("repertoire: interrupted", file=sys.stderr)
        return 130
