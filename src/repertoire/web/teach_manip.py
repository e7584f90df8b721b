"""The Teach (manipulator) page's endpoints: drive the arm live, record labelled demonstrations,
learn a recogniser and recognise a demonstration.

    >>> client = TestClient(create_app(Path("lab")))
    >>> client.post("/api/teach/manip/session", json={"task": "door"})   # the live robot
    >>> client.post("/api/teach/manip/record"); ...; client.post("/api/teach/manip/stop")
    >>> client.post("/api/teach/manip/save", json={"name": "mine"})      # demos/mine.parquet

=========================================  ====================================================
``GET  /api/teach/manip/setup``            tasks and their behaviors (the label choices), the
                                           keyboard twist mapping, the gamepad's, cameras
``POST /api/teach/manip/session``          {task, seed}: (re)start the live manipulator (409
                                           while recording); ``GET``: its state
``POST /api/teach/manip/input``            {keys, axes, label, gripper, fused}, any subset
``POST /api/teach/manip/record``           start a take from the home pose (409 while one is
                                           recorded); ``.../stop`` ends it, ``.../save`` {name}
                                           writes ``demos/NAME.parquet``, ``.../discard``
``GET  /api/teach/manip/demos``            the workspace's manipulator demonstrations
``GET  /api/teach/manip/models``           the workspace's recognisers (``models/*.model``)
``POST /api/teach/manip/learn``            {demonstrations, name, svm}: learn in a thread (409
                                           while one learns); ``GET``: status and progress
``POST /api/teach/manip/recognize``        {model, demonstration}: predictions, segments,
                                           scores, the Fig. 3-style plot and the diagram
``WS   /ws/teach/manip``                   the live view: JSON state with the wrench samples,
                                           binary camera frames (byte 0: 0 head, 1 hand; then
                                           JPEG); it takes the ``input`` messages as JSON
=========================================  ====================================================

A browser that goes away while a take is recorded stops the robot (zero twist) and keeps the
take up to that moment as ``demos/unsaved-TASK-STAMP.parquet``.
"""

from __future__ import annotations

import asyncio
import logging
import threading
from typing import Any, Literal

from fastapi import APIRouter, HTTPException, WebSocket, WebSocketDisconnect
from pydantic import BaseModel, Field, ValidationError

from repertoire.demonstration.teleop import KeyboardTwist
from repertoire.errors import RepertoireError
from repertoire.web.manip_session import (
    AXES,
    CAMERAS,
    KEY_AXES,
    BusyError,
    LearningJob,
    ManipSession,
    NoTake,
    recognition_report,
    task_behaviors,
)
from repertoire.web.workspace import OutsideWorkspace, Workspace

log = logging.getLogger(__name__)

NAME = r"^[A-Za-z0-9][A-Za-z0-9._-]{0,63}$"
FILE = 1000  # [characters] of a workspace file name
#: The gamepad's mapping (the standard layout), shown on the page: control -> twist part.
GAMEPAD = {
    "left stick up / down": "+vx / -vx",
    "left stick left / right": "+vy / -vy",
    "right stick up / down": "+vz / -vz",
    "right stick left / right": "+wz / -wz",
    "d-pad up / down": "+wx / -wx",
    "d-pad left / right": "+wy / -wy",
    "A (bottom button)": "gripper open / close",
}


class SessionQuery(BaseModel):
    """The live manipulator's task and layout seed."""

    task: str = Field("door", max_length=40)
    seed: int = Field(0, ge=0, le=2**32 - 1)


class InputQuery(BaseModel):
    """What the person holds now; every field left out is unchanged."""

    keys: list[str] | None = Field(None, max_length=32, description="keys held (KEYMAP)")
    axes: list[float] | None = Field(None, min_length=6, max_length=6, description="gamepad")
    label: str | None = Field(None, min_length=1, max_length=64)
    gripper: bool | None = Field(None, description="true: open")
    fused: bool | None = Field(None, description="the behavior's constraints take over")


class SaveQuery(BaseModel):
    """The name of the take: it is saved as ``demos/NAME.parquet``."""

    name: str = Field(pattern=NAME)


class LearnQuery(BaseModel):
    """Learn ``models/NAME.model`` from workspace demonstrations."""

    demonstrations: list[str] = Field(min_length=1, max_length=100)
    name: str = Field(pattern=NAME)
    svm: Literal["rbf", "linear"] = "rbf"


class RecognizeQuery(BaseModel):
    """Recognise workspace file ``demonstration`` with workspace model ``model``."""

    model: str = Field(max_length=FILE)
    demonstration: str = Field(max_length=FILE)


