"""The Teach page's live mobile robot: a person drives it, records, learns fusion, runs a policy.

    >>> session = MobileSession(Workspace(Path("lab")))
    >>> session.open("two-corridors")             # the robot steps at 10 Hz in a thread
    >>> session.subscribe(print)                  # a frame per step: pose, sensors, votes
    >>> session.set_command(1.0, 0.0)             # the keys held: full ahead, no turn
    >>> session.start_recording(); ...; session.stop()
    >>> session.save("keep-left")                 # demos/keep-left.parquet, as `repertoire record`
    >>> session.learn(["demos/keep-left.parquet"], "keep-left", n_particles=200)
    >>> session.learning()["result"]["weights"]   # per context, once done
    >>> session.run_policy("policies/keep-left.json", "t-junction")

It is independent of HTTP (``teach_mobile`` puts it on the web) and stands on the same pieces as
the CLI: a ``DiffDriveRobot`` in a world from ``load_world``, the generic ``Recorder`` with the
navigation step log ``NavLog`` (so a saved demonstration is exactly what ``repertoire record``
writes and ``learn_fusion`` reads), ``learn_fusion`` and a ``FusionPolicy`` driving by itself::

    person's keys --set_command--> HeldCommand --(next control step)--> robot.step
                                        |                                  |
                     Recorder(NavLog) when recording                 frame --> subscribers
                                                                     (pose, laser, sonar,
                                                                      blobs, every vote)

**Pacing.** One thread steps the robot at its control rate (10 Hz). The command the person
holds is read at each step; a *changed* command is applied early, as soon as half a control
period has passed since the last step, and the clock restarts from there, so a key press moves
the robot within about 50 ms and the rate stays 10 Hz while the keys are steady.

**Safety.** ``disconnect`` (the browser went away) sets a zero command; mid-recording it stops
the recording and saves what was recorded under an automatic name (``demos/unsaved-...``),
saying so in ``notice`` and the log. One recording or policy run at a time: a second gets
``BusyError`` (HTTP 409), as does a second learning while one learns.
"""

from __future__ import annotations

import logging
import math
import re
import threading
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np

from repertoire.demonstration.record import NavLog, Recorder, Run, repertoire_for
from repertoire.errors import ParameterError, RepertoireError
from repertoire.web.runs import BusyError
from repertoire.web.workspace import Workspace
from repertoire.world.mobile import DiffDriveRobot
from repertoire.world.observation import STILL, Command, Observation
from repertoire.world.worlds import World

log = logging.getLogger(__name__)

V_MAX = 0.6  # [m/s] forward speed at full stick or a held arrow key
OMEGA_MAX = 1.2  # [rad/s] turn rate at full stick
EARLY = 0.5  # a changed command is applied once this fraction of a period has passed
MAX_RECORD_STEPS = 36_000  # one hour at 10 Hz: a recording longer than this stops by itself
MAX_RUN_STEPS = 6_000
TEACHER = "person (studio)"
NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]{0,63}")
TRACE_POINTS = 60  # posterior trace points per context sent to the page


class MissingFile(RepertoireError):
    """A workspace file the request names is not there (HTTP 404)."""


def check_name(name: str, what: str = "demonstration") -> str:
    """``name`` without a suffix if it is a plain file name, else ParameterError saying why."""
    stem = re.sub(r"\.(parquet|json)$", "", name.strip())
    if not NAME.fullmatch(stem) or ".." in stem:
        raise ParameterError(
            f"{what} name {name!r} must be 1-64 letters, digits, '-', '_' or '.', starting with "
            "a letter or digit (no folders)",
            param="name",
        )
    return stem


