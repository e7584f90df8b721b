"""One program run at a time on the studio's robot, in a thread, with its events for a live view.

    >>> slot = RunSlot()
    >>> slot.start(run)                  # ProgramRun; BusyError (HTTP 409) while one is running
    >>> slot.events_since(0)             # the executor's events so far
    >>> slot.train(node, path)           # a paused run: teach the node, go on in the thread
    >>> slot.stop()                      # zero command, the run ends "stopped"

The executor blocks until its run pauses or ends, so the slot runs it in a daemon thread and
keeps every event it emits (``ProgramRun.on_event``) in a list that WebSocket clients read from
an index on. Starting while a run is running is refused; a paused or finished run may be
replaced by a new one.
"""

from __future__ import annotations

import logging
import threading
from pathlib import Path
from typing import Any

from repertoire.errors import RepertoireError

log = logging.getLogger(__name__)


class BusyError(RepertoireError):
    """A run is already going on this robot."""


class RunSlot:
    """The studio's one run: its thread, its status and its events."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._changed = threading.Condition(self._lock)
        self.run: Any = None
        self.events: list[dict[str, Any]] = []
        self._thread: threading.Thread | None = None
        self.error = ""

    @property
    def status(self) -> str:
        """The run's status ("none" before the first run; "running" while its thread works)."""
        if self.run is None:
            return "none"
        if self._thread is not None and self._thread.is_alive():
            return "running"
        return str(self.run.status)

    def _record(self, event: dict[str, Any]) -> None:
        with self._changed:
            self.events.append(event)
            self._changed.notify_all()

    def start(self, run: Any) -> None:
        """Start ``run`` (a ProgramRun built without ``on_event``) in the slot's thread."""
        with self._lock:
            if self._thread is not None and self._thread.is_alive():
                raise BusyError("a program is running on this robot; stop it first (409)")
            self.run, self.events, self.error = run, [], ""
            run.on_event = self._record
        self._go(run.start)

    def train(self, node: str, demonstration: Path) -> None:
        """Teach the paused run's ``node`` from a file, then resume it in the thread."""
        if self.run is None or self.status != "paused":
            raise BusyError(f"no paused run to train (the run is {self.status})")
        self.run.train(node, demonstration)
        self._go(self.run.resume)

    def stop(self) -> None:
        """Stop a running run at its next step (the robot gets a zero command)."""
        if self.run is not None:
            self.run.stop()

    def _go(self, call: Any) -> None:
        def work() -> None:
            try:
                call()
            except RepertoireError as exc:  # a run that cannot go on says why; it stays visible
                self.error = str(exc)
                log.warning("the run stopped: %s", exc)
            finally:
                with self._changed:
                    self._changed.notify_all()

        self._thread = threading.Thread(target=work, daemon=True)
        self._thread.start()

    def events_since(self, index: int, timeout: float = 0.0) -> list[dict[str, Any]]:
        """The events from ``index`` on; waits up to ``timeout`` seconds for one if none yet."""
        with self._changed:
            if len(self.events) <= index and timeout > 0 and self.status == "running":
                self._changed.wait(timeout)
            return list(self.events[index:])

    def wait(self, timeout: float) -> str:
        """Wait until the thread is done (paused or finished); the status then."""
        thread = self._thread
        if thread is not None:
            thread.join(timeout)
        return self.status

    def describe(self) -> dict[str, Any]:
        """What ``GET /api/runs/current`` answers."""
        request = getattr(self.run, "request", None)
        return {
            "status": self.status,
            "events": len(self.events),
            "request": request.to_json()
            if request is not None and self.status == "paused"
            else None,
            "error": self.error,
        }
