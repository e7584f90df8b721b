"""A person teaching the mobile manipulator live: drive the tool, label the behavior, record.

    >>> session = ManipSession("door", seed=0)      # the robot lives in the session's thread
    >>> session.start(); session.attach()           # stepped at 50 Hz while someone watches
    >>> session.set_keys(["w", "u"])                # keyboard twist (teleop.KEYMAP): x and yaw
    >>> session.set_label("force-following")        # the label column of the next rows
    >>> session.record()                            # a take from the home pose; BusyError if one
    >>> take = session.stop()                       # the take, kept until saved or discarded
    >>> session.save(workspace, "my-door")          # demos/my-door.parquet, as record-manip's
    >>> session.close()

MuJoCo's offscreen (EGL) context belongs to the thread that made it, so one thread owns the
robot: it builds it, steps it at the control rate (paced to the wall clock) and renders the head
and hand (``wrist``) cameras, handing JPEG bytes to the web side. Everything else talks to it
through thread-safe setters and ``updates_since``::

    browser keys / gamepad axes --> set_keys / set_axes --+
    label, gripper button ---------> set_label / ...   ---+--> operator twist (+ behavior fusion)
                                                          |
    session thread: source(obs) -> ManipAction -> robot.step -> obs     (control rate, paced)
          | every step: wrench sample      | every 1/camera_rate s: head + wrist JPEG
          +--> Update(seq, state, wrench samples, frames) --> updates_since(seq) --> WebSocket

A take is ``Recorder(robot, ManipLog()).record`` with the session as command source, so its
table and metadata are exactly what ``repertoire record manip`` writes and ``learn_recognizer``
reads; the take ends when the source says it is ``done`` (``stop`` sets it).
"""

from __future__ import annotations

import logging
import re
import threading
import time
from collections import deque
from dataclasses import dataclass, field
from datetime import UTC, datetime
from typing import TYPE_CHECKING, Any

import numpy as np

import repertoire.world.manipulator  # noqa: F401  (sets MUJOCO_GL before MuJoCo loads)
from repertoire.behaviors.constraints import SEQUENCES, behavior_names, fuse, make_behavior
from repertoire.demonstration.teleop import KEYMAP, KeyboardTwist
from repertoire.errors import ParameterError, RepertoireError
from repertoire.world.manipulator.observation import ManipAction, ManipObservation

if TYPE_CHECKING:
    from repertoire.demonstration.record_manip import ManipRun
    from repertoire.web.workspace import Workspace

log = logging.getLogger(__name__)

AXES = ("vx", "vy", "vz", "wx", "wy", "wz")  # a twist's parts, in order
CAMERAS = ("head", "wrist")  # the head camera and the hand (wrist) camera
MAX_TAKE_SECONDS = 600.0  # [s] a take stops by itself after this long
MAX_BEHIND = 0.25  # [s] a step later than this behind the wall clock is not caught up
NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]{0,63}$")  # a demonstration's name
MAX_LABEL = 64  # [characters] of a free-text label


class BusyError(RepertoireError):
    """The session is recording (a second recorder, or a change that would end the take)."""


class NoTake(RepertoireError):
    """There is no recorded take to save or discard."""


def check_name(name: str) -> str:
    """A demonstration's name (``demos/NAME.parquet``): letters, digits, ``.``, ``_``, ``-``."""
    if not NAME.match(name) or name.endswith(".parquet"):
        raise ParameterError(
            f"{name!r} is not a demonstration name; use 1-64 letters, digits, '.', '_' or '-' "
            "(no folder, no .parquet: it is saved as demos/NAME.parquet)",
            param="name",
        )
    return name


def task_behaviors(task: str) -> list[str]:
    """The behaviors to offer as labels for ``task``: its sequence's first, then the rest."""
    return list(dict.fromkeys([*SEQUENCES.get(task, ()), *behavior_names()]))


@dataclass
class Update:
    """What changed in one control step, for the live view."""

    seq: int
    state: dict[str, Any]
    wrench: list[float]  # (fx, fy, fz, tx, ty, tz) tool frame [N, N m] at state["t"]
    frames: dict[str, bytes] = field(default_factory=dict)  # camera -> JPEG, when rendered