class HeldCommand:
    """The command source of a person: the command held now, applied at each control step.

    ``__call__`` waits until the step is due (the pacing above), then returns the held
    command; ``stopping`` makes it return at once with a zero command.
    """

    spec = TEACHER

    def __init__(self, period: float) -> None:
        self.period = period
        self.command = STILL
        self.changed = False
        self.stopping = False
        self.wake = threading.Event()
        self.last_step = time.monotonic()
        self.pressed_at: float | None = None  # when the pending change arrived (monotonic)

    def reset(self, seed: int | None = None) -> None:
        """Nothing to reseed: a person is not random."""

    def hold(self, command: Command) -> None:
        """The person now holds ``command`` (from any thread)."""
        if command != self.command:
            self.command = command
            self.changed = True
            self.pressed_at = time.monotonic()
        self.wake.set()

    def pace(self) -> None:
        """Wait until the next control step is due; a changed command makes it due early."""
        while True:
            self.wake.clear()
            now = time.monotonic()
            due = self.last_step + self.period
            if self.changed:
                due = min(due, self.last_step + EARLY * self.period)
            if self.stopping or now >= due:
                # keep the phase unless the step came early or the loop fell behind
                regular = not self.changed and now - due < self.period
                self.last_step = due if regular else now
                self.changed = False
                return
            self.wake.wait(due - now)

    def __call__(self, obs: Observation) -> Command:
        self.pace()
        return STILL if self.stopping else self.command


class PacedPolicy:
    """A policy driving at the robot's real-time rate, so that a person can watch it."""

    def __init__(self, policy: Any, clock: HeldCommand) -> None:
        self.policy = policy
        self.clock = clock
        self.primitives = policy.primitives
        self.spec = getattr(policy, "spec", "policy")

    def reset(self, seed: int | None = None) -> None:
        self.policy.reset(seed)

    def __call__(self, obs: Observation) -> Command:
        self.clock.pace()
        return STILL if self.clock.stopping else self.policy(obs)


class StoppableLog:
    """``NavLog`` whose run also ends when the session says stop, and which shows each step.

    Delegates every hook to the navigation log; ``done`` (called after each step with the new
    observation) hands that observation to ``shown`` first.
    """

    def __init__(
        self, inner: NavLog, stop: Callable[[], bool], shown: Callable[[Observation], None]
    ) -> None:
        self.inner = inner
        self._stop = stop
        self._shown = shown

    @property
    def schema(self) -> Any:
        return self.inner.schema

    def begin(self, robot: Any, source: Any, obs: Observation) -> None:
        self.inner.begin(robot, source, obs)

    def row(self, obs: Observation, action: Any) -> dict[str, Any]:
        return self.inner.row(obs, action)

    def done(self, robot: Any, source: Any, obs: Observation) -> bool:
        self._shown(obs)
        return self._stop() or self.inner.done(robot, source, obs)

    def metadata(self, robot: Any, source: Any, demo: Any) -> dict[str, Any]:
        return self.inner.metadata(robot, source, demo)

    def result(self, demo: Any, robot: Any, source: Any, obs: Observation) -> Run:
        return self.inner.result(demo, robot, source, obs)


@dataclass
class Learning:
    """The state of one fusion learning: what it learns from, how far it is, what it gave."""

    status: str = "idle"  # idle, learning, done, failed
    fraction: float = 0.0
    demonstrations: list[str] = field(default_factory=list)
    policy: str | None = None
    error: str | None = None
    warnings: list[str] = field(default_factory=list)
    result: dict[str, Any] | None = None

    def describe(self) -> dict[str, Any]:
        """JSON-ready."""
        return {
            "status": self.status,
            "fraction": round(self.fraction, 3),
            "demonstrations": self.demonstrations,
            "policy": self.policy,
            "error": self.error,
            "warnings": self.warnings,
            "result": self.result,
        }


class _Warnings(logging.Handler):
    """Collects the learner's warnings (a demonstration too short, ...) for the page."""

    def __init__(self) -> None:
        super().__init__(logging.WARNING)
        self.messages: list[str] = []

    def emit(self, record: logging.LogRecord) -> None:
        self.messages.append(record.getMessage())


