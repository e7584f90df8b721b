"""The one validation layer every loader reads its input through, so bad files fail alike.

A loader never opens a user's file itself: it asks this module for the bytes (a regular file
only, at most a documented size), parses them here (JSON with a nesting and integer-size limit,
YAML through a safe loader with an alias budget), and checks each field here (type, shape,
range, finiteness). Every refusal is one ``RepertoireError`` subclass chosen by the loader
(``MapError``, ``PolicyError``, ...) whose one-line message names the file, the field and what
was expected; a value quoted in a message is always shortened (``shown``), so a hostile file
cannot blow up the message or the terminal.

    >>> from repertoire.errors import PolicyError
    >>> text = read_text("policy.json", what="policy file", error=PolicyError)
    >>> data = parse_json(text, source="policy.json", error=PolicyError)
    >>> rate = check_number(data.get("rate"), "policy.json", "rate", PolicyError, positive=True)

The limits are module constants (documented in each refusal, "at most N; ..."); a loader may
pass a tighter or looser ``limit`` for its own kind of file.
"""

from __future__ import annotations

import io
import logging
import math
import os
import re
import reprlib
import stat
import zipfile
import zlib
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from repertoire.errors import ParameterError, RepertoireError

__all__ = [
    "MAX_ARRAY_ITEMS",
    "MAX_INPUT_BYTES",
    "MAX_INT_DIGITS",
    "MAX_JSON_DEPTH",
    "MAX_SHOWN_CHARS",
    "MAX_UNPACKED_BYTES",
    "MAX_YAML_ALIASES",
    "Check",
    "InputFileError",
    "check_array",
    "check_fields",
    "check_input",
    "check_int",
    "check_list",
    "check_mapping",
    "check_npz",
    "check_number",
    "check_string",
    "either",
    "integer",
    "json_depth",
    "list_of",
    "load_npz",
    "number",
    "obj",
    "optional",
    "parse_json",
    "parse_pairs",
    "parse_yaml",
    "read_bytes",
    "read_text",
    "shown",
    "string",
]

log = logging.getLogger(__name__)

#: Default cap on the bytes read from one input file (64 MiB): a policy, map YAML, diagram or
#: model header is a few KB to a few MB; anything larger is not one of ours (or is /dev/zero).
MAX_INPUT_BYTES = 64 * 1024 * 1024
#: Deepest nesting of arrays and objects a JSON document may have. Our files nest at most 6
#: levels; 64 leaves room for users' metadata and stays far below Python's recursion limit.
MAX_JSON_DEPTH = 64
#: Most digits of an integer in JSON or YAML. 20 digits holds every 64-bit integer; a longer
#: one is never a count, a seed or a size, and Python refuses over 4,300 in any case.
MAX_INT_DIGITS = 20
#: Most YAML aliases (``*name``) a document may use: ROS map files use none, and an alias
#: bomb needs many, each doubling the expanded size.
MAX_YAML_ALIASES = 16
#: Most characters of a value quoted in an error message.
MAX_SHOWN_CHARS = 60
#: Most bytes the members of an .npz archive may unpack to (1 GiB): a zip bomb of a few KB
#: claiming terabytes is refused before anything is decompressed.
MAX_UNPACKED_BYTES = 1024 * 1024 * 1024
#: Most elements of one array a loader accepts (100 million float64 = 800 MB).
MAX_ARRAY_ITEMS = 100_000_000


class InputFileError(RepertoireError):
    """An input file is not a regular file, too large, or holds malformed or invalid data."""


ErrorType = type[RepertoireError]


# -- quoting values in messages -----------------------------------------------------------------
class _ShortRepr(reprlib.Repr):
    """``reprlib`` with bounded integers (a 5,000-digit int has no ``repr`` in Python 3.11)."""

    def __init__(self) -> None:
        super().__init__()
        self.maxlevel, self.maxdict, self.maxlist, self.maxtuple = 2, 4, 6, 6
        self.maxstring, self.maxother, self.maxlong = 40, 40, 24

    def repr_int(self, x: int, level: int) -> str:
        if x.bit_length() > 64:
            return f"<an integer of {_digits(x)} digits>"
        return super().repr_int(x, level)