@dataclass
class Take:
    """A finished recording, kept until it is saved or discarded."""

    run: ManipRun
    saved_as: str | None = None

    def summary(self) -> dict[str, Any]:
        """Rows, seconds, labels, and the file it went to."""
        demo = self.run.demonstration
        return {
            "rows": len(demo),
            "seconds": round(self.run.seconds, 2),
            "labels": list(demo.meta.get("labels", [])),
            "saved_as": self.saved_as,
        }


class ManipSession:
    """The manipulator at one task, driven by a person, in a thread that owns the simulator.

    Framework methods: ``start``, ``close``, ``attach``/``detach`` (the thread steps the robot
    while at least one viewer is attached or a take is being recorded), ``record``, ``stop``,
    ``save``, ``discard``. Input setters (``set_keys``, ``set_axes``, ``set_label``,
    ``set_gripper``, ``set_fused``) may be called from any thread.
    """

    def __init__(
        self,
        task: str = "door",
        seed: int = 0,
        *,
        rate: float = 50.0,
        physics_rate: float = 500.0,
        camera_rate: float = 10.0,
        width: int = 320,
        height: int = 240,
        quality: int = 80,
        realtime: bool = True,
    ) -> None:
        """Keep the parameters; ``start`` builds the robot in the session's thread."""
        from repertoire.api import check_seed
        from repertoire.demonstration.record_manip import check_rates
        from repertoire.world.manipulator.layout import TASKS

        if task not in SEQUENCES or task not in TASKS:
            raise ParameterError(
                f"unknown manipulator task {task!r}; choose one of {', '.join(SEQUENCES)}",
                param="task",
            )
        check_rates(rate, physics_rate)
        if not (0 < camera_rate <= rate):
            raise ParameterError(f"camera rate must be in (0, {rate:g}] Hz, got {camera_rate}")
        self.task, self.seed = task, check_seed(seed)
        self.rate, self.physics_rate, self.camera_rate = rate, physics_rate, camera_rate
        self.width, self.height, self.quality = width, height, quality
        self.realtime = realtime
        self._lock = threading.Lock()
        self._changed = threading.Condition(self._lock)
        self._keys = KeyboardTwist()
        self._axes = np.zeros(6)
        self._label = task_behaviors(task)[0]
        self._fused = False
        self._gripper = 1.0  # open
        self._pressed: frozenset[str] = frozenset()
        self._viewers = 0
        self._closing = False
        self._record_asked = False
        self._stop_asked = False  # a stop was asked for ...
        self._stopped = False  # ... and the take's last step (a zero twist) is done
        self._recording = False
        self._take: Take | None = None
        self._take_done = threading.Event()
        self._updates: deque[Update] = deque(maxlen=int(rate * 5))
        self._seq = 0
        self._rows = 0
        self._frames = 0
        self._error = ""
        self._ready = threading.Event()
        self._thread: threading.Thread | None = None
        self._last_state: dict[str, Any] = {}
        self._robot: Any = None  # the MobileManipulator, touched by the session's thread only
        self._next = 0.0  # [s] perf_counter time of the next control step

    # -- framework: the thread ---------------------------------------------------------------
    def start(self, timeout: float = 60.0) -> ManipSession:
        """Start the thread and wait until the robot is built (or RepertoireError)."""
        self._thread = threading.Thread(target=self._main, name=f"manip-{self.task}", daemon=True)
        self._thread.start()
        self._ready.wait(timeout)
        if self._error:
            raise RepertoireError(f"the manipulator did not start: {self._error}")
        return self

    def close(self, timeout: float = 10.0) -> None:
        """End the thread (a take being recorded is stopped and kept in ``take``)."""
        with self._changed:
            self._closing = True
            self._stop_asked = True
            self._changed.notify_all()
        if self._thread is not None:
            self._thread.join(timeout)

    @property
    def alive(self) -> bool:
        """Whether the session's thread runs."""
        return self._thread is not None and self._thread.is_alive()

    def attach(self) -> None:
        """A viewer came: step the robot (the cameras and the plot go live)."""
        with self._changed:
            self._viewers += 1
            self._changed.notify_all()

    def detach(self) -> None:
        """A viewer left; with none left the robot waits (a take goes on until stopped)."""
        with self._changed:
            self._viewers = max(0, self._viewers - 1)
            if self._viewers == 0:
                self._keys.release_all()
                self._axes = np.zeros(6)

    def _main(self) -> None:
        from repertoire.demonstration.record_manip import ManipLog, Recorder, steps_for
        from repertoire.world.manipulator.robot import MobileManipulator

        try:
            robot = MobileManipulator(
                self.task, self.seed, physics_rate=self.physics_rate, control_rate=self.rate
            )
            obs = robot.reset(self.seed)
            self._robot = robot
            self._encode(robot)  # the cameras' first frames; fails now if there is no OpenGL
        except Exception as exc:  # reported by start(), never a dead thread without a word
            self._error = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            self._ready.set()
            return
        self._ready.set()
        self._next = time.perf_counter()
        try:
            while True:
                with self._changed:
                    while not (self._closing or self._record_asked or self._viewers > 0):
                        self._changed.wait()
                        self._next = time.perf_counter()
                    if self._closing:
                        break
                    take = self._record_asked
                    self._record_asked = False
                if take:
                    recorder = Recorder(robot, ManipLog())
                    steps = steps_for(robot, MAX_TAKE_SECONDS)
                    try:
                        run = recorder.record(self, steps=steps, seed=self.seed)
                    finally:
                        with self._changed:
                            self._recording = False
                            self._stop_asked = self._stopped = False
                    with self._changed:
                        self._take = Take(run)
                        self._take_done.set()
                    obs = robot.observation()
                else:
                    obs = robot.step(self(obs))
        except Exception:  # the simulator failed: say so, keep the thread's end clean
            log.exception("the manipulator session failed")
            self._error = "the simulator failed; see the server's log"
        finally:
            with self._changed:
                self._recording = False
                self._take_done.set()
                self._changed.notify_all()
            self._robot = None
            del robot  # its renderers (EGL contexts) are freed in this thread

    # -- the command source (Recorder calls these in the session's thread) -------------------
    def reset(self, seed: int | None = None) -> None:
        """A take begins (``CommandSource``): the inputs stay as the person holds them."""

    @property
    def done(self) -> bool:
        """Whether the take is over (``ManipLog.done`` asks the source): once the step after
        a stop, a zero twist, is logged, so every take ends with the robot told to hold."""
        return self._stopped or self._closing

    def describe(self) -> dict[str, Any]:
        """What drove the take, for the metadata."""
        return {"name": "studio", "device": "keyboard or gamepad", "seed": self.seed}

    def behaviors(self) -> dict[str, dict[str, Any]]:
        """The task's behaviors, with their constraints and parameters, for the metadata."""
        out = {}
        for name in SEQUENCES[self.task]:
            b = make_behavior(name)
            out[name] = {**b.describe(), "params": b.params()}
        return out

    def __call__(self, obs: ManipObservation) -> ManipAction:
        """This step's action from the held input, after waiting for the step's wall time;
        the cameras are rendered here when due, at the state ``obs`` shows."""
        robot_step = 1.0 / self.rate
        if self.realtime:
            now = time.perf_counter()
            if self._next > now:
                time.sleep(self._next - now)
            elif now - self._next > MAX_BEHIND:
                self._next = now
            self._next += robot_step
        with self._lock:
            reading = self._keys.read()
            operator = reading.twist + self._axes
            stopping = self._stop_asked
            if stopping:  # the take's last step: hold still
                operator = np.zeros(6)
                self._stopped = True
            pressed = reading.buttons - self._pressed
            self._pressed = reading.buttons
            if "gripper" in pressed:
                self._gripper = 0.0 if self._gripper > 0.5 else 1.0
            for button in pressed - {"gripper"}:
                names = behavior_names()
                if button.isdigit() and 1 <= int(button) <= len(names):
                    self._label = names[int(button) - 1]
            label, fused, gripper = self._label, self._fused, self._gripper
        twist = operator
        if fused and not stopping and label in behavior_names():
            twist = fuse(make_behavior(label), operator, obs)
        self._publish(obs, operator, label, gripper)
        return ManipAction(twist=twist, gripper=gripper, label=label, operator=operator.copy())

    def _publish(
        self, obs: ManipObservation, operator: np.ndarray, label: str, gripper: float
    ) -> None:
        """The step's state and wrench (and, when due, the cameras) for ``updates_since``."""
        every = max(1, round(self.rate / self.camera_rate))
        robot = self._robot
        frames = self._encode(robot) if robot is not None and self._seq % every == 0 else {}
        state = {
            "t": round(float(obs.t), 3),
            "task": self.task,
            "seed": self.seed,
            "label": label,
            "fused": self._fused,
            "gripper": "open" if gripper > 0.5 else "closed",
            "grasped": obs.grasped,
            "recording": self._recording,
            "rows": self._rows + 1 if self._recording else 0,
            "operator": [round(float(v), 4) for v in operator],
            "ee": [round(float(v), 4) for v in obs.ee_pos],
            "door_angle": _rounded(obs.task.get("door.angle")),
            "wiped": _rounded(obs.task.get("window.wiped")),
            "frames": self._frames + (1 if frames else 0),
            "take": None if self._take is None else self._take.summary(),
        }
        with self._changed:
            if self._recording:
                self._rows += 1
            if frames:
                self._frames += 1
            self._seq += 1
            update = Update(self._seq, state, [round(float(v), 4) for v in obs.wrench], frames)
            self._updates.append(update)
            self._last_state = state
            self._changed.notify_all()

    def _encode(self, robot: Any) -> dict[str, bytes]:
        """Both cameras as JPEG bytes (rendered in the session's thread)."""
        import cv2

        out = {}
        for camera in CAMERAS:
            rgb = robot.render(camera, self.width, self.height)
            bgr = np.ascontiguousarray(rgb[:, :, ::-1])
            ok, jpeg = cv2.imencode(".jpg", bgr, [cv2.IMWRITE_JPEG_QUALITY, self.quality])
            if ok:
                out[camera] = jpeg.tobytes()
        return out

    # -- inputs (any thread) ------------------------------------------------------------------
    def set_keys(self, held: list[str]) -> None:
        """The keys held now (``teleop.KEYMAP`` axes, space for the gripper, 1-6 for B1-B6)."""
        with self._lock:
            self._keys.release_all()
            for key in held[:32]:
                self._keys.press(str(key)[:16])

    def set_axes(self, twist: list[float]) -> None:
        """A gamepad's twist (vx, vy, vz, wx, wy, wz), added to the keys', clipped to the
        keyboard's speeds."""
        values = np.asarray(twist, dtype=float)
        if values.shape != (6,) or not np.isfinite(values).all():
            raise ParameterError(f"a gamepad twist is 6 finite numbers, got {twist!r}")
        limit = np.array([self._keys.linear_speed] * 3 + [self._keys.angular_speed] * 3)
        with self._lock:
            self._axes = np.clip(values, -limit, limit)

    def set_label(self, label: str) -> None:
        """The behavior being demonstrated from the next step on (any name; the task's
        behaviors are offered first)."""
        label = label.strip()
        if not label or len(label) > MAX_LABEL:
            raise ParameterError(f"a label is 1 to {MAX_LABEL} characters, got {label!r}")
        with self._lock:
            self._label = label

    def set_gripper(self, open_: bool) -> None:
        """Open (True) or close the gripper."""
        with self._lock:
            self._gripper = 1.0 if open_ else 0.0

    def set_fused(self, fused: bool) -> None:
        """Whether a known behavior's constraints take over its axes (the paper's fusion: set
        points on constrained axes, the operator's twist on the free ones)."""
        with self._lock:
            self._fused = bool(fused)

    def release(self) -> None:
        """Every input let go: the robot gets a zero twist from the next step."""
        with self._lock:
            self._keys.release_all()
            self._axes = np.zeros(6)

    # -- recording ----------------------------------------------------------------------------
    @property
    def recording(self) -> bool:
        """Whether a take is being recorded."""
        return self._recording or self._record_asked

    @property
    def take(self) -> Take | None:
        """The last finished take (saved or not)."""
        return self._take

    def record(self) -> None:
        """Start a take from the home pose of the session's layout (BusyError while one is
        being recorded). An unsaved previous take is dropped."""
        with self._changed:
            if self._recording or self._record_asked:
                raise BusyError("a demonstration is being recorded; stop it first")
            if not self.alive:
                raise RepertoireError("the manipulator session is not running")
            self._record_asked = True
            self._recording = True
            self._rows = 0
            self._take = None
            self._take_done.clear()
            self._changed.notify_all()

    def stop(self, timeout: float = 10.0) -> Take:
        """End the take (the robot holds still) and return it; NoTake when none is recorded."""
        with self._changed:
            if not (self._recording or self._record_asked):
                if self._take is not None and self._take.saved_as is None:
                    return self._take
                raise NoTake("no demonstration is being recorded; press Record first")
            self._stop_asked = True
            self._changed.notify_all()
        self.release()
        self._take_done.wait(timeout)
        if self._take is None:
            raise RepertoireError(f"the take did not end: {self._error or 'timeout'}")
        return self._take

    def save(self, workspace: Workspace, name: str, *, overwrite: bool = False) -> str:
        """Write the last take as ``demos/NAME.parquet`` (workspace-relative name returned)."""
        take = self._take
        if take is None:
            raise NoTake("no recorded demonstration to save; record one first")
        relative = f"demos/{check_name(name)}.parquet"
        path = workspace.resolve(relative)
        if path.exists() and not overwrite:
            raise BusyError(f"{relative} exists; pick another name")
        path.parent.mkdir(parents=True, exist_ok=True)
        take.run.demonstration.write(path)  # atomically (a temporary file, then a rename)
        take.saved_as = relative
        log.info("saved %s (%d rows)", relative, len(take.run.demonstration))
        return relative

    def save_unsaved(self, workspace: Workspace) -> str | None:
        """Stop a take being recorded and save any unsaved take under an automatic name
        (``demos/unsaved-TASK-YYYYmmdd-HHMMSS.parquet``): what a browser that went away
        leaves. None when there was nothing to keep."""
        if self.recording:
            self.stop(timeout=60.0)  # a cold first take (JIT, caches) may take a while to end
        take = self._take
        if take is None or take.saved_as is not None or len(take.run.demonstration) == 0:
            return None
        stamp = datetime.now(UTC).strftime("%Y%m%d-%H%M%S")
        name = f"unsaved-{self.task}-{stamp}"
        k = 1
        while workspace.resolve(f"demos/{name}.parquet").exists():
            k += 1
            name = f"unsaved-{self.task}-{stamp}-{k}"
        return self.save(workspace, name)

    def discard(self) -> None:
        """Drop the last take."""
        if self.recording:
            raise BusyError("a demonstration is being recorded; stop it first")
        self._take = None

    # -- the live view ------------------------------------------------------------------------
    def updates_since(self, seq: int, timeout: float = 0.5) -> list[Update]:
        """The updates after ``seq`` (waiting up to ``timeout`` s for one); the oldest kept
        are the last five seconds'."""
        with self._changed:
            if not (self._updates and self._updates[-1].seq > seq):
                self._changed.wait(timeout)
            return [u for u in self._updates if u.seq > seq]

    def state(self) -> dict[str, Any]:
        """The last step's state (time, label, gripper, recording, take, ...)."""
        with self._lock:
            state = dict(self._last_state)
            state.update(
                task=self.task,
                seed=self.seed,
                label=self._label,
                fused=self._fused,
                recording=self._recording or self._record_asked,
                take=None if self._take is None else self._take.summary(),
                error=self._error,
                running=self.alive,
            )
        return state


