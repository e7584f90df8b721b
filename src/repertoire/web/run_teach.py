"""Teaching a paused run live from the Run page, feedback on its behaviors, and its camera.

A run pauses when an untrained primitive asks for a demonstration (``TrainingRequest``). The
page then gives it on the paused run's own robot, from where the program left it, as the
programs paper's person does (``RoomPerson`` is the scripted model of the same skills). Under
``/api/runs/current``:

=================================  =============================================================
``POST teach/start`` ``{}``        a live demonstration of the request's kind begins (for the
                                   live kinds below the robot is stepped in real time)
``POST teach/drive``               ``{"v": 0.4, "omega": 0}``: the held arrow keys' twist
                                   (drive); zero after ``DEADMAN`` s without one
``POST teach/target``              ``{"u": .5, "v": .4, "height": 0}``: where the hand drags the
                                   gripper to (drag-arm): a point of the head camera's picture
                                   (0..1 across and down) on the level of the tool's start
                                   raised by ``height`` [m]; or ``{"x", "y", "z"}`` in the world;
                                   ``{"gripper": 0|1}`` closes or opens it there
``POST teach/key``                 ``{"key": "left"}``: one arrow key press (point-camera): the
                                   head turns one step at once
``POST teach/capture``             ``{"what": "background", "object": "rice"}``: the object
                                   lifted away, the background captured; then ``{"what":
                                   "object"}``: put back, captured again, its model trained
                                   (show-object); ``{"what": "view"}`` (show-image, show-view)
``POST teach/finish`` ``{}``       the demonstration is written to ``training/live-...``, trains
                                   the node, and the run resumes from where the robot is
``POST teach/cancel`` ``{}``       it is dropped; the run stays paused
``POST feedback``                  ``{"behavior": "GO_TO_KITCHEN", "penalty": 1}``: skill
                                   refinement through ``program_api.feedback`` (the cost halves
                                   or doubles, the database file is written back)
``GET camera``                     the robot's camera as a JPEG, at most ``FRAME_PERIOD`` old:
                                   the manipulator's head camera; the mobile robot's map
=================================  =============================================================

Each kind's file is what the primitive's ``train`` reads: a ``record nav`` or manipulator
recording (drive, drag-arm: ``Recorder.record(reset=False)`` with a command source reading the
page's latest command, paced to the robot's rate in wall time), a ``t,key`` CSV (point-camera),
an object ``.model`` from the two pictures (show-object, ``model_from_segmentation``), a PNG
(show-image: the head camera; show-view: the hand camera). Every step runs as a job of the
slot's worker thread, the thread that runs the program and owns the renderer, so the robot is
never stepped from two threads. Answers: 409 when there is no paused run or no live
demonstration, 400 with the engine's message when a demonstration cannot train the node.
"""

from __future__ import annotations

import logging
import math
import re
import tempfile
import threading
import time
from collections.abc import Callable
from concurrent.futures import Future
from concurrent.futures import TimeoutError as FutureTimeout
from pathlib import Path
from typing import Any, Literal

import numpy as np
from fastapi import APIRouter, HTTPException, Response
from pydantic import BaseModel, Field

from repertoire.errors import RepertoireError
from repertoire.web.runs import BusyError, Frame, RunSlot
from repertoire.web.workspace import Workspace

log = logging.getLogger(__name__)

#: the request kinds the page demonstrates with the robot stepping meanwhile
STEPPED = ("drive", "drag-arm", "point-camera")
#: the kinds made of pictures taken on the page's word
CAPTURED = ("show-object", "show-image", "show-view")
DEADMAN = 0.6  # [s] without a drive command, the twist falls to zero
MAX_DEMONSTRATION = 300.0  # [s] of robot time a live demonstration may last
MOBILE_LIMITS = (0.5, 1.2)  # [m/s, rad/s] the page's twist is clipped to (mobile robot)
BASE_LIMITS = (0.3, 0.6)  # [m/s, rad/s] the manipulator's base (its cruise speed and turn)
MAX_REACH = 0.6  # [m] a drag target farther than this from the tool's start is refused
MAP_SIZE = 480  # [px] the longer side of the mobile robot's map view
CAMERA_SIZE = (320, 240)  # [px] the manipulator's head camera view
JPEG_QUALITY = 80
SETTLE_STEPS = 5  # control steps the robot stands still before a picture is taken