_SHORT = _ShortRepr()


def _digits(x: int) -> int:
    """The number of decimal digits of ``x``, without converting it to a string."""
    return max(1, math.floor(abs(x).bit_length() * math.log10(2)) + 1)


def parse_pairs(
    pairs: Sequence[str],
    flag: str,
    form: str,
    example: str,
    param: str,
    *,
    split_last: bool = False,
) -> dict[str, str]:
    """A CLI's repeated ``FLAG KEY=VALUE`` (``form`` such as "OURS=THEIRS") as a dict.

    ParameterError naming ``flag`` with ``example`` for a pair without both sides, or a key
    given twice with different values. ``split_last`` splits at the last ``=`` (a key that may
    hold one, such as a topic), else at the first.
    """
    out: dict[str, str] = {}
    for pair in pairs:
        key, sep, value = str(pair).rpartition("=") if split_last else str(pair).partition("=")
        key, value = key.strip(), value.strip()
        if not sep or not key or not value:
            raise ParameterError(
                f"{flag} takes {form}, such as {flag} {example}, got {shown(pair)}", param=param
            )
        if key in out and out[key] != value:
            raise ParameterError(
                f"{flag} maps {key!r} twice ({out[key]!r} and {value!r}); give it once",
                param=param,
            )
        out[key] = value
    return out


def shown(value: Any) -> str:
    """``repr(value)`` cut to at most ``MAX_SHOWN_CHARS`` characters, safe for any value."""
    try:
        text = _SHORT.repr(value)
    except Exception:  # a user object whose repr fails: name its type only
        text = f"<{type(value).__name__}>"
    text = text.replace("\n", " ")
    if len(text) > MAX_SHOWN_CHARS:
        text = text[: MAX_SHOWN_CHARS - 3] + "..."
    return text


def _kind(value: Any) -> str:
    """What a JSON/YAML value is, in words: 'a list', 'a string', 'null'."""
    if value is None:
        return "null"
    names = {bool: "a boolean", int: "an integer", float: "a number", str: "a string"}
    for cls, name in names.items():
        if type(value) is cls:
            return name
    if isinstance(value, Mapping):
        return "an object"
    if isinstance(value, list | tuple):
        return "a list"
    return f"a {type(value).__name__}"


def _mib(n: int) -> str:
    return f"{n / (1024 * 1024):g} MiB" if n >= 1024 * 1024 else f"{n} bytes"


# -- reading files ------------------------------------------------------------------------------
def check_input(
    path: str | os.PathLike[str],
    *,
    what: str,
    error: ErrorType = InputFileError,
    limit: int = MAX_INPUT_BYTES,
    hint: str = "check the path",
) -> Path:
    """``path`` checked to be an existing regular file of at most ``limit`` bytes.

    For loaders whose library opens the path itself (pyarrow, Pillow, NumPy). A folder, a
    FIFO, a device or a socket is named as such: reading a FIFO blocks forever and a device
    such as /dev/zero never ends, so neither is ever opened.
    """
    path = Path(path)
    try:
        info = path.stat()
    except FileNotFoundError:
        raise error(f"{what} {path} does not exist; {hint}") from None
    except OSError as exc:
        raise error(f"cannot read {what} {path} ({_reason(exc)}); {hint}") from None
    if stat.S_ISDIR(info.st_mode):
        raise error(f"{what} {path} is a folder, not a file; pass the file inside it") from None
    if not stat.S_ISREG(info.st_mode):
        kind = (
            "a FIFO (named pipe)"
            if stat.S_ISFIFO(info.st_mode)
            else "a device"
            if stat.S_ISCHR(info.st_mode) or stat.S_ISBLK(info.st_mode)
            else "a socket"
            if stat.S_ISSOCK(info.st_mode)
            else "not a regular file"
        )
        raise error(
            f"{what} {path} is {kind}, not a regular file; save the data to a file and pass that"
        )
    if info.st_size > limit:
        raise error(
            f"{what} {path} is {_mib(info.st_size)}, larger than the limit of {_mib(limit)} "
            f"(at most {limit} bytes); pass a {what} of ours"
        )
    return path


