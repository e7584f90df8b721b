"""Atomic file writing, output checks and provenance, so no command leaves a half-written file.

>>> with atomic_path(Path("out.png")) as tmp:
...     figure.savefig(tmp)          # out.png appears only if this block succeeds

A command with several outputs stages them all and writes all of them or none:

>>> check_output(Path("p.json"), ".json", "--out"); check_output(Path("rep"), None, "--report")
>>> with Outputs() as outputs:
...     save_policy(outputs.file("p.json")); write_report(outputs.folder("rep"))
...                                  # both appear on success; neither on an exception

Every file written respects the umask (``mkstemp`` makes 0600 files; they are opened up to
``0666 & ~umask`` before the rename), and an error while writing names the user's path, never
the hidden temporary file beside it. ``check_output`` refuses, before any work, an output whose
folder does not exist (the commands never create a user's missing folders: a typo in a path
should not quietly grow a tree), is a file, or cannot be written to.
"""

from __future__ import annotations

import contextlib
import functools
import logging
import os
import shlex
import shutil
import subprocess
import sys
import tempfile
from collections.abc import Iterator, Sequence
from pathlib import Path
from types import TracebackType
from typing import Any

from repertoire.errors import ParameterError
from repertoire.version import __version__

log = logging.getLogger(__name__)


def umask() -> int:
    """The process's umask, read without changing it (Linux), else by setting and restoring it."""
    try:
        with open("/proc/self/status", encoding="ascii") as status:
            for line in status:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _open_up(path: Path, folder: bool = False) -> None:
    """Give a temporary file (0600) or folder (0700) the modes a plain open() would have made."""
    os.chmod(path, (0o777 if folder else 0o666) & ~umask())


def _users(err: OSError, tmp: Path, target: Path) -> OSError:
    """``err`` naming ``target`` where it named the temporary path ``tmp`` (or a path inside)."""
    name = err.filename
    if name is not None and str(name).startswith(str(tmp)):
        return type(err)(err.errno, err.strerror, str(target))
    if name is None and str(tmp) in str(err):  # pyarrow's and OpenCV's errors name it in text
        return OSError(err.errno, str(err).replace(str(tmp), str(target)), str(target))
    return err


def missing_folders(path: str | os.PathLike[str]) -> list[Path]:
    """The ancestors of ``path`` that do not exist yet, outermost first."""
    missing = []
    parent = Path(path).absolute().parent
    while not parent.exists() and parent != parent.parent:
        missing.append(parent)
        parent = parent.parent
    return missing[::-1]


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; rename it onto ``path`` only on success.

    Missing parent folders are created; the file gets the umask's modes; an ``OSError`` raised
    while writing the temporary file names ``path``.
    """
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    try:
        fd, name = tempfile.mkstemp(
            prefix=f".{target.name}.", suffix=target.suffix, dir=target.parent
        )
    except OSError as err:
        raise type(err)(err.errno, err.strerror, str(target)) from err
    os.close(fd)
    tmp = Path(name)
    try:
        try:
            yield tmp
            _open_up(tmp)
            os.replace(tmp, target)
        except OSError as err:
            users = _users(err, tmp, target)
            if users is err:
                raise
            raise users from err
    finally:
        tmp.unlink(missing_ok=True)


def write_bytes(path: str | os.PathLike[str], data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically and return the path."""
    with atomic_path(path) as tmp:
        tmp.write_bytes(data)
    return Path(path)