class DriveCommand(BaseModel):
    """The twist of the held arrow keys: forward speed [m/s] and turn rate [rad/s, + left]."""

    v: float = Field(0.0, ge=-5.0, le=5.0)
    omega: float = Field(0.0, ge=-10.0, le=10.0)


class TargetCommand(BaseModel):
    """Where the hand drags the gripper: a point of the head camera's picture (``u`` across,
    ``v`` down, 0..1) on the tool's starting level raised by ``height``, or a world point."""

    u: float | None = Field(None, ge=0.0, le=1.0)
    v: float | None = Field(None, ge=0.0, le=1.0)
    height: float = Field(0.0, ge=-0.5, le=0.5, description="[m] above the tool's start")
    x: float | None = Field(None, ge=-50.0, le=50.0)
    y: float | None = Field(None, ge=-50.0, le=50.0)
    z: float | None = Field(None, ge=-5.0, le=5.0)
    gripper: float | None = Field(None, ge=0.0, le=1.0, description="1 open, 0 closed")


class KeyCommand(BaseModel):
    """One arrow key press for the pan-tilt head."""

    key: Literal["left", "right", "up", "down"]


class CaptureCommand(BaseModel):
    """A picture for a show-* demonstration."""

    what: Literal["background", "object", "view"]
    object: str | None = Field(None, max_length=100, description="which object (show-object)")


class FeedbackQuery(BaseModel):
    """A reward or penalty for behavior ``behavior`` of the run's database."""

    behavior: str = Field(max_length=200)
    reward: float = Field(0.0, ge=0.0, le=100.0)
    penalty: float = Field(0.0, ge=0.0, le=100.0)


class LiveDemonstration:
    """A live demonstration going on: the page's latest commands, and how it should end."""

    def __init__(self, node: str, kind: str, limits: tuple[float, float]) -> None:
        self.node, self.kind, self.limits = node, kind, limits
        self.started = time.monotonic()
        self.steps = 0
        self.over = threading.Event()  # finish or cancel asked
        self.cancelled = False
        self.future: Future[Any] | None = None
        self._lock = threading.Lock()
        self._twist = (0.0, 0.0)
        self._commanded = 0.0
        self.aim: TargetCommand | None = None  # drag-arm: the page's latest target
        self.target: np.ndarray | None = None  # ... as a world point (set in the worker)
        self.gripper: float | None = None
        self.tool: list[float] | None = None  # where the tool is (drag-arm)
        self.presses: list[Any] = []  # point-camera: KeyPress list
        self.t0 = 0.0  # robot time at the start
        self.now = 0.0  # robot time now
        self.head: list[float] | None = None
        self.pictures: dict[str, np.ndarray] = {}  # show-object: the background
        self.shown: str | None = None  # the object lifted away
        self.where: tuple[float, float, float] | None = None  # where it was: x, y, yaw

    def drive(self, v: float, omega: float) -> tuple[float, float]:
        """Take the page's twist, clipped to the robot's limits; the twist kept."""
        vmax, wmax = self.limits
        twist = (float(np.clip(v, -vmax, vmax)), float(np.clip(omega, -wmax, wmax)))
        with self._lock:
            self._twist, self._commanded = twist, time.monotonic()
        return twist

    def twist(self) -> tuple[float, float]:
        """The twist to send now: the latest, or zero once the page has gone quiet."""
        with self._lock:
            if time.monotonic() - self._commanded > DEADMAN:
                return (0.0, 0.0)
            return self._twist

    def finish(self) -> None:
        self.over.set()

    def cancel(self) -> None:
        self.cancelled = True
        self.over.set()

    def describe(self) -> dict[str, Any]:
        out: dict[str, Any] = {
            "node": self.node,
            "kind": self.kind,
            "steps": self.steps,
            "seconds": round(time.monotonic() - self.started, 2),
        }
        if self.kind == "drag-arm":
            out["tool"] = self.tool
            out["target"] = (
                None if self.target is None else [round(float(v), 4) for v in self.target]
            )
        if self.kind == "point-camera":
            out["presses"] = len(self.presses)
            out["head"] = self.head
        if self.kind == "show-object":
            out["captured"] = sorted(self.pictures)
            out["object"] = self.shown
        return out