def read_bytes(
    path: str | os.PathLike[str],
    *,
    what: str,
    error: ErrorType = InputFileError,
    limit: int = MAX_INPUT_BYTES,
    hint: str = "check the path",
) -> bytes:
    """The bytes of the regular file ``path``, at most ``limit`` of them, or ``error``.

    The file is opened non-blocking and checked again after opening (a path swapped for a
    FIFO in between cannot hang us), and at most ``limit + 1`` bytes are ever read.
    """
    path = check_input(path, what=what, error=error, limit=limit, hint=hint)
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except OSError as exc:
        raise error(f"cannot read {what} {path} ({_reason(exc)}); {hint}") from None
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            raise error(f"{what} {path} is not a regular file; pass a file")
        chunks, total = [], 0
        while total <= limit:
            chunk = os.read(fd, min(1 << 20, limit + 1 - total))
            if not chunk:
                break
            chunks.append(chunk)
            total += len(chunk)
    except OSError as exc:
        raise error(f"cannot read {what} {path} ({_reason(exc)}); {hint}") from None
    finally:
        os.close(fd)
    if total > limit:
        raise error(f"{what} {path} is larger than the limit of {_mib(limit)}; pass a smaller file")
    log.debug("read %d bytes of %s %s", total, what, path)
    return b"".join(chunks)


def read_text(
    path: str | os.PathLike[str],
    *,
    what: str,
    error: ErrorType = InputFileError,
    limit: int = MAX_INPUT_BYTES,
    hint: str = "check the path",
) -> str:
    """The UTF-8 text of the regular file ``path`` (see ``read_bytes``), or ``error``."""
    data = read_bytes(path, what=what, error=error, limit=limit, hint=hint)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise error(
            f"{what} {path} is not UTF-8 text (byte {exc.start} is not); save it as UTF-8"
        ) from None


def _reason(exc: BaseException) -> str:
    return (getattr(exc, "strerror", None) or type(exc).__name__).replace("\n", " ")


# -- JSON ---------------------------------------------------------------------------------------
_JSON_STRING = re.compile(rb'"(?:[^"\\]|\\.)*"', re.DOTALL)


def json_depth(data: str | bytes) -> int:
    """The deepest nesting of ``[`` and ``{`` in a JSON text (strings skipped), vectorised."""
    raw = data.encode("utf-8", "surrogatepass") if isinstance(data, str) else bytes(data)
    if b"[" not in raw and b"{" not in raw:
        return 0
    if b'"' in raw:
        raw = _JSON_STRING.sub(b'""', raw)
    codes = np.frombuffer(raw, dtype=np.uint8)
    steps = np.zeros(len(codes), dtype=np.int64)
    steps[(codes == ord("[")) | (codes == ord("{"))] = 1
    steps[(codes == ord("]")) | (codes == ord("}"))] = -1
    return int(np.cumsum(steps).max(initial=0))


class _BigInteger(ValueError):
    """An integer literal with more than MAX_INT_DIGITS digits."""


def _parse_int(text: str) -> int:
    if len(text.lstrip("-")) > MAX_INT_DIGITS:
        raise _BigInteger(len(text.lstrip("-")))
    return int(text)


