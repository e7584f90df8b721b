"""The studio's workspace: every file the API reads or writes is named relative to it.

    >>> ws = Workspace(Path("lab"))
    >>> ws.resolve("programs/sort.xml")        # lab/programs/sort.xml, inside the workspace
    >>> ws.resolve("../etc/passwd")            # OutsideWorkspace: refused (HTTP 403)

A name is refused when it is absolute, when it climbs out (``..``), or when it resolves outside
through a symlink; the check is on the resolved path, so every trick that ends outside fails
alike. Writes go through a temporary file and a rename (``repertoire.files``), so a browser that
disconnects mid-upload never leaves half a file.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path, PurePosixPath

from repertoire.errors import RepertoireError
from repertoire.files import write_bytes

MAX_UPLOAD = 64 * 1024 * 1024  # [bytes] a file PUT to the workspace at most (HTTP 413 beyond)


class OutsideWorkspace(RepertoireError):
    """A file name that would read or write outside the workspace."""


class TooLarge(RepertoireError):
    """An upload over ``MAX_UPLOAD``."""


@dataclass(frozen=True)
class Workspace:
    """A folder the studio may read and write in, and nothing outside it."""

    root: Path

    def __post_init__(self) -> None:
        object.__setattr__(self, "root", Path(self.root).resolve())
        self.root.mkdir(parents=True, exist_ok=True)

    def resolve(self, name: str) -> Path:
        """The path of workspace file ``name`` (forward slashes), or OutsideWorkspace."""
        pure = PurePosixPath(name)
        if not name or pure.is_absolute() or "\\" in name or ".." in pure.parts:
            raise OutsideWorkspace(
                f"{name!r} is not a path inside the workspace; name files relative to it"
            )
        path = (self.root / pure).resolve()
        if path != self.root and self.root not in path.parents:
            raise OutsideWorkspace(f"{name!r} leads outside the workspace (a symlink?); refused")
        return path

    def read(self, name: str) -> bytes:
        """The content of workspace file ``name``; FileNotFoundError when there is none."""
        path = self.resolve(name)
        if not path.is_file():
            raise FileNotFoundError(name)
        return path.read_bytes()

    def write(self, name: str, data: bytes) -> Path:
        """Write workspace file ``name`` atomically (folders made as needed)."""
        if len(data) > MAX_UPLOAD:
            raise TooLarge(f"{name}: {len(data)} bytes is over the {MAX_UPLOAD} byte limit")
        path = self.resolve(name)
        path.parent.mkdir(parents=True, exist_ok=True)
        return write_bytes(path, data)

    def files(self) -> list[str]:
        """Every file in the workspace, relative, sorted (hidden folders such as .runs left out)."""
        found = []
        for folder, dirs, names in os.walk(self.root):
            dirs[:] = sorted(d for d in dirs if not d.startswith("."))
            for n in names:
                path = Path(folder) / n
                if not n.startswith(".") and self.root in path.resolve().parents:
                    found.append(path.relative_to(self.root).as_posix())
        return sorted(found)