class _Paced:
    """Keeps a live demonstration at the robot's rate in wall time (a person watches the robot
    move as fast as it really would) and renders the page's camera frames meanwhile."""

    def __init__(self, live: LiveDemonstration, dt: float, slot: RunSlot) -> None:
        self.live, self.dt, self.slot = live, dt, slot
        self._clock = time.monotonic()

    def reset(self, seed: int | None = None) -> None:
        self._clock = time.monotonic()

    @property
    def done(self) -> bool:
        """Whether the page has said finish (a recording step log asks)."""
        return self.live.over.is_set()

    def pace(self, obs: Any) -> None:
        self._clock += self.dt
        wait = self._clock - time.monotonic()
        if wait > 0:
            time.sleep(wait)
        else:
            self._clock = time.monotonic()  # behind (a slow step): do not race to catch up
        self.slot.tick()
        self.live.steps += 1
        self.live.now = float(obs.t)


class _KeySource(_Paced):
    """The page's arrow keys driving the base: the latest twist each step."""

    spec = "studio-keys"

    def __init__(self, live: LiveDemonstration, dt: float, slot: RunSlot, manipulator: bool):
        super().__init__(live, dt, slot)
        self.manipulator = manipulator

    def __call__(self, obs: Any) -> Any:
        self.pace(obs)
        v, omega = self.live.twist()
        if self.manipulator:
            from repertoire.world.manipulator.observation import ManipAction

            return ManipAction(twist=np.zeros(6), base=np.array([v, 0.0, omega]), label="drive")
        from repertoire.world.observation import Command

        return Command(v, omega)


def image_point_on_level(
    position: np.ndarray,
    rotation: np.ndarray,
    fovy_deg: float,
    aspect: float,
    u: float,
    v: float,
    level: float,
) -> np.ndarray | None:
    """Where the camera ray through picture point (``u`` across, ``v`` down, 0..1) meets the
    horizontal plane z = ``level`` (world); None if it never does (looking away from it).

    ``position`` and ``rotation`` (world <- camera) in MuJoCo's convention: the camera looks
    along its -z, +y up and +x right in the picture (``MobileManipulator.camera_pose``).
    """
    half = math.tan(math.radians(fovy_deg) / 2.0)
    ray = rotation @ np.array([(2 * u - 1) * half * aspect, (1 - 2 * v) * half, -1.0])
    if abs(ray[2]) < 1e-9:
        return None
    t = (level - position[2]) / ray[2]
    return None if t <= 0 else position + t * ray


class _LiveHand(_Paced):
    """The page's mouse as the person's hand on the gripper (``hand_drag.HandDrag``'s live
    twin): a saturated spring pulls the tool toward the dragged target and a twist holds its
    starting orientation; the robot yields through its wrist sensor and admittance law."""

    spec = "studio-hand"

    def __init__(self, live: LiveDemonstration, robot: Any, slot: RunSlot) -> None:
        from repertoire.demonstration.teachers.hand_drag import Admittance, DragStyle, WristSensor

        super().__init__(live, float(robot.dt), slot)
        self.robot = robot
        self.sensor = WristSensor(robot)
        self.admittance = Admittance()
        self.style = DragStyle()
        self._rot: np.ndarray | None = None
        self._start: np.ndarray | None = None
        self._aim: Any = None

    def reset(self, seed: int | None = None) -> None:
        super().reset(seed)
        self._rot = self._start = self._aim = None

    def _target(self, obs: Any) -> None:
        aim = self.live.aim
        if aim is None or aim is self._aim:
            return
        self._aim = aim
        assert self._start is not None
        if aim.x is not None and aim.y is not None and aim.z is not None:
            point: np.ndarray | None = np.array([aim.x, aim.y, aim.z])
        elif aim.u is not None and aim.v is not None:
            pos, rot = self.robot.camera_pose("head")
            width, height = CAMERA_SIZE
            point = image_point_on_level(
                pos,
                rot,
                self.robot.camera_fovy("head"),
                width / height,
                aim.u,
                aim.v,
                float(self._start[2]) + aim.height,
            )
        else:
            point = None
        if point is not None and float(np.linalg.norm(point - self._start)) <= MAX_REACH:
            self.live.target = point
        if aim.gripper is not None:
            self.live.gripper = aim.gripper

    def __call__(self, obs: Any) -> Any:
        from repertoire.world.manipulator.control import rotation_error, saturate
        from repertoire.world.manipulator.observation import ManipAction

        self.pace(obs)
        pos = np.asarray(obs.ee_pos, dtype=float)
        if self._rot is None:
            self._rot, self._start = np.asarray(obs.ee_rot, dtype=float).copy(), pos.copy()
        self._target(obs)
        self.live.tool = [round(float(v), 4) for v in pos]
        twist = self.admittance.twist(self.sensor(obs))
        hand = None
        target = self.live.target
        if target is not None:
            s = self.style
            force = _spring(target - pos, s.stiffness, s.min_force, s.max_force, s.reach, saturate)
            turn = rotation_error(self._rot, obs.ee_rot)
            torque = _spring(turn, s.torsion, s.min_torque, s.max_torque, s.reach_angle, saturate)
            hand = np.concatenate((force, torque))
        return ManipAction(
            twist=twist, gripper=self.live.gripper, hand_force=hand, label="drag-arm"
        )