def parse_json(
    data: str | bytes,
    *,
    source: str,
    error: ErrorType = InputFileError,
    what: str = "JSON",
    hint: str = "fix the syntax or write the file again",
) -> Any:
    """The JSON value in ``data`` (from ``source``), or ``error`` naming the problem.

    Refuses nesting deeper than ``MAX_JSON_DEPTH`` and integers of more than
    ``MAX_INT_DIGITS`` digits before they reach a loader; NaN and Infinity are parsed (our
    writers emit them for missing values) and left to the field checks.
    """
    import json

    depth = json_depth(data)
    if depth > MAX_JSON_DEPTH:
        raise error(
            f"{source}: {what} nests {depth} levels deep, at most {MAX_JSON_DEPTH} are allowed; "
            f"{hint}"
        )
    try:
        return json.loads(data, parse_int=_parse_int)
    except _BigInteger as exc:
        raise error(
            f"{source}: {what} holds an integer of {exc.args[0]} digits, at most "
            f"{MAX_INT_DIGITS} are allowed; {hint}"
        ) from None
    except json.JSONDecodeError as exc:
        raise error(
            f"{source} is not valid {what} ({exc.msg} at line {exc.lineno} column {exc.colno}); "
            f"{hint}"
        ) from None
    except (ValueError, RecursionError, UnicodeError) as exc:
        raise error(f"{source} is not valid {what} ({type(exc).__name__}); {hint}") from None


# -- YAML ---------------------------------------------------------------------------------------
def parse_yaml(
    text: str,
    *,
    source: str,
    error: ErrorType = InputFileError,
    hint: str = "fix the syntax",
) -> Any:
    """The YAML document in ``text`` through a safe loader with an alias budget, or ``error``.

    No Python objects are built (``SafeLoader``), at most ``MAX_YAML_ALIASES`` aliases are
    followed (an alias bomb is refused while composing, before anything is expanded), and
    integers are limited to ``MAX_INT_DIGITS`` digits.
    """
    import yaml

    class _Aliases(Exception):
        pass

    class BudgetLoader(yaml.SafeLoader):
        """SafeLoader counting the aliases it composes."""

        aliases = 0

        def compose_node(self, parent: Any, index: Any) -> Any:
            if self.check_event(yaml.AliasEvent):
                self.aliases += 1
                if self.aliases > MAX_YAML_ALIASES:
                    raise _Aliases
            return super().compose_node(parent, index)

        def construct_yaml_int(self, node: Any) -> int:
            digits = re.sub(r"[^0-9a-fA-F]", "", str(node.value))
            if len(digits) > MAX_INT_DIGITS:
                raise _BigInteger(len(digits))
            return super().construct_yaml_int(node)

    BudgetLoader.add_constructor("tag:yaml.org,2002:int", BudgetLoader.construct_yaml_int)
    loader: BudgetLoader | None = None
    try:
        loader = BudgetLoader(text)  # the reader checks for unprintable characters here
        return loader.get_single_data()
    except _Aliases:
        raise error(
            f"{source} uses more than {MAX_YAML_ALIASES} YAML aliases (at most "
            f"{MAX_YAML_ALIASES}); write the values out instead of '*name' references"
        ) from None
    except _BigInteger as exc:
        raise error(
            f"{source} holds an integer of {exc.args[0]} digits, at most {MAX_INT_DIGITS} are "
            f"allowed; {hint}"
        ) from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark is not None else ""
        problem = str(getattr(exc, "problem", None) or "syntax error")[:MAX_SHOWN_CHARS]
        raise error(f"{source} is not valid YAML ({problem}{where}); {hint}") from None
    except (ValueError, RecursionError, OverflowError, TypeError) as exc:
        raise error(f"{source} is not valid YAML ({type(exc).__name__}); {hint}") from None
    finally:
        if loader is not None:
            loader.dispose()


# -- .npz archives ------------------------------------------------------------------------------
#: What a damaged zip archive or .npy header raises: besides the usual, zipfile raises
#: NotImplementedError for an unknown compression method, RuntimeError for an encrypted
#: member and LargeZipFile for a ZIP64 one it may not open.
_ZIP_ERRORS: tuple[type[BaseException], ...] = (
    ValueError,
    OSError,
    EOFError,
    SyntaxError,
    NotImplementedError,
    RuntimeError,
    OverflowError,
    zipfile.BadZipFile,
    zipfile.LargeZipFile,
    zlib.error,
)
#: What loading the members may raise besides: a member too large to allocate, a missing one.
_NPZ_ERRORS: tuple[type[BaseException], ...] = (*_ZIP_ERRORS, MemoryError, KeyError)