class MobileSession:
    """One mobile robot in one world, driven live: the Teach page's whole state.

    Framework methods (any thread): ``open``, ``set_command``, ``start_recording``, ``stop``,
    ``save``, ``run_policy``, ``learn``, ``disconnect``, ``close``; ``subscribe`` gets a
    callback called from the stepping thread with every frame (a JSON-ready dict).
    """

    def __init__(
        self, workspace: Workspace, *, rate: float = 10.0, sensor_noise: float = 0.01
    ) -> None:
        self.workspace = workspace
        self.rate = float(rate)
        self.sensor_noise = float(sensor_noise)
        self.world: World | None = None
        self.world_id = ""  # the world's name as asked (a built-in name or a workspace file)
        self.robot: DiffDriveRobot | None = None
        self.mode = "idle"  # idle, driving, recording, running
        self.notice: str | None = None  # the last thing the person should know
        self.pending: Run | None = None  # the last recording, not saved yet
        self.last_run: dict[str, Any] | None = None  # the last policy run's figures
        self.rows = 0  # rows of the recording or run going on
        self.frames = 0
        self._held = HeldCommand(1.0 / self.rate)
        self._lock = threading.RLock()
        self._thread: threading.Thread | None = None
        self._closing = False
        self._job: tuple[str, Any] | None = None
        self._stop_job = False
        self._subscribers: dict[int, Callable[[dict[str, Any]], None]] = {}
        self._next_id = 0
        self._display = repertoire_for(None)
        self._learning = Learning()
        self._learner: threading.Thread | None = None

    # -- the world -----------------------------------------------------------------------------
    def load(self, world: str) -> World:
        """A built-in world by name, or a ROS map YAML in the workspace (``maps/x.yaml``)."""
        import repertoire as rp

        if world.lower().endswith((".yaml", ".yml")):
            path = self.workspace.resolve(world)
            if not path.is_file():
                raise MissingFile(f"no map {world} in the workspace")
            return rp.load_world(path)
        return rp.load_world(world)

    def open(self, world: str) -> dict[str, Any]:
        """Put the robot at the start of ``world`` and drive it live (BusyError mid-recording)."""
        with self._lock:
            if self.mode in ("recording", "running"):
                raise BusyError(f"the robot is {self.mode}; stop it before changing the world")
            loaded = self.load(world)
            robot = DiffDriveRobot(loaded, rate=self.rate, sensor_noise=self.sensor_noise)
            robot.reset(seed=0)
            self.world, self.world_id, self.robot = loaded, world, robot
            self._display = repertoire_for(None)
            self._held.hold(STILL)
            self._ensure_thread()
            return self.describe_world()

    def describe_world(self) -> dict[str, Any]:
        """What the page draws once per world: extent, targets, start and the sensors' layout."""
        if self.world is None or self.robot is None:
            raise MissingFile("no world is open; open one first")
        grid, spec = self.world.grid, self.robot.spec
        return {
            "world": self.world_id,
            "name": self.world.name,
            "description": self.world.description,
            "bounds": [float(v) for v in grid.bounds],
            "resolution": float(grid.resolution),
            "shape": list(grid.shape),
            "targets": [{"x": t.x, "y": t.y, "color": t.color} for t in self.world.targets],
            "start": [float(v) for v in self.world.start_pose()],
            "robot": {"name": spec.name, "length": spec.length, "width": spec.width},
            "laser": {
                "origin": list(spec.laser.origin),
                "angles": [round(float(a), 4) for a in spec.laser.angles],
                "max_range": spec.laser.max_range,
            },
            "sonar": {
                "origins": [list(o) for o in spec.sonar.origins],
                "angles": [round(float(a), 4) for a in spec.sonar.angles],
                "cone": spec.sonar.cone,
                "max_range": spec.sonar.max_range,
            },
            "rate": self.rate,
        }

    def map_png(self) -> bytes:
        """The map as a PNG, one pixel a cell, top row the highest y: dark where blocked."""
        import io

        from PIL import Image

        if self.world is None:
            raise MissingFile("no world is open; open one first")
        blocked = np.flipud(self.world.grid.blocked)
        pixels = np.where(blocked, 60, 250).astype(np.uint8)
        out = io.BytesIO()
        Image.fromarray(pixels, mode="L").save(out, format="PNG")
        return out.getvalue()

    # -- driving -------------------------------------------------------------------------------
    def set_command(self, forward: float, turn: float) -> Command:
        """Hold a command: ``forward`` and ``turn`` in [-1, 1] (a stick's axes, or keys as
        -1/0/1), scaled to ``V_MAX`` and ``OMEGA_MAX``; applied at the next control step."""
        if not (math.isfinite(forward) and math.isfinite(turn)):
            raise ParameterError("forward and turn must be finite numbers in [-1, 1]")
        forward, turn = (min(1.0, max(-1.0, float(a))) for a in (forward, turn))
        command = Command(forward * V_MAX, turn * OMEGA_MAX)
        self._held.hold(command)
        return command

    def start_recording(self) -> None:
        """Record from where the robot is, at every control step, until ``stop`` (or the goal)."""
        with self._lock:
            if self.robot is None:
                raise MissingFile("no world is open; pick one before recording")
            self._refuse_if_busy()
            self.notice = None
            if self.pending is not None:  # never lose a recording: keep the unsaved one
                self.notice = f"the last recording was not saved; it is {self._keep_pending()}"
            self.rows = 0
            self._start_job("recording", None)

    def run_policy(
        self, policy: str, world: str, *, steps: int = 600, seed: int = 0
    ) -> dict[str, Any]:
        """Let workspace policy file ``policy`` drive in ``world`` from its start, live."""
        from repertoire.behaviors.policy import FusionPolicy

        if not (isinstance(steps, int) and 1 <= steps <= MAX_RUN_STEPS):
            raise ParameterError(f"steps must be a whole number in 1..{MAX_RUN_STEPS}")
        with self._lock:
            self._refuse_if_busy()
            path = self.workspace.resolve(policy)
            if not path.is_file():
                raise MissingFile(f"no policy {policy} in the workspace")
            loaded = FusionPolicy.load(path)
            where = self.load(world)
            robot = DiffDriveRobot(where, rate=self.rate, sensor_noise=self.sensor_noise)
            self.world, self.world_id, self.robot = where, world, robot
            self._display = repertoire_for(loaded)
            self.notice = None
            self.rows = 0
            self._start_job("running", (loaded, policy, steps, seed))
            return self.describe_world()

    def stop(self, timeout: float = 5.0) -> dict[str, Any]:
        """End the recording or the run going on (the robot gets a zero command)."""
        self._held.hold(STILL)
        with self._lock:
            busy = self.mode in ("recording", "running")
            if busy:
                self._stop_job = True
                self._held.stopping = True
                self._held.wake.set()
        if busy:
            deadline = time.monotonic() + timeout
            while self.mode in ("recording", "running") and time.monotonic() < deadline:
                time.sleep(0.01)
        return self.describe()

    def save(self, name: str, *, overwrite: bool = False) -> dict[str, Any]:
        """Write the last recording as ``demos/NAME.parquet`` in the workspace."""
        stem = check_name(name)
        with self._lock:
            if self.pending is None:
                raise MissingFile("no recording to save; record one first")
            target = f"demos/{stem}.parquet"
            path = self.workspace.resolve(target)
            if path.exists() and not overwrite:
                raise BusyError(f"{target} exists; choose another name or overwrite it")
            run = self.pending
            self._write(run, target)
            self.pending = None
            self.notice = f"saved {len(run.demonstration)} rows as {target}"
            return {"saved": target, "rows": len(run.demonstration), "summary": run.summary()}

    def _write(self, run: Run, target: str) -> None:
        path = self.workspace.resolve(target)  # confined to the workspace
        path.parent.mkdir(parents=True, exist_ok=True)
        run.demonstration.write(path)  # atomic: a temporary file and a rename

    def disconnect(self) -> None:
        """The browser went away: zero command; a recording stops and is kept (auto-named)."""
        self._held.hold(STILL)
        if self.mode == "recording":
            log.warning("the browser went away mid-recording: stopping the robot")
            self.stop()
        elif self.mode == "running":
            log.warning("the browser went away mid-run: stopping the robot")
            self.stop()
        with self._lock:
            if self.pending is not None:
                rows = len(self.pending.demonstration)
                target = self._keep_pending()
                self.notice = f"the browser went away; the recording ({rows} rows) is {target}"
                log.warning("%s", self.notice)

    def _keep_pending(self) -> str:
        """Save the unsaved recording under an automatic name; the name."""
        assert self.pending is not None
        stamp = datetime.now(UTC).strftime("%Y%m%d-%H%M%S")
        target, n = f"demos/unsaved-{stamp}.parquet", 1
        while self.workspace.resolve(target).exists():
            n += 1
            target = f"demos/unsaved-{stamp}-{n}.parquet"
        self._write(self.pending, target)
        self.pending = None
        return target

    def describe(self) -> dict[str, Any]:
        """The session's state, JSON-ready (the page's status line)."""
        return {
            "mode": self.mode,
            "world": self.world_id or None,
            "rows": self.rows,
            "notice": self.notice,
            "pending": None
            if self.pending is None
            else {"rows": len(self.pending.demonstration), "summary": self.pending.summary()},
            "last_run": self.last_run,
            "command": list(self._held.command),
        }

    # -- frames --------------------------------------------------------------------------------
    def subscribe(self, callback: Callable[[dict[str, Any]], None]) -> int:
        """Call ``callback(frame)`` with every frame from now on; returns a token."""
        with self._lock:
            self._next_id += 1
            self._subscribers[self._next_id] = callback
            return self._next_id

    def unsubscribe(self, token: int) -> None:
        with self._lock:
            self._subscribers.pop(token, None)

    @property
    def watchers(self) -> int:
        return len(self._subscribers)

    def frame(self, obs: Observation) -> dict[str, Any]:
        """One step for the canvas: pose, command, sensors and every primitive's vote."""
        votes = []
        for primitive in self._display:
            holds, direction = primitive.evaluate(obs)
            votes.append(
                {
                    "name": primitive.name,
                    "active": bool(holds),
                    "x": round(float(direction[0]), 3),
                    "y": round(float(direction[1]), 3),
                }
            )
        return {
            "type": "frame",
            "world": self.world_id,
            "mode": self.mode,
            "t": round(float(obs.t), 2),
            "pose": [round(float(v), 4) for v in obs.pose],
            "command": [round(float(c), 3) for c in self._held.command],
            "velocity": [round(float(c), 3) for c in obs.velocity],
            "laser": [round(float(r), 2) for r in obs.laser],
            "sonar": [round(float(r), 2) for r in obs.sonar],
            "blobs": [
                {"color": b.color, "bearing": round(b.bearing, 3), "range": round(b.range, 2)}
                for b in obs.blobs
            ],
            "votes": votes,
            "collision": bool(obs.collision),
            "rows": self.rows,
            "sent": time.time(),
        }

    def _show(self, obs: Observation) -> None:
        self.frames += 1
        with self._lock:
            subscribers = list(self._subscribers.values())
        if not subscribers:
            return
        frame = self.frame(obs)
        for callback in subscribers:
            try:
                callback(frame)
            except Exception:  # a subscriber's failure must not stop the robot
                log.exception("a frame subscriber failed")

    # -- the stepping thread -------------------------------------------------------------------
    def _refuse_if_busy(self) -> None:
        if self.mode == "recording":
            raise BusyError("a recording is going on on this robot; stop it first")
        if self.mode == "running":
            raise BusyError("a policy is driving this robot; stop it first")

    def _start_job(self, mode: str, job: Any) -> None:
        self._stop_job = False
        self._held.stopping = False
        self._job = (mode, job)
        self.mode = mode
        self._held.wake.set()
        self._ensure_thread()

    def _ensure_thread(self) -> None:
        if self._thread is None or not self._thread.is_alive():
            self._closing = False
            self._thread = threading.Thread(target=self._work, name="teach-mobile", daemon=True)
            self._thread.start()
        if self.mode == "idle":
            self.mode = "driving"

    def _work(self) -> None:
        while not self._closing:
            job, self._job = self._job, None
            try:
                if job is not None and job[0] == "recording":
                    self._record()
                elif job is not None and job[0] == "running":
                    self._run(*job[1])
                else:
                    self._drive_step()
            except Exception as exc:  # the page hears of it; the thread keeps the robot safe
                log.exception("the mobile robot's loop failed")
                self.notice = f"stopped: {exc}"
            finally:
                if job is not None:
                    with self._lock:
                        self._held.stopping = False
                        self.mode = "idle" if self._closing else "driving"
        self.mode = "idle"

    def _drive_step(self) -> None:
        robot = self.robot
        if robot is None:
            self._held.wake.wait(0.1)
            return
        self._held.pace()
        command = STILL if self._held.stopping else self._held.command
        if self._closing or self._job is not None or robot is not self.robot:
            return
        self._show(robot.step(command))

    def _record(self) -> None:
        robot = self.robot
        assert robot is not None
        # the recording's clock and counters start where Record was pressed; the motion goes on
        robot.t, robot.steps, robot.collisions = 0.0, 0, 0
        step_log = StoppableLog(NavLog(repertoire_for(None)), lambda: self._stop_job, self._show)
        run = Recorder(robot, step_log).record(
            self._held,
            steps=MAX_RECORD_STEPS,
            meta={"teacher": TEACHER},
            on_step=self._count,
            reset=False,
        )
        with self._lock:
            self.pending = run
            self.notice = (
                f"recorded {len(run.demonstration)} rows"
                + (" (reached the goal)" if run.reached_goal else "")
                + "; name it and save"
            )
        log.info("recorded %d rows in %s", len(run.demonstration), robot.world.name)

    def _run(self, policy: Any, name: str, steps: int, seed: int) -> None:
        robot = self.robot
        assert robot is not None
        source = PacedPolicy(policy, self._held)
        step_log = StoppableLog(NavLog(repertoire_for(policy)), lambda: self._stop_job, self._show)
        self._held.last_step = time.monotonic()
        run = Recorder(robot, step_log).record(
            source, steps=steps, seed=seed, meta={"teacher": f"policy:{name}"}, on_step=self._count
        )
        self.last_run = {"policy": name, "world": self.world_id, **run.summary()}
        self.notice = (
            f"{name} drove {run.steps} steps in {self.world_id}: "
            + ("reached the goal" if run.reached_goal else "did not reach a goal")
            + f", {run.collisions} collisions"
        )

    def _count(self, rows: int, steps: int) -> None:
        self.rows = rows

    def attach(self) -> None:
        """Someone watches: step the open world again (after ``pause``)."""
        with self._lock:
            if self.robot is not None and not self._closing:
                self._ensure_thread()
            elif self.robot is not None:
                self._thread_join()
                self._ensure_thread()

    def pause(self) -> None:
        """Nobody watches: stop stepping (the robot keeps its world and pose)."""
        self.close()

    def _thread_join(self) -> None:
        if self._thread is not None:
            self._thread.join(5.0)

    def close(self) -> None:
        """Stop whatever goes on (zero command) and end the stepping thread."""
        self.stop()
        self._closing = True
        self._held.wake.set()
        if self._thread is not None:
            self._thread.join(5.0)
        self.mode = "idle"

    # -- learning ------------------------------------------------------------------------------
    def learn(
        self,
        demonstrations: Sequence[str],
        name: str,
        *,
        n_particles: int = 1000,
        seed: int = 0,
        params: Mapping[str, Any] | None = None,
    ) -> dict[str, Any]:
        """Learn fusion from workspace demonstrations in a thread; ``policies/NAME.json``."""
        stem = check_name(name, "policy")
        if not demonstrations:
            raise ParameterError("choose at least one demonstration to learn from")
        paths = []
        for demo in demonstrations:
            path = self.workspace.resolve(demo)
            if not path.is_file():
                raise MissingFile(f"no demonstration {demo} in the workspace")
            paths.append(path)
        with self._lock:
            if self._learning.status == "learning":
                raise BusyError("a learning is going on; wait for it to finish")
            self._learning = Learning(
                "learning", 0.0, list(demonstrations), f"policies/{stem}.json"
            )
            self._learner = threading.Thread(
                target=self._learn,
                args=(paths, {"n_particles": n_particles, "random_state": seed, **(params or {})}),
                name="teach-mobile-learn",
                daemon=True,
            )
            self._learner.start()
            return self._learning.describe()

    def learning(self) -> dict[str, Any]:
        """The learning's status, fraction done, warnings and, once done, its result."""
        return self._learning.describe()

    def wait_learning(self, timeout: float = 60.0) -> dict[str, Any]:
        """Wait for the learning going on (tests, scripts)."""
        if self._learner is not None:
            self._learner.join(timeout)
        return self.learning()

    def _learn(self, paths: list[Path], params: dict[str, Any]) -> None:
        import repertoire as rp

        state = self._learning
        assert state.policy is not None
        warnings = _Warnings()
        learner_log = logging.getLogger("repertoire.learning")
        learner_log.addHandler(warnings)

        def progress(done: int, total: int) -> None:
            state.fraction = done / total if total else 1.0

        try:
            learned = rp.learn_fusion(paths, progress=progress, **params)
            path = self.workspace.resolve(state.policy)
            path.parent.mkdir(parents=True, exist_ok=True)
            learned.save(path)  # atomic, like every file the library writes
            state.result = {**learned.summary(), **fusion_tables(learned.estimator)}
            state.fraction, state.status = 1.0, "done"
        except RepertoireError as exc:
            state.error, state.status = str(exc), "failed"
        except Exception as exc:  # a bug: the page hears of it, the log has the traceback
            log.exception("learning fusion failed")
            state.error, state.status = f"learning failed: {exc}", "failed"
        finally:
            learner_log.removeHandler(warnings)
            state.warnings = warnings.messages