def _spring(
    error: np.ndarray,
    stiffness: float,
    low: float,
    high: float,
    near: float,
    saturate: Callable[[np.ndarray, float], np.ndarray],
) -> np.ndarray:
    """A hand's pull along ``error``: ``stiffness * |error|``, at least ``low`` (fading in
    over ``near`` of the goal), at most ``high`` (as ``hand_drag``'s person pulls)."""
    size = float(np.linalg.norm(error))
    if size < 1e-9:
        return np.zeros(3)
    floor = low * min(1.0, size / (1.25 * near))
    return saturate(error / size * max(stiffness * size, floor), high)


class _UntilFinished:
    """A step log as another, but the recording ends when the page says so (not at a goal)."""

    def __init__(self, inner: Any, live: LiveDemonstration) -> None:
        self.inner, self.live = inner, live

    @property
    def schema(self) -> Any:
        return self.inner.schema

    def begin(self, robot: Any, source: Any, obs: Any) -> None:
        self.inner.begin(robot, source, obs)

    def row(self, obs: Any, action: Any) -> Any:
        return self.inner.row(obs, action)

    def done(self, robot: Any, source: Any, obs: Any) -> bool:
        return self.live.over.is_set()

    def metadata(self, robot: Any, source: Any, demo: Any) -> Any:
        return self.inner.metadata(robot, source, demo)

    def result(self, demo: Any, robot: Any, source: Any, obs: Any) -> Any:
        return self.inner.result(demo, robot, source, obs)


def _parquet(demo: Any) -> bytes:
    with tempfile.TemporaryDirectory() as folder:
        return Path(demo.write(Path(folder) / "demo.parquet")).read_bytes()


def _record(slot: RunSlot, live: LiveDemonstration) -> tuple[str, bytes]:
    """In the worker: record the paused run's robot under the page's keys or hand until the
    page says finish; the recording as a Parquet file's bytes."""
    from repertoire.demonstration.recorder import Recorder

    robot = slot.run.robot
    manipulator = slot.run.kind == "manipulator"
    if manipulator:
        from repertoire.demonstration.record_manip import ManipLog

        inner: Any = ManipLog()
    else:
        from repertoire.demonstration.record import NavLog, navigation_repertoire

        inner = NavLog(navigation_repertoire())
    if live.kind == "drag-arm":
        source: Any = _LiveHand(live, robot, slot)
    else:
        source = _KeySource(live, float(robot.dt), slot, manipulator)
    steps = max(1, math.ceil(MAX_DEMONSTRATION / float(robot.dt)))
    recording = Recorder(robot, _UntilFinished(inner, live)).record(
        source, steps=steps, reset=False, meta={"studio": {"node": live.node, "kind": live.kind}}
    )
    return ".parquet", _parquet(recording.demonstration)


