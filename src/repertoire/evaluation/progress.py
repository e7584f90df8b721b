"""A counter of finished pieces of work that reports ``progress(done, total)`` after each.

    >>> tick = Ticker(total=3, progress=lambda done, total: print(f"{done}/{total}"))
    >>> tick()
    1/3

Experiments count their demonstrations, trainings and test runs with it, so a progress bar
(the CLI's, the studio's) advances as they finish.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass


@dataclass
class Ticker:
    """Counts finished pieces of work; calls ``progress(done, total)`` after each, if given."""

    total: int
    progress: Callable[[int, int], None] | None = None
    done: int = 0

    def __call__(self) -> None:
        """One more piece finished."""
        self.done += 1
        if self.progress is not None:
            self.progress(self.done, self.total)