def context_label(context: frozenset[str], names: Sequence[str]) -> str:
    """A context as the report writes it: ``{avoid, wander}`` in the primitives' order."""
    return "{" + ", ".join(n for n in names if n in context) + "}"


def fusion_tables(estimator: Any) -> dict[str, Any]:
    """The learned weights per context (rows by samples, most first) and the particle
    posterior: per context the final weights with their spread and a thinned per-step trace."""
    names = list(estimator.primitives_)
    ranked = sorted(estimator.contexts_, key=lambda c: -estimator.contexts_[c].n_samples)
    weights = []
    for i, context in enumerate(ranked):
        fit = estimator.contexts_[context]
        weights.append(
            {
                "id": f"C{i + 1}",
                "context": context_label(context, names),
                "active": [n for n in names if n in context],
                "weights": {n: round(float(w), 3) for n, w in fit.weights.items()},
                "spread": {n: round(float(s), 3) for n, s in fit.spread.items()},
                "samples": int(fit.n_samples),
                "agreement": round(float(fit.agreement), 3),
                "uses_default": bool(fit.uses_default),
            }
        )
    posterior = []
    trace = getattr(estimator, "posterior_", {}) or {}
    ids = {c: f"C{i + 1}" for i, c in enumerate(ranked)}
    for context in ranked:
        if context not in trace:
            continue
        p = trace[context]
        steps = len(p.estimates)
        keep = np.unique(np.linspace(0, steps - 1, min(steps, TRACE_POINTS)).astype(int))
        posterior.append(
            {
                "id": ids[context],
                "context": context_label(context, names),
                "names": list(p.names),
                "steps": int(steps),
                "step": keep.tolist(),
                "estimates": np.round(p.estimates[keep], 3).tolist(),
                "spread": np.round(p.spread[keep], 3).tolist(),
            }
        )
    return {"weights": weights, "posterior": posterior}