def check_npz(
    archive: zipfile.ZipFile,
    *,
    source: str,
    error: ErrorType = InputFileError,
    limit: int = MAX_UNPACKED_BYTES,
) -> None:
    """Refuse an .npz archive that would unpack to more than ``limit`` bytes.

    Both the sizes the zip directory declares and the shapes the members' .npy headers
    declare are summed, before anything is decompressed: a few-KB file claiming a 10^12
    element array is refused here rather than allocated.
    """
    total = sum(info.file_size for info in archive.infolist())
    if total > limit:
        raise error(
            f"{source} unpacks to {_mib(total)}, more than the limit of {_mib(limit)}; "
            "not a file of ours"
        )
    claimed = 0
    for info in archive.infolist():
        if not info.filename.endswith(".npy"):
            continue
        try:
            with archive.open(info) as member:
                version = np.lib.format.read_magic(member)
                if version == (1, 0):
                    shape, _, dtype = np.lib.format.read_array_header_1_0(member)
                else:
                    shape, _, dtype = np.lib.format.read_array_header_2_0(member)
        except _ZIP_ERRORS:
            raise error(f"{source}: member {shown(info.filename)} is not a NumPy array") from None
        items = math.prod(shape)
        if items > MAX_ARRAY_ITEMS:
            raise error(
                f"{source}: member {shown(info.filename)} claims {items} values, at most "
                f"{MAX_ARRAY_ITEMS}; not a file of ours"
            )
        claimed += items * dtype.itemsize
    if claimed > limit:
        raise error(
            f"{source}: its arrays claim {_mib(claimed)}, more than the limit of {_mib(limit)}; "
            "not a file of ours"
        )


def load_npz(
    data: bytes,
    *,
    source: str,
    error: ErrorType = InputFileError,
    limit: int = MAX_UNPACKED_BYTES,
) -> dict[str, np.ndarray]:
    """The arrays of the .npz archive ``data``, in archive order, never unpickling anything.

    ``check_npz`` runs first; a corrupt, truncated or pickled archive is ``error``.
    """
    try:
        with zipfile.ZipFile(io.BytesIO(data)) as zipped:
            check_npz(zipped, source=source, error=error, limit=limit)
        with np.load(io.BytesIO(data), allow_pickle=False) as archive:
            return {name: archive[name] for name in archive.files}
    except RepertoireError:
        raise
    except ValueError as exc:
        if "pickle" in str(exc):
            raise error(f"{source} holds pickled objects, which are never loaded") from None
        raise error(f"{source} is truncated or corrupt (ValueError)") from None
    except _NPZ_ERRORS as exc:
        raise error(f"{source} is truncated or corrupt ({type(exc).__name__})") from None


# -- field checks -------------------------------------------------------------------------------
def _field(source: str, name: str) -> str:
    return f"{source}: {name}" if name else source


def check_number(
    value: Any,
    source: str,
    name: str,
    error: ErrorType = InputFileError,
    *,
    positive: bool = False,
    minimum: float | None = None,
    maximum: float | None = None,
    finite: bool = True,
    hint: str = "",
) -> float:
    """``value`` as a float: a real number (not a boolean), finite, within the bounds given."""
    ok = isinstance(value, int | float | np.integer | np.floating) and not isinstance(
        value, bool | np.bool_
    )
    if ok and isinstance(value, int) and value.bit_length() > 1023:
        ok = False
    number = float(value) if ok else math.nan
    if ok and finite and not math.isfinite(number):
        ok = False
    if ok and positive and not number > 0.0:
        ok = False
    if ok and minimum is not None and not number >= minimum:
        ok = False
    if ok and maximum is not None and not number <= maximum:
        ok = False
    if not ok:
        want = "a positive" if positive else "a"
        want += " finite number" if finite else " number"
        want += _bounds(minimum, maximum, "g")
        raise error(
            f"{_field(source, name)} must be {want}, got {shown(value)}"
            + (f"; {hint}" if hint else "")
        )
    return number