def write_text(path: str | os.PathLike[str], text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically and return the path."""
    return write_bytes(path, text.encode("utf-8"))


def check_output(
    path: str | os.PathLike[str] | None,
    suffix: str | None,
    flag: str | None = None,
    *,
    param: str | None = None,
) -> None:
    """Refuse an output path that cannot be written, before any work is done.

    ``suffix`` is the file type the output must have (``".json"``), or None for an output
    folder. A file output must not be an existing folder, a folder output not an existing file;
    the folder a file goes in must exist and be writable. A new output folder is made with its
    missing parents (``--out runs/scenario2`` on a fresh clone), so the nearest existing one
    must be writable. ``flag`` (``"--out"``) leads the message;
    ``param`` is the API parameter, for a front end to name (see ``RepertoireError``).
    """
    if path is None:
        return
    target = Path(path)
    lead = f"{flag}: " if flag else ""

    def refuse(message: str) -> ParameterError:
        return ParameterError(lead + message, param=param)

    if suffix is not None and target.suffix.lower() != suffix:
        raise ParameterError(
            f"{flag or 'the output'} must be a {suffix} file, got {target}", param=param
        )
    if suffix is not None and target.is_dir():
        raise refuse(f"{target} is a folder; give a file name ending in {suffix}")
    if suffix is None and target.exists() and not target.is_dir():
        raise refuse(f"{target} is a file; give a folder (new or existing)")
    if target.exists() and not os.access(target, os.W_OK):
        raise refuse(f"{target} is not writable; check its permissions")
    parent = target.absolute().parent
    if suffix is None:  # an output folder is made with its missing parents (runs/scenario2)
        while not parent.exists() and parent != parent.parent:
            parent = parent.parent
    if not parent.exists():
        raise refuse(
            f"folder {target.parent} does not exist; create it (mkdir -p {target.parent}) or "
            "choose another path"
        )
    if not parent.is_dir():
        raise refuse(f"{target.parent} is a file, not a folder; choose another path")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise refuse(
            f"cannot write in folder {target.parent}; check its permissions or choose another path"
        )


class Outputs:
    """Several outputs of one command, staged and written all together or not at all.

    ``file(path)`` gives a temporary path beside ``path`` to write the file to; ``folder(path)``
    a staging folder beside ``path`` to fill. Leaving the ``with`` block normally renames every
    staged output into place (a new folder is renamed whole; into an existing one, each staged
    file replaces its namesake); an exception removes everything staged, and the folders made
    for it, so the old outputs stay as they were.
    """

    def __init__(self) -> None:
        self._staged: list[tuple[Path, Path, bool]] = []  # (staged, target, is_folder)
        self._made: list[Path] = []  # parent folders created for the staging, outermost first

    def _parent(self, target: Path) -> None:
        for folder in missing_folders(target):
            folder.mkdir()
            self._made.append(folder)

    def file(self, path: str | os.PathLike[str]) -> Path:
        """A temporary path to write the output file ``path`` to."""
        target = Path(path)
        self._parent(target)
        try:
            fd, name = tempfile.mkstemp(
                prefix=f".{target.name}.", suffix=target.suffix, dir=target.parent
            )
        except OSError as err:
            raise type(err)(err.errno, err.strerror, str(target)) from err
        os.close(fd)
        self._staged.append((Path(name), target, False))
        return Path(name)

    def folder(self, path: str | os.PathLike[str]) -> Path:
        """A staging folder to fill in place of the output folder ``path``."""
        target = Path(path)
        self._parent(target)
        try:
            name = tempfile.mkdtemp(prefix=f".{target.name}.", dir=target.parent)
        except OSError as err:
            raise type(err)(err.errno, err.strerror, str(target)) from err
        self._staged.append((Path(name), target, True))
        return Path(name)

    def __enter__(self) -> Outputs:
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        error: BaseException | None,
        trace: TracebackType | None,
    ) -> None:
        try:
            if kind is None:
                self._commit()
        finally:
            self._discard()
        if isinstance(error, OSError):
            for staged, target, _ in self._staged:
                users = _users(error, staged, target)
                if users is not error:
                    raise users from error

    def _commit(self) -> None:
        for staged, target, is_folder in self._staged:
            if not is_folder:
                _open_up(staged)
                os.replace(staged, target)
            elif not target.exists():
                _open_up(staged, folder=True)
                os.rename(staged, target)
            else:
                _merge(staged, target)
        self._made = []  # they hold outputs now

    def _discard(self) -> None:
        for staged, _, is_folder in self._staged:
            if is_folder:
                shutil.rmtree(staged, ignore_errors=True)
            else:
                staged.unlink(missing_ok=True)
        for folder in reversed(self._made):
            with contextlib.suppress(OSError):
                folder.rmdir()


def _merge(staged: Path, target: Path) -> None:
    """Move every file of ``staged`` into the existing folder ``target``, replacing namesakes."""
    for item in sorted(staged.rglob("*")):
        dest = target / item.relative_to(staged)
        if item.is_dir() and not item.is_symlink():
            if dest.exists() and not dest.is_dir():
                dest.unlink()
            dest.mkdir(exist_ok=True)
        else:
            if dest.is_dir() and not dest.is_symlink():
                shutil.rmtree(dest)
            os.replace(item, dest)


def provenance() -> dict[str, Any]:
    """Describe what made a file: the software version, its commit and the command line.

    ``commit`` is the git commit of the source the package runs from, when that is a checkout
    (an editable install, or running from the tree; a change not yet committed is marked
    ``-dirty``); left out for an installed wheel, which carries its version only.
    """
    commit = source_commit()
    return {
        "software": f"robot-repertoire {__version__}",
        **({"commit": commit} if commit else {}),  # every value is text: XML attributes too
        "command": command_line(),
    }


def command_line(argv: Sequence[str] | None = None) -> str:
    """The command line as a user would type it again: ``repertoire ...``, not the script's path.

    The console script and ``python -m repertoire`` both read ``repertoire``; any other
    program keeps its own name (a benchmark's ``python benchmarks/x.py`` stays a path).
    """
    argv = list(sys.argv if argv is None else argv)
    if argv:
        first = Path(argv[0])
        if first.name == "repertoire" or (
            first.name == "__main__.py" and first.parent.name == "repertoire"
        ):
            argv[0] = "repertoire"
    return shlex.join(argv)


@functools.cache
def source_commit() -> str | None:
    """The commit of the checkout this package is imported from, or None (see provenance)."""
    here = Path(__file__).resolve().parent

    def git(*args: str) -> str | None:
        try:
            done = subprocess.run(
                ["git", "-C", str(here), *args], capture_output=True, text=True, timeout=5
            )
        except (OSError, subprocess.SubprocessError):
            return None
        return done.stdout.strip() if done.returncode == 0 else None

    if git("ls-files", "--error-unmatch", Path(__file__).name) is None:
        return None  # not a tracked file of a checkout: an installed copy
    commit = git("rev-parse", "HEAD")
    if commit and git("status", "--porcelain", "--untracked-files=no", "--", "."):
        commit += "-dirty"
    return commit


@contextlib.contextmanager
def removed_on_failure(folder: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield ``folder``; if it did not exist before and the block fails, remove what it made.

    For outputs too entangled to stage (a program workspace whose files name each other by
    path): a failed run leaves no new folder behind, though files it rewrote in an existing
    folder stay rewritten (every parameter is checked before such a run starts).
    """
    target = Path(folder)
    fresh = not target.exists() and not target.is_symlink()
    made = missing_folders(target)  # the output folder's missing parents, outermost first
    for parent in made:
        parent.mkdir()
    try:
        yield target
    except BaseException:
        if fresh and target.is_dir() and not target.is_symlink():
            shutil.rmtree(target, ignore_errors=True)
        for parent in reversed(made):
            with contextlib.suppress(OSError):
                parent.rmdir()
        raise