def _rounded(value: float | None) -> float | None:
    return None if value is None or not np.isfinite(value) else round(float(value), 4)


#: The keyboard's axes for the page: key -> (axis name, sign), from ``teleop.KEYMAP``.
KEY_AXES = {key: (AXES[axis], sign) for key, (axis, sign) in KEYMAP.items()}


# -- learning and recognising, from workspace files ------------------------------------------
class LearningJob:
    """Learning a recogniser from workspace demonstrations in a thread, with its progress.

        >>> job = LearningJob(workspace, ["demos/a.parquet", "demos/b.parquet"], "door")
        >>> job.start(); job.wait(); job.describe()["model"]        # 'models/door.model'

    Progress counts the demonstrations read, then fitting, then writing the model
    (``learn_recognizer`` itself reports none): ``done`` of ``total`` steps.
    """

    def __init__(
        self, workspace: Workspace, demonstrations: list[str], name: str, svm: str = "rbf"
    ) -> None:
        """Check the names (OutsideWorkspace, ParameterError); ``start`` does the work."""
        self.workspace = workspace
        self.paths = [workspace.resolve(d) for d in demonstrations]
        missing = [d for d, p in zip(demonstrations, self.paths, strict=True) if not p.is_file()]
        if missing:
            raise FileNotFoundError(missing[0])
        if not demonstrations:
            raise ParameterError("choose at least one demonstration to learn from")
        self.names = list(demonstrations)
        self.model = f"models/{check_name(name)}.model"
        self.svm = svm
        self.done, self.total = 0, len(demonstrations) + 2
        self.status = "waiting"
        self.stage = ""
        self.error = ""
        self.summary: dict[str, Any] | None = None
        self._thread: threading.Thread | None = None

    def start(self) -> LearningJob:
        """Learn in a daemon thread."""
        self.status = "learning"
        self._thread = threading.Thread(target=self._learn, name="learn-recognizer", daemon=True)
        self._thread.start()
        return self

    def wait(self, timeout: float | None = None) -> None:
        """Wait for the job to end."""
        if self._thread is not None:
            self._thread.join(timeout)

    @property
    def running(self) -> bool:
        """Whether the job's thread works."""
        return self._thread is not None and self._thread.is_alive()

    def _learn(self) -> None:
        from repertoire.api import learn_recognizer
        from repertoire.demonstration.dataset import Demonstration

        try:
            demos = []
            for name, path in zip(self.names, self.paths, strict=True):
                self.stage = f"reading {name}"
                demos.append(Demonstration.read(path))
                self.done += 1
            self.stage = f"fitting the {self.svm} SVM on {sum(len(d) for d in demos)} samples"
            learned = learn_recognizer(demos, svm=self.svm)
            self.done += 1
            self.stage = f"writing {self.model}"
            target = self.workspace.resolve(self.model)
            target.parent.mkdir(parents=True, exist_ok=True)
            learned.save(target)  # atomically
            learned.demonstrations = self.names
            self.summary = learned.summary()
            self.done += 1
            self.status, self.stage = "done", ""
        except RepertoireError as exc:
            self.status, self.error = "failed", str(exc)
        except Exception as exc:  # a bad file: one line for the page, the trace in the log
            log.exception("learning a recogniser failed")
            self.status, self.error = "failed", f"{type(exc).__name__}: {exc}"

    def describe(self) -> dict[str, Any]:
        """Status, progress, the model file and its summary (labels, cv score, ...)."""
        return {
            "status": self.status,
            "done": self.done,
            "total": self.total,
            "stage": self.stage,
            "error": self.error,
            "model": self.model,
            "demonstrations": self.names,
            "summary": self.summary,
        }