def _bounds(minimum: float | None, maximum: float | None, spec: str) -> str:
    """The range a value must lie in, as a message says it (" in [0, 1]", " >= 0", "")."""
    if minimum is not None and maximum is not None:
        return f" in [{minimum:{spec}}, {maximum:{spec}}]"
    if minimum is not None:
        return f" >= {minimum:{spec}}"
    if maximum is not None:
        return f" <= {maximum:{spec}}"
    return ""


def check_int(
    value: Any,
    source: str,
    name: str,
    error: ErrorType = InputFileError,
    *,
    minimum: int | None = None,
    maximum: int | None = None,
    hint: str = "",
) -> int:
    """``value`` as an int: an integer (not a boolean, not a float) within the bounds given."""
    ok = isinstance(value, int | np.integer) and not isinstance(value, bool | np.bool_)
    if ok and minimum is not None and value < minimum:
        ok = False
    if ok and maximum is not None and value > maximum:
        ok = False
    if not ok:
        raise error(
            f"{_field(source, name)} must be an integer{_bounds(minimum, maximum, '')}, "
            f"got {shown(value)}" + (f"; {hint}" if hint else "")
        )
    return int(value)


def check_string(
    value: Any,
    source: str,
    name: str,
    error: ErrorType = InputFileError,
    *,
    empty: bool = True,
    choices: Sequence[str] | None = None,
    hint: str = "",
) -> str:
    """``value`` checked to be a string (non-empty unless ``empty``; one of ``choices``)."""
    if not isinstance(value, str) or (not empty and not value):
        raise error(
            f"{_field(source, name)} must be {'a' if empty else 'a non-empty'} string, got "
            f"{_kind(value)} {shown(value)}" + (f"; {hint}" if hint else "")
        )
    if choices is not None and value not in choices:
        raise error(
            f"{_field(source, name)} must be one of {', '.join(choices)}, got {shown(value)}"
            + (f"; {hint}" if hint else "")
        )
    return value


def check_list(
    value: Any,
    source: str,
    name: str,
    error: ErrorType = InputFileError,
    *,
    length: int | None = None,
    hint: str = "",
) -> list[Any]:
    """``value`` checked to be a list (of exactly ``length`` items when given)."""
    if not isinstance(value, list) or (length is not None and len(value) != length):
        want = "a list" if length is None else f"a list of {length} items"
        raise error(
            f"{_field(source, name)} must be {want}, got {_kind(value)} {shown(value)}"
            + (f"; {hint}" if hint else "")
        )
    return value


def check_mapping(
    value: Any,
    source: str,
    name: str,
    error: ErrorType = InputFileError,
    *,
    required: Sequence[str] = (),
    hint: str = "",
) -> dict[str, Any]:
    """``value`` checked to be an object (a dict with string keys) holding ``required`` keys."""
    if not isinstance(value, dict) or not all(isinstance(k, str) for k in value):
        raise error(
            f"{_field(source, name)} must be an object of name -> value, got {_kind(value)} "
            f"{shown(value)}" + (f"; {hint}" if hint else "")
        )
    missing = [key for key in required if key not in value]
    if missing:
        raise error(
            f"{_field(source, name)} lacks {', '.join(repr(k) for k in missing)} (it needs "
            f"{', '.join(required)})" + (f"; {hint}" if hint else "")
        )
    return value


