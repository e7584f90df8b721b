"""One program run at a time on the studio's robot, in one worker thread, with its events.

    >>> slot = RunSlot()
    >>> run = slot.call(lambda: ProgramRun(program, make_robot("open-room", None)))
    >>> slot.start(run)                  # BusyError (HTTP 409) while one is running
    >>> slot.events_since(0)             # the executor's events so far
    >>> slot.train(node, path)           # a paused run: teach the node, go on in the worker
    >>> slot.frame(render)               # the robot's camera, rendered in the worker
    >>> slot.stop()                      # zero command, the run ends "stopped"

The executor blocks until its run pauses or ends, so the slot runs it in a worker thread and
keeps every event it emits (``ProgramRun.on_event``) in a list that WebSocket clients read from
an index on. Everything that touches the robot goes through that *one* thread, for the slot's
whole life: building the robot, starting, teaching (a live demonstration steps the paused
run's robot), resuming and rendering its cameras. MuJoCo's offscreen (EGL) context belongs to
the thread that made it, so a manipulator run started, paused, taught and resumed in one
thread keeps rendering; it also means no two threads ever step one robot. Work is queued as
jobs (``submit``, ``call``); HTTP handlers only wait for their answers.

Starting while a run is running is refused; a paused or finished run may be replaced by a new
one.
"""

from __future__ import annotations

import logging
import queue
import threading
import time
from collections.abc import Callable
from concurrent.futures import Future
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypeVar

from repertoire.errors import RepertoireError

log = logging.getLogger(__name__)

T = TypeVar("T")

FRAME_PERIOD = 0.1  # [s] of wall time between camera frames at most (10 fps)
VIEWER_GRACE = 2.0  # [s] frames are rendered during steps this long after a page asked for one


class BusyError(RepertoireError):
    """A run is already going on this robot."""


@dataclass(frozen=True)
class Frame:
    """One camera picture (encoded, e.g. JPEG) and when it was taken (monotonic seconds)."""

    data: bytes
    taken: float
    media_type: str = "image/jpeg"


