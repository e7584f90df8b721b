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
name, a malformed file, an impossible pose, a seed outside 0..2**32-1, a size above its limit)
prints one line on stderr and exits with code 2: every parameter and every output path is
checked before any work, a command with several outputs writes all of them or none, and the
warnings logged before the error are dropped (a command that succeeds prints them after).
Output folders are never created for the user: ``--out no/such/d.parquet`` is refused.
"""

from __future__ import annotations

import argparse
import logging
import sys
import warnings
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
    "window_s": "--window",  # learn recognizer: the feature window [s]
}


def _in_flags(err: RepertoireError) -> str:
    """The error's message, led by the flag of the parameter at fault when it names one."""
    message = str(err)
    if err.param is None:
        return message
    flag = _FLAGS.get(err.param, "--" + err.param.replace("_", "-"))
    return message if flag in message else f"{flag}: {message}"


class _HeldRecords(logging.Handler):
    """Keeps every log record (warnings included) of a command until it is known how it ended.

    A command that fails on bad input prints exactly one line, its error; the warnings that
    came before it (a foreign file, a short demonstration, Pillow's decompression-bomb warning)
    would bury that line, so they are held and dropped. A command that ends otherwise
    (succeeded, paused, failed at run time) prints them afterwards, in order.
    """

    def __init__(self) -> None:
        super().__init__(logging.NOTSET)
        self.records: list[logging.LogRecord] = []

    def emit(self, record: logging.LogRecord) -> None:
        self.records.append(record)


def _stderr_handler() -> logging.Handler:
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(logging.Formatter("%(levelname)s %(name)s: %(message)s"))
    return handler


def _fail(message: str) -> int:
    print(f"repertoire: error: {message}", file=sys.stderr)
    return 2


def _run(args: argparse.Namespace) -> int:
    """The command of ``args``; bad input becomes one line on stderr and exit code 2."""
    try:
        return COMMANDS[args.command](args)
    except RepertoireError as err:
        return _fail(_in_flags(err))
    except OSError as err:  # an unwritable folder, a full disk, ...
        where = f"{err.filename}: " if err.filename else ""
        return _fail(
            f"cannot write {where}{err.strerror or err}; check the path and its permissions"
        )
    except MemoryError:
        return _fail(
            "out of memory; lower the size parameters (--steps, --particles, --runs) or free "
            "some memory"
        )


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``repertoire`` console script.

    Log records and Python warnings raised while the command runs are held (see
    ``_HeldRecords``) and printed after it unless it fails on bad input; with ``-v`` they are
    printed as they come, at INFO level, for watching a long run.
    """
    args = build_parser().parse_args(argv)
    root = logging.getLogger()
    held = _HeldRecords()
    handler = _stderr_handler() if args.verbose else held
    root.addHandler(handler)
    root.setLevel(logging.INFO if args.verbose else logging.WARNING)
    code = -1  # an uncaught exception (a bug) keeps -1: its warnings are shown with it
    try:
        with warnings.catch_warnings():
            logging.captureWarnings(True)
            try:
                code = _run(args)
            except KeyboardInterrupt:
                print("repertoire: interrupted", file=sys.stderr)
                code = 130
            finally:
                logging.captureWarnings(False)
    finally:
        root.removeHandler(handler)
        if code != 2 and held.records:
            show = _stderr_handler()
            for record in held.records:
                show.handle(record)
    return code