class _Live:
    """The page's one live manipulator and one learning job."""

    def __init__(self, workspace: Workspace) -> None:
        self.workspace = workspace
        self.lock = threading.Lock()
        self.session: ManipSession | None = None
        self.job: LearningJob | None = None

    def open(self, task: str, seed: int) -> ManipSession:
        """The session at ``task``/``seed``: the current one when it matches, else a new one
        (BusyError while the current one records)."""
        with self.lock:
            old = self.session
            if old is not None and old.alive and (old.task, old.seed) == (task, seed):
                return old
            if old is not None and old.recording:
                raise BusyError("a demonstration is being recorded; stop it first")
            session = ManipSession(task, seed)
            if old is not None:
                old.close()
            self.session = session.start()
            return session

    def close(self) -> None:
        """End the session's thread; a take being recorded is stopped and kept
        (``demos/unsaved-...``)."""
        with self.lock:
            if self.session is not None:
                if self.session.recording:
                    log.warning("the server stops mid-recording; keeping the take")
                    self.session.save_unsaved(self.workspace)
                self.session.close()

    def current(self) -> ManipSession:
        """The running session, or 404."""
        session = self.session
        if session is None or not session.alive:
            raise HTTPException(404, "no live manipulator; open the page (POST .../session)")
        return session


def _apply(session: ManipSession, query: InputQuery) -> None:
    if query.keys is not None:
        session.set_keys(query.keys)
    if query.axes is not None:
        session.set_axes(query.axes)
    if query.label is not None:
        session.set_label(query.label)
    if query.gripper is not None:
        session.set_gripper(query.gripper)
    if query.fused is not None:
        session.set_fused(query.fused)


def router(workspace: Workspace) -> APIRouter:
    """The page's endpoints over ``workspace`` (the module docstring lists them)."""
    from repertoire.behaviors.constraints import SEQUENCES

    live = _Live(workspace)
    api = APIRouter(on_shutdown=[live.close])  # the server stops: the robot's thread ends

    def engine(call: Any) -> Any:
        try:
            return call()
        except BusyError as exc:
            raise HTTPException(409, str(exc)) from None
        except NoTake as exc:
            raise HTTPException(409, str(exc)) from None
        except FileNotFoundError as exc:
            raise HTTPException(404, f"no file {exc.args[0]} in the workspace") from None
        except OutsideWorkspace:
            raise  # the app answers 403
        except RepertoireError as exc:
            raise HTTPException(400, str(exc)) from None

    @api.get("/api/teach/manip/setup")
    def setup() -> dict[str, Any]:
        return {
            "tasks": [
                {"name": t, "sequence": list(seq), "behaviors": task_behaviors(t)}
                for t, seq in SEQUENCES.items()
            ],
            "keys": [{"key": k, "axis": a, "sign": s} for k, (a, s) in KEY_AXES.items()],
            "buttons": {" ": "gripper open / close", "1-6": "label B1-B6"},
            "gamepad": GAMEPAD,
            "speeds": {
                "linear": KeyboardTwist.linear_speed,
                "angular": KeyboardTwist.angular_speed,
            },
            "axes": list(AXES),
            "cameras": list(CAMERAS),
        }

    @api.post("/api/teach/manip/session")
    def open_session(query: SessionQuery) -> dict[str, Any]:
        return engine(lambda: live.open(query.task, query.seed).state())

    @api.get("/api/teach/manip/session")
    def session_state() -> dict[str, Any]:
        session = live.session
        return {"running": False} if session is None else session.state()

    @api.post("/api/teach/manip/input")
    def take_input(query: InputQuery) -> dict[str, Any]:
        session = live.current()
        engine(lambda: _apply(session, query))
        return session.state()

    @api.post("/api/teach/manip/record", status_code=201)
    def record() -> dict[str, Any]:
        session = live.current()
        engine(session.record)
        return session.state()

    @api.post("/api/teach/manip/stop")
    def stop() -> dict[str, Any]:
        session = live.current()
        return engine(lambda: session.stop().summary())

    @api.post("/api/teach/manip/save", status_code=201)
    def save(query: SaveQuery) -> dict[str, Any]:
        session = live.current()
        saved = engine(lambda: session.save(workspace, query.name))
        take = session.take
        return {"saved": saved, **({} if take is None else take.summary())}

    @api.post("/api/teach/manip/discard")
    def discard() -> dict[str, Any]:
        session = live.current()
        engine(session.discard)
        return session.state()

    @api.get("/api/teach/manip/demos")
    def demos() -> dict[str, Any]:
        return {"demos": _manip_files(workspace, ".parquet")}

    @api.get("/api/teach/manip/models")
    def models() -> dict[str, Any]:
        return {"models": [f["name"] for f in _manip_files(workspace, ".model")]}

    @api.post("/api/teach/manip/learn", status_code=202)
    def learn(query: LearnQuery) -> dict[str, Any]:
        with live.lock:
            if live.job is not None and live.job.running:
                raise HTTPException(409, "a recogniser is being learned; wait for it")
            job = engine(
                lambda: LearningJob(workspace, query.demonstrations, query.name, query.svm)
            )
            live.job = job.start()
        return job.describe()

    @api.get("/api/teach/manip/learn")
    def learning() -> dict[str, Any]:
        job = live.job
        return {"status": "none"} if job is None else job.describe()

    @api.post("/api/teach/manip/recognize")
    def recognize(query: RecognizeQuery) -> dict[str, Any]:
        return engine(lambda: recognition_report(workspace, query.model, query.demonstration))

    @api.websocket("/ws/teach/manip")
    async def view(socket: WebSocket) -> None:
        """The live view; input messages in. Leaving mid-take stops the robot and keeps the
        take (``demos/unsaved-...``)."""
        await socket.accept()
        session = live.session
        if session is None or not session.alive:
            try:
                session = await asyncio.to_thread(live.open, "door", 0)
            except RepertoireError as exc:
                await socket.send_json({"type": "error", "detail": str(exc)})
                await socket.close()
                return
        session.attach()
        sender = asyncio.ensure_future(_send(socket, live, session))
        try:
            while True:
                message = await socket.receive_json()
                current = live.session or session
                try:
                    query = InputQuery.model_validate(message)
                    _apply(current, query)
                except (ValidationError, RepertoireError) as exc:
                    detail = str(exc).splitlines()[0]
                    await socket.send_json({"type": "error", "detail": detail})
        except (WebSocketDisconnect, RuntimeError, ValueError):  # gone, or not JSON
            pass
        finally:
            sender.cancel()
            current = live.session or session
            current.release()
            current.detach()
            if current.recording:
                log.warning("the browser went away mid-recording: stopping the robot")
                # in a thread of its own, not awaited: a handler being cancelled (the server
                # shutting the connection down) must not leave the take running
                threading.Thread(
                    target=_keep_take, args=(current, workspace), name="keep-take", daemon=True
                ).start()

    return api