def check_array(
    value: Any,
    source: str,
    name: str,
    error: ErrorType = InputFileError,
    *,
    ndim: int | None = None,
    shape: Sequence[int | None] | None = None,
    numeric: bool = True,
    finite: bool = True,
    nonzero: bool = False,
    hint: str = "",
) -> np.ndarray:
    """``value`` as a NumPy array of the given rank/shape, numeric and finite unless told.

    ``shape`` entries of None match any length; ``nonzero`` refuses any zero element (a
    scale divided by).
    """
    end = f"; {hint}" if hint else ""
    if not isinstance(value, np.ndarray):
        raise error(f"{_field(source, name)} must be an array, got {_kind(value)}{end}")
    if shape is not None:
        ndim = len(shape)
    if ndim is not None and value.ndim != ndim:
        raise error(
            f"{_field(source, name)} must be an array of rank {ndim}, got shape {value.shape}{end}"
        )
    if shape is not None and any(s is not None and s != n for s, n in zip(shape, value.shape)):
        want = "(" + ", ".join("n" if s is None else str(s) for s in shape) + ")"
        raise error(f"{_field(source, name)} must have shape {want}, got {value.shape}{end}")
    if value.size > MAX_ARRAY_ITEMS:
        raise error(
            f"{_field(source, name)} holds {value.size} values, at most {MAX_ARRAY_ITEMS}{end}"
        )
    if numeric:
        if value.dtype.kind not in "iuf":
            raise error(f"{_field(source, name)} must hold numbers, got {value.dtype} values{end}")
        if finite and value.dtype.kind == "f" and not np.all(np.isfinite(value)):
            raise error(f"{_field(source, name)} holds NaN or infinite values{end}")
        if nonzero and np.any(value == 0):
            raise error(f"{_field(source, name)} holds zeros, which it is divided by{end}")
    return value


# -- declared field specifications --------------------------------------------------------------
#: A field check: called as ``check(value, source, field, error)``; raises ``error`` or returns.
Check = Callable[[Any, str, str, ErrorType], None]


def number(*, positive: bool = False, minimum: float | None = None, finite: bool = True) -> Check:
    """A check: a real number (see ``check_number``)."""

    def check(value: Any, source: str, name: str, error: ErrorType) -> None:
        check_number(value, source, name, error, positive=positive, minimum=minimum, finite=finite)

    return check


def integer(*, minimum: int | None = None) -> Check:
    """A check: an integer (see ``check_int``)."""

    def check(value: Any, source: str, name: str, error: ErrorType) -> None:
        check_int(value, source, name, error, minimum=minimum)

    return check


def string(*, choices: Sequence[str] | None = None) -> Check:
    """A check: a string (one of ``choices`` when given)."""

    def check(value: Any, source: str, name: str, error: ErrorType) -> None:
        check_string(value, source, name, error, choices=choices)

    return check


def list_of(item: Check | None = None, *, length: int | None = None) -> Check:
    """A check: a list (of ``length`` items), each item passing ``item``."""

    def check(value: Any, source: str, name: str, error: ErrorType) -> None:
        check_list(value, source, name, error, length=length)
        if item is not None:
            for k, entry in enumerate(value):
                item(entry, source, f"{name}[{k}]", error)

    return check


def obj(fields: Mapping[str, Check] | None = None, *, required: Sequence[str] = ()) -> Check:
    """A check: an object holding ``required`` keys; the ``fields`` present pass their checks."""

    def check(value: Any, source: str, name: str, error: ErrorType) -> None:
        check_mapping(value, source, name, error, required=required)
        for key, sub in (fields or {}).items():
            if key in value:
                sub(value[key], source, f"{name}.{key}", error)

    return check


def either(*checks: Check, expected: str) -> Check:
    """A check: passes when any of ``checks`` does; else says ``expected``."""

    def check(value: Any, source: str, name: str, error: ErrorType) -> None:
        for sub in checks:
            try:
                sub(value, source, name, error)
                return
            except RepertoireError:
                continue
        raise error(f"{_field(source, name)} must be {expected}, got {_kind(value)} {shown(value)}")

    return check


def optional(inner: Check) -> Check:
    """A check: null, or a value passing ``inner``."""

    def check(value: Any, source: str, name: str, error: ErrorType) -> None:
        if value is not None:
            inner(value, source, name, error)

    return check


def check_fields(
    data: Mapping[str, Any], checks: Mapping[str, Check], source: str, error: ErrorType
) -> None:
    """Run the check of every key of ``checks`` that ``data`` holds (absent keys are allowed)."""
    for key, check in checks.items():
        if key in data:
            check(data[key], source, key, error)