def _point_camera(slot: RunSlot, live: LiveDemonstration) -> tuple[str, bytes]:
    """In the worker: the head turns to where the page's key presses so far point it (from
    its home direction, as MOVE_CAMERA counts them) until finished; the presses as a CSV."""
    from repertoire.demonstration.keypresses import camera_angles, write_key_presses
    from repertoire.programs.camera_actions import KEY_STEP_DEG
    from repertoire.world.manipulator.observation import ManipAction
    from repertoire.world.manipulator.room import HEAD_HOME as home

    robot = slot.run.robot
    obs = robot.observation()
    live.t0 = live.now = float(obs.t)
    pacer = _Paced(live, float(robot.dt), slot)
    wide = (-math.pi, math.pi)
    for _ in range(max(1, math.ceil(MAX_DEMONSTRATION / float(robot.dt)))):
        if live.over.is_set():
            break
        pan, up = camera_angles(
            list(live.presses), step_deg=KEY_STEP_DEG, pan_range=wide, tilt_range=wide
        )
        head = (home[0] + pan, home[1] - up)
        obs = robot.step(ManipAction(twist=np.zeros(6), head=head))
        live.head = [round(float(v), 4) for v in obs.head]
        pacer.pace(obs)
    if not live.presses:
        raise RepertoireError("no arrow key was pressed; turn the camera with the arrow keys")
    with tempfile.TemporaryDirectory() as folder:
        path = write_key_presses(Path(folder) / "keys.csv", live.presses)
        return ".csv", Path(path).read_bytes()


def _settle(robot: Any) -> None:
    from repertoire.world.manipulator.observation import ManipAction

    for _ in range(SETTLE_STEPS):
        robot.step(ManipAction(twist=np.zeros(6)))


def _png(image: np.ndarray) -> bytes:
    from repertoire.vision.image_files import write_png

    with tempfile.TemporaryDirectory() as folder:
        return Path(write_png(Path(folder) / "view.png", image)).read_bytes()


def _file_name(node: str, suffix: str, workspace: Workspace) -> str:
    """A fresh ``training/live-<node>-<n><suffix>`` name for a node's live demonstration."""
    stem = re.sub(r"[^A-Za-z0-9_.-]+", "-", node).strip("-.")[:80] or "node"
    n = 1
    while workspace.resolve(f"training/live-{stem}-{n}{suffix}").exists():
        n += 1
    return f"training/live-{stem}-{n}{suffix}"


# -- the camera ------------------------------------------------------------------------------
def _jpeg(rgb: np.ndarray) -> bytes:
    import cv2

    ok, data = cv2.imencode(
        ".jpg", np.ascontiguousarray(rgb[..., ::-1]), [cv2.IMWRITE_JPEG_QUALITY, JPEG_QUALITY]
    )
    if not ok:
        raise RepertoireError("the camera picture could not be encoded")
    return bytes(data)


class _MapView:
    """The mobile robot's view for the page: its map (walls dark, free light, unknown grey),
    the goal markers, and the robot as a disc with its heading, north up."""

    def __init__(self) -> None:
        self._base: tuple[int, np.ndarray, float] | None = None  # id(world), image, scale

    def _background(self, world: Any) -> tuple[np.ndarray, float]:
        if self._base is not None and self._base[0] == id(world):
            return self._base[1], self._base[2]
        import cv2

        grid = world.grid
        rows, cols = grid.occupied.shape
        scale = MAP_SIZE / max(rows, cols)  # px per cell
        image = np.full((rows, cols, 3), 235, np.uint8)
        image[grid.unknown] = (170, 170, 170)
        image[grid.occupied] = (40, 40, 40)
        image = np.ascontiguousarray(image[::-1])  # row 0 is the lowest y: north up
        size = (max(1, round(cols * scale)), max(1, round(rows * scale)))
        image = cv2.resize(image, size, interpolation=cv2.INTER_AREA)
        self._base = (id(world), image, scale)
        return image, scale

    def __call__(self, robot: Any) -> Frame:
        import cv2

        world = robot.world
        grid = world.grid
        image, scale = self._background(world)
        image = image.copy()
        ox, oy, _ = grid.origin
        height = image.shape[0]
        px = scale / grid.resolution  # px per metre

        def at(x: float, y: float) -> tuple[int, int]:
            return round((x - ox) * px), round(height - (y - oy) * px)

        for target in world.targets:
            cv2.circle(image, at(target.x, target.y), max(3, round(0.3 * px)), (40, 170, 60), -1)
        x, y, theta = (float(v) for v in robot.pose)
        size = robot.spec.radius
        centre = at(x, y)
        cv2.circle(image, centre, max(3, round(size * px)), (30, 100, 220), -1, cv2.LINE_AA)
        nose = at(x + 1.6 * size * math.cos(theta), y + 1.6 * size * math.sin(theta))
        cv2.line(image, centre, nose, (220, 40, 40), 2, cv2.LINE_AA)
        return Frame(_jpeg(image), time.monotonic())