MAX_SAMPLES = 1500  # per-sample predictions sent to the page at most (evenly thinned)


def recognition_report(workspace: Workspace, model: str, demonstration: str) -> dict[str, Any]:
    """Recognise workspace file ``demonstration`` with ``model``: the per-sample predictions
    (raw SVM labels and voted ones, with the demonstrated labels), the segments and sequence
    (the behavior diagram), the scores, and two files written in ``recognitions/``: the
    paper's Fig. 3-style plot (PNG) and the diagram with its switching conditions (XML)."""
    from pathlib import PurePosixPath

    from repertoire.api import recognize

    model_path, demo_path = workspace.resolve(model), workspace.resolve(demonstration)
    for name, path in ((model, model_path), (demonstration, demo_path)):
        if not path.is_file():
            raise FileNotFoundError(name)
    run = recognize(model_path, demo_path)
    stem = f"{PurePosixPath(demonstration).stem}--{PurePosixPath(model).stem}"
    plot, diagram = f"recognitions/{stem}.png", f"recognitions/{stem}.xml"
    for name in (plot, diagram):
        workspace.resolve(name).parent.mkdir(parents=True, exist_ok=True)
    run.plot(workspace.resolve(plot))  # both atomically
    run.write_diagram(workspace.resolve(diagram))
    rec, demo = run.recognition, run.demonstration
    every = max(1, -(-len(rec.t) // MAX_SAMPLES))
    demonstrated = demo.column("label")[::every].tolist() if demo.has("label") else None
    return {
        **run.summary(),
        "model": model,
        "demonstration": demonstration,
        "plot": plot,
        "diagram": diagram,
        "samples": {
            "every": every,
            "t": [round(float(t), 3) for t in rec.t[::every]],
            "raw": [str(x) for x in rec.raw[::every]],
            "final": [str(x) for x in rec.final[::every]],
            "demonstrated": demonstrated,
        },
    }