class RunSlot:
    """The studio's one run: its worker thread, its status, its events and its camera."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._changed = threading.Condition(self._lock)
        self.run: Any = None
        self.events: list[dict[str, Any]] = []
        self.error = ""
        self._jobs: queue.SimpleQueue[tuple[Callable[[], Any], Future[Any]]] = queue.SimpleQueue()
        self._worker: threading.Thread | None = None
        self._running = False  # a start or resume is queued or going
        self._broke = False  # the run raised: it ended "failed", its error says why
        self._busy = False  # the worker is doing a job
        self._frame: Frame | None = None
        self._render: Callable[[Any], Frame | None] | None = None
        self._viewer_until = 0.0
        self.teaching: Any = None  # the live demonstration going on (run_teach), if any

    # -- the worker ----------------------------------------------------------------------------
    def submit(self, call: Callable[[], T]) -> Future[T]:
        """Queue ``call`` for the worker thread (started on first use); its future answer."""
        future: Future[T] = Future()
        with self._lock:
            if self._worker is None or not self._worker.is_alive():
                self._worker = threading.Thread(target=self._work, name="run-slot", daemon=True)
                self._worker.start()
            self._jobs.put((call, future))
        return future

    def call(self, call: Callable[[], T], timeout: float | None = None) -> T:
        """Run ``call`` in the worker thread and wait for its answer (its exception raised)."""
        return self.submit(call).result(timeout)

    @property
    def in_worker(self) -> bool:
        """Whether the calling thread is the slot's worker."""
        return threading.current_thread() is self._worker

    def _work(self) -> None:
        while True:
            call, future = self._jobs.get()
            if not future.set_running_or_notify_cancel():
                continue
            self._busy = True
            try:
                future.set_result(call())
            except BaseException as exc:  # the caller sees it; the worker goes on
                future.set_exception(exc)
            finally:
                self._busy = False
                with self._changed:
                    self._changed.notify_all()

    # -- the run -------------------------------------------------------------------------------
    @property
    def status(self) -> str:
        """The run's status ("none" before the first run; "running" while it goes)."""
        if self.run is None:
            return "none"
        if self._running:
            return "running"
        if self._broke:
            return "failed"
        return str(self.run.status)

    def _record(self, event: dict[str, Any]) -> None:
        with self._changed:
            self.events.append(event)
            self._changed.notify_all()

    def note(self, event: str, **data: Any) -> None:
        """Add an event of the studio's own (a live demonstration began, ...) to the stream."""
        timestamp = round(float(self.run.t), 4) if self.run is not None else 0.0
        self._record({"event": event, "timestamp": timestamp, **data})

    def start(self, run: Any) -> None:
        """Start ``run`` (a ProgramRun built without ``on_event``) in the worker thread."""
        with self._lock:
            if self._running:
                raise BusyError("a program is running on this robot; stop it first (409)")
            self.run, self.events, self.error = run, [], ""
            self._frame, self._broke = None, False
            run.on_event = self._record
            step = run.send

            def send(action: Any) -> None:  # each control step: a camera frame if one is wanted
                step(action)
                self.tick()

            run.send = send
        self._go(run.start)

    def train(self, node: str, demonstration: Path, *, moved: bool = False) -> None:
        """Teach the paused run's ``node`` from a file, then resume it in the worker.

        ``moved``: the demonstration moved the robot (a live one), so the run goes on from
        where the person left it. The program file (and a database a planned behavior learned
        into) is written back, as ``program train`` does.
        """
        if self.run is None or self.status != "paused":
            raise BusyError(f"no paused run to train (the run is {self.status})")
        run = self.run

        def teach() -> None:
            run.train(node, demonstration)
            if moved:
                now = getattr(run.robot, "observation", None) or run.robot.observe
                run.obs = now()
            if run.program.path is not None:
                run.program.write()
            if run.database_changed and run.database.path is not None:
                run.database.write(run.database.path)

        self.call(teach)
        self._go(run.resume)

    def stop(self) -> None:
        """Stop a running run at its next step (the robot gets a zero command); a live
        demonstration going on is cancelled."""
        teaching, self.teaching = self.teaching, None
        if teaching is not None:
            teaching.cancel()
        if self.run is not None:
            self.run.stop()

    def _go(self, call: Callable[[], Any]) -> None:
        def work() -> None:
            try:
                call()
            except RepertoireError as exc:  # a run that cannot go on says why; it stays visible
                self.error, self._broke = str(exc), True
                log.warning("the run stopped: %s", exc)
                self.note("fault", node=self._where(), message=str(exc))
            except Exception as exc:  # a bug: keep the slot usable and say so
                self.error, self._broke = f"internal error: {exc}", True
                log.exception("the run broke")
            finally:
                with self._changed:
                    self._running = False
                    self._changed.notify_all()

        with self._lock:
            self._running = True
        self.submit(work)

    def _where(self) -> str:
        frames = getattr(self.run, "frames", None)
        return str(frames[-1].path) if frames else "program"

    def events_since(self, index: int, timeout: float = 0.0) -> list[dict[str, Any]]:
        """The events from ``index`` on; waits up to ``timeout`` seconds for one if none yet."""
        with self._changed:
            if len(self.events) <= index and timeout > 0 and self.status == "running":
                self._changed.wait(timeout)
            return list(self.events[index:])

    def wait(self, timeout: float) -> str:
        """Wait until the run is not running (paused or finished); the status then."""
        deadline = time.monotonic() + timeout
        with self._changed:
            while self._running and (left := deadline - time.monotonic()) > 0:
                self._changed.wait(left)
        return self.status

    def describe(self) -> dict[str, Any]:
        """What ``GET /api/runs/current`` answers."""
        request = getattr(self.run, "request", None)
        teaching = self.teaching
        return {
            "status": self.status,
            "events": len(self.events),
            "request": request.to_json()
            if request is not None and self.status == "paused"
            else None,
            "error": self.error,
            "robot": getattr(self.run, "kind", None),
            "program": getattr(getattr(self.run, "program", None), "name", None),
            "teaching": teaching.describe() if teaching is not None else None,
        }

    # -- the camera ----------------------------------------------------------------------------
    def tick(self) -> None:
        """Called in the worker after each robot step: render a frame when a page is watching
        and the last one is older than ``FRAME_PERIOD``."""
        if time.monotonic() > self._viewer_until:
            return
        last = self._frame
        if last is None or time.monotonic() - last.taken >= FRAME_PERIOD:
            self._capture()

    def _capture(self) -> None:
        render, run = self._render, self.run
        if render is None or run is None:
            return
        try:
            frame = render(run.robot)
        except Exception:  # a camera that cannot render must not stop the run
            log.exception("the camera could not render")
            frame = None
        if frame is not None:
            with self._changed:
                self._frame = frame
                self._changed.notify_all()

    def frame(self, render: Callable[[Any], Frame | None], timeout: float = 2.0) -> Frame | None:
        """The robot's camera now: a frame at most ``FRAME_PERIOD`` old, rendered in the worker
        (during the run's steps while it goes, else as a job of its own); None if none came."""
        asked = time.monotonic()
        with self._lock:
            self._render = render
            self._viewer_until = asked + VIEWER_GRACE
            last = self._frame
            if self.run is None:
                return None
        if last is not None and asked - last.taken < FRAME_PERIOD:
            return last
        if not self._busy:
            self.submit(self._capture)
        deadline = asked + timeout
        with self._changed:
            while (self._frame is None or self._frame.taken < asked) and (
                left := deadline - time.monotonic()
            ) > 0:
                self._changed.wait(left)
            return self._frame