def _head_camera(robot: Any) -> Frame:
    """The manipulator's head camera (rendered in the worker: its EGL context is there)."""
    return Frame(_jpeg(robot.render("head", *CAMERA_SIZE)), time.monotonic())


def router(workspace: Workspace, slot: RunSlot) -> APIRouter:
    """The Run page's endpoints: live teaching of the paused run, feedback, the camera."""
    api = APIRouter(prefix="/api/runs/current")
    map_view = _MapView()

    def paused_request() -> Any:
        if slot.status != "paused" or slot.run is None or slot.run.request is None:
            raise BusyError(f"no paused run to teach (the run is {slot.status})")
        return slot.run.request

    def live(kind: tuple[str, ...] | None = None) -> LiveDemonstration:
        session = slot.teaching
        if session is None:
            raise BusyError("no live demonstration is going on; start one first")
        if kind is not None and session.kind not in kind:
            raise BusyError(f"this command is not for a {session.kind} demonstration")
        return session

    @api.post("/teach/start")
    def teach_start() -> dict[str, Any]:
        request = paused_request()
        if slot.teaching is not None:
            raise BusyError("a live demonstration is already going on; finish or cancel it")
        manipulator = slot.run.kind == "manipulator"
        kind = request.kind
        if kind not in STEPPED + CAPTURED or (not manipulator and kind != "drive"):
            raise HTTPException(
                400,
                f"a {kind} demonstration cannot be given live on the {slot.run.kind} robot; make "
                "one on a Teach page and train the node from its file",
            )
        if kind == "show-object" and not slot.run.robot.objects:
            raise HTTPException(
                400, f"the {slot.run.robot.task} scene has no objects to show; run in the room"
            )
        session = LiveDemonstration(
            request.node, kind, BASE_LIMITS if manipulator else MOBILE_LIMITS
        )
        slot.teaching = session
        if kind == "point-camera":
            session.future = slot.submit(lambda: _point_camera(slot, session))
        elif kind in STEPPED:
            session.future = slot.submit(lambda: _record(slot, session))
        slot.note("demonstration_started", node=request.node, kind=kind, live=True)
        out = slot.describe()
        if kind == "show-object":
            out["objects"] = [o.name for o in slot.run.robot.objects]
        return out

    @api.post("/teach/drive")
    def teach_drive(command: DriveCommand) -> dict[str, Any]:
        v, omega = live(("drive",)).drive(command.v, command.omega)
        return {"v": v, "omega": omega}

    @api.post("/teach/target")
    def teach_target(command: TargetCommand) -> dict[str, Any]:
        session = live(("drag-arm",))
        world = command.x is not None and command.y is not None and command.z is not None
        picture = command.u is not None and command.v is not None
        if not (world or picture or command.gripper is not None):
            raise HTTPException(
                422, "give a picture point (u, v), a world point (x, y, z) or a gripper"
            )
        session.aim = command
        return session.describe()

    @api.post("/teach/key")
    def teach_key(command: KeyCommand) -> dict[str, Any]:
        from repertoire.demonstration.keypresses import KeyPress

        session = live(("point-camera",))
        t = round(max(session.now - session.t0, 0.0) + 0.001 * len(session.presses), 3)
        if session.presses and t <= session.presses[-1].t:
            t = session.presses[-1].t + 0.001
        session.presses.append(KeyPress(t, command.key))
        return session.describe()

    def end(session: LiveDemonstration) -> Any:
        try:
            return None if session.future is None else session.future.result(timeout=30.0)
        except FutureTimeout:
            raise HTTPException(503, "the robot did not stop recording in 30 s") from None
        except RepertoireError as exc:
            raise HTTPException(400, str(exc)) from None
        finally:
            slot.teaching = None

    def conclude(session: LiveDemonstration, suffix: str, data: bytes) -> dict[str, Any]:
        """Write the demonstration into the workspace, train the node, resume the run."""
        name = _file_name(session.node, suffix, workspace)
        path = workspace.write(name, data)
        slot.note("demonstration_recorded", node=session.node, file=name, bytes=len(data))
        try:
            slot.train(session.node, path, moved=True)
        except RepertoireError as exc:
            raise HTTPException(400, str(exc)) from None
        return {**slot.describe(), "demonstration": name}

    @api.post("/teach/finish")
    def teach_finish() -> dict[str, Any]:
        session = live()
        if session.kind in CAPTURED:
            raise BusyError("a show demonstration ends with its last capture")
        session.finish()
        made = end(session)
        if session.cancelled:  # a stop came in between
            raise BusyError("the demonstration was cancelled")
        return conclude(session, *made)

    @api.post("/teach/capture")
    def teach_capture(command: CaptureCommand) -> dict[str, Any]:
        from repertoire.world.manipulator.room import HAND_IMAGE, HEAD_IMAGE

        session = live(CAPTURED)
        robot = slot.run.robot
        if session.kind in ("show-image", "show-view"):
            if command.what != "view":
                raise HTTPException(400, f"a {session.kind} demonstration captures the view")
            camera, size = (
                ("head", HEAD_IMAGE) if session.kind == "show-image" else ("wrist", HAND_IMAGE)
            )

            def view() -> bytes:
                _settle(robot)
                return _png(robot.render(camera, *size))

            data = slot.call(view, timeout=30.0)
            slot.teaching = None
            return conclude(session, ".png", data)
        if command.what == "background":
            names = [o.name for o in robot.objects]
            name = command.object or (names[0] if names else "")
            if name not in names:
                raise HTTPException(
                    400, f"no object {name!r} here; choose one of {', '.join(names)}"
                )

            def background() -> np.ndarray:
                pose = robot.object_pose(name)
                robot.park_object(name)
                _settle(robot)
                session.where = (float(pose[0][0]), float(pose[0][1]), float(pose[1]))
                return np.asarray(robot.render("head", *HEAD_IMAGE))

            session.pictures["background"] = slot.call(background, timeout=30.0)
            session.shown = name
            slot.note("background_captured", node=session.node, object=name)
            return session.describe()
        if command.what != "object" or "background" not in session.pictures:
            raise BusyError("capture the background first (the object lifted away)")
        name = session.shown
        assert name is not None

        def scene() -> bytes:
            from repertoire.vision.model_file import model_bytes, model_from_segmentation

            assert session.where is not None
            x, y, yaw = session.where
            try:
                robot.place_object(name, (x, y), yaw)
            except RepertoireError:  # it was not on the table: put it on the work spot
                spot = robot.work_spot()
                robot.place_object(name, (float(spot[0]), float(spot[1])), 0.0)
            _settle(robot)
            picture = np.asarray(robot.render("head", *HEAD_IMAGE))
            model = model_from_segmentation(session.pictures["background"], picture)
            return bytes(model_bytes(model))

        try:
            data = slot.call(scene, timeout=60.0)
        except RepertoireError as exc:
            raise HTTPException(400, str(exc)) from None
        slot.teaching = None
        return conclude(session, ".model", data)

    @api.post("/teach/cancel")
    def teach_cancel() -> dict[str, Any]:
        session = live()
        session.cancel()
        end(session)
        slot.note("demonstration_cancelled", node=session.node)
        return slot.describe()

    @api.post("/feedback")
    def feedback(query: FeedbackQuery) -> dict[str, Any]:
        from repertoire.program_api import feedback as give

        if slot.run is None:
            raise BusyError("no run to give feedback on; start one")
        database = slot.run.database
        try:
            behavior = give(database, query.behavior, reward=query.reward, penalty=query.penalty)
        except RepertoireError as exc:
            raise HTTPException(400, str(exc)) from None
        cost = database.get(behavior.name).signature.cost
        slot.note(
            "feedback",
            behavior=behavior.name,
            reward=query.reward,
            penalty=query.penalty,
            cost=cost,
        )
        return {"behavior": behavior.name, "cost": cost, "saved": database.path is not None}

    @api.get("/camera")
    def camera() -> Response:
        run = slot.run
        if run is None:
            raise HTTPException(404, "no run: start one to see its robot")
        render = _head_camera if run.kind == "manipulator" else map_view
        frame = slot.frame(render)
        if frame is None:
            return Response(status_code=204)
        return Response(
            frame.data, media_type=frame.media_type, headers={"Cache-Control": "no-store"}
        )

    return api