def _keep_take(session: ManipSession, workspace: Workspace) -> None:
    """Stop the take of a browser that went away and keep it under an automatic name."""
    try:
        log.warning("the take is kept as %s", session.save_unsaved(workspace))
    except RepertoireError as exc:
        log.warning("the take could not be kept: %s", exc)


async def _send(socket: WebSocket, live: _Live, session: ManipSession) -> None:
    """Push the session's updates: one JSON state per batch with its wrench samples, and the
    newest frame of each camera as a binary message."""
    seq = 0
    try:
        while True:
            current = live.session or session
            if current is not session:  # the page changed the task: follow the new robot
                session.detach()
                session, seq = current, 0
                session.attach()
            updates = await asyncio.to_thread(session.updates_since, seq, 0.5)
            if not updates:
                await socket.send_json({"type": "state", **session.state(), "wrench": []})
                continue
            seq = updates[-1].seq
            frames: dict[str, bytes] = {}
            for u in updates:
                frames.update(u.frames)
            await socket.send_json(
                {
                    "type": "state",
                    **updates[-1].state,
                    "wrench": [[u.state["t"], *u.wrench] for u in updates],
                }
            )
            for camera, jpeg in frames.items():
                await socket.send_bytes(bytes([CAMERAS.index(camera)]) + jpeg)
            await asyncio.sleep(0.04)  # batch the 50 Hz steps into about 20 messages a second
    except (WebSocketDisconnect, RuntimeError):  # the browser has gone; the receiver cleans up
        pass
    except asyncio.CancelledError:
        pass


def _manip_files(workspace: Workspace, suffix: str) -> list[dict[str, Any]]:
    """The workspace's manipulator demonstrations (with task, seconds and labels) or models."""
    out: list[dict[str, Any]] = []
    for name in workspace.files():
        if not name.endswith(suffix):
            continue
        if suffix != ".parquet":
            out.append({"name": name})
            continue
        try:
            import pyarrow.parquet as pq

            from repertoire.demonstration.dataset import Demonstration

            meta = Demonstration.read(workspace.resolve(name)).meta
        except Exception:  # not a demonstration of ours: leave it out
            continue
        if meta.get("kind") != "manip":
            continue
        rows = pq.ParquetFile(workspace.resolve(name)).metadata.num_rows
        out.append(
            {
                "name": name,
                "task": meta.get("task"),
                "rows": rows,
                "seconds": round(rows / float(meta.get("rate", 50.0)), 2),
                "labels": list(meta.get("labels", [])),
                "teacher": (meta.get("teacher") or {}).get("name"),
            }
        )
    return out
