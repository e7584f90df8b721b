"""The Teach (mobile robot) page's endpoints: drive live, record, save, learn fusion, run it.

    >>> client = TestClient(create_app(Path("lab")))
    >>> client.post("/api/teach/mobile/world", json={"world": "two-corridors"}).json()["bounds"]
    >>> client.post("/api/teach/mobile/record"); ...; client.post("/api/teach/mobile/stop")
    >>> client.post("/api/teach/mobile/save", json={"name": "keep-left"}).json()["saved"]
    'demos/keep-left.parquet'

Every endpoint is a thin shell over ``mobile_session.MobileSession`` (one robot per studio):

==================================  ============================================================
``GET  /api/teach/mobile/worlds``   the built-in worlds (``describe_worlds``) and workspace maps
``POST /api/teach/mobile/world``    ``{world}``: put the robot at its start, live; its layout
``GET  /api/teach/mobile/world``    the open world's layout; ``.../map.png`` its map
``GET  /api/teach/mobile/state``    mode (driving, recording, running), rows, notice, pending
``POST /api/teach/mobile/command``  ``{forward, turn}`` in [-1, 1]: the command held (as over WS)
``POST /api/teach/mobile/record``   start recording (409 while recording or running)
``POST /api/teach/mobile/stop``     end the recording or run (zero command)
``POST /api/teach/mobile/save``     ``{name, overwrite}``: the recording as demos/NAME.parquet
``GET  /api/teach/mobile/demos``    the workspace's navigation demonstrations (rows, world)
``POST /api/teach/mobile/learn``    ``{demonstrations, name, n_particles, seed}``: learn fusion
                                    in a thread (202; 409 while one learns)
``GET  /api/teach/mobile/learn``    its status, fraction done, weights per context, posterior
``GET  /api/teach/mobile/policies`` the workspace's policy files
``POST /api/teach/mobile/run``      ``{policy, world, steps, seed}``: the policy drives, live
``WS   /ws/teach/mobile``           a frame per control step; the page sends
                                    ``{"type": "drive", "forward", "turn"}``; a driving browser
                                    that goes away stops the robot and keeps the recording
==================================  ============================================================

Bad input gets one line: 400 (the engine's message), 403 (outside the workspace), 404 (no such
file), 409 (busy), 422 (a body of the wrong shape).
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import logging
from typing import Any

from fastapi import APIRouter, HTTPException, Response, WebSocket, WebSocketDisconnect
from pydantic import BaseModel, Field, ValidationError

from repertoire.errors import RepertoireError
from repertoire.web.mobile_session import MAX_RUN_STEPS, MissingFile, MobileSession
from repertoire.web.runs import BusyError
from repertoire.web.workspace import OutsideWorkspace, Workspace

log = logging.getLogger(__name__)

FRAMES_QUEUED = 4  # frames a slow browser may lag behind; older ones are dropped


class WorldQuery(BaseModel):
    """Open ``world``: a built-in name or a ROS map YAML in the workspace."""

    world: str = Field(max_length=1000)


class CommandQuery(BaseModel):
    """The command held: ``forward`` and ``turn`` in [-1, 1] (keys as -1/0/1, or a stick)."""

    forward: float = Field(ge=-1.0, le=1.0)
    turn: float = Field(ge=-1.0, le=1.0)


class DriveMessage(CommandQuery):
    """What the page sends over the WebSocket: ``{"type": "drive", "forward", "turn"}``."""

    type: str = Field(max_length=20)


class SaveQuery(BaseModel):
    """Save the last recording as ``demos/NAME.parquet``."""

    name: str = Field(max_length=100)
    overwrite: bool = False


class LearnQuery(BaseModel):
    """Learn fusion from workspace demonstrations into ``policies/NAME.json``."""

    demonstrations: list[str] = Field(min_length=1, max_length=100)
    name: str = Field(max_length=100)
    n_particles: int = Field(1000, ge=1, le=20_000)
    seed: int = Field(0, ge=0, le=2**32 - 1)
    min_samples: int | None = Field(None, ge=1, le=10_000)


class RunQuery(BaseModel):
    """Let workspace policy ``policy`` drive in ``world`` for at most ``steps`` steps."""

    policy: str = Field(max_length=1000)
    world: str = Field(max_length=1000)
    steps: int = Field(600, ge=1, le=MAX_RUN_STEPS)
    seed: int = Field(0, ge=0, le=2**32 - 1)


def _call(call: Any) -> Any:
    """A session call; its errors become the page's one-line answers."""
    try:
        return call()
    except (BusyError, OutsideWorkspace):
        raise  # the app's handlers: 409, 403
    except MissingFile as exc:
        raise HTTPException(404, str(exc)) from None
    except RepertoireError as exc:
        raise HTTPException(400, str(exc)) from None


def router(workspace: Workspace) -> APIRouter:
    """The page's endpoints over one ``MobileSession`` in ``workspace``."""
    import repertoire as rp

    session = MobileSession(workspace)
    r = APIRouter(on_shutdown=[session.close])

    @r.get("/api/teach/mobile/worlds")
    def worlds() -> dict[str, Any]:
        built = [{"name": n, "description": d, "size": s} for n, d, s in rp.describe_worlds()]
        maps = [f for f in workspace.files() if f.lower().endswith((".yaml", ".yml"))]
        return {"worlds": built, "maps": maps}

    @r.post("/api/teach/mobile/world")
    def open_world(query: WorldQuery) -> dict[str, Any]:
        return _call(lambda: session.open(query.world))

    @r.get("/api/teach/mobile/world")
    def world() -> dict[str, Any]:
        return _call(session.describe_world)

    @r.get("/api/teach/mobile/map.png")
    def map_png() -> Response:
        data = _call(session.map_png)
        return Response(data, media_type="image/png", headers={"Cache-Control": "no-store"})

    @r.get("/api/teach/mobile/state")
    def state() -> dict[str, Any]:
        return session.describe()

    @r.post("/api/teach/mobile/command")
    def command(query: CommandQuery) -> dict[str, Any]:
        held = _call(lambda: session.set_command(query.forward, query.turn))
        return {"v": held.v, "omega": held.omega}

    @r.post("/api/teach/mobile/record", status_code=201)
    def record() -> dict[str, Any]:
        _call(session.start_recording)
        return session.describe()

    @r.post("/api/teach/mobile/stop")
    def stop() -> dict[str, Any]:
        return session.stop()

    @r.post("/api/teach/mobile/save", status_code=201)
    def save(query: SaveQuery) -> dict[str, Any]:
        return _call(lambda: session.save(query.name, overwrite=query.overwrite))

    @r.get("/api/teach/mobile/demos")
    def demos() -> dict[str, Any]:
        return {"demonstrations": _demonstrations(workspace)}

    @r.post("/api/teach/mobile/learn", status_code=202)
    def learn(query: LearnQuery) -> dict[str, Any]:
        params = {} if query.min_samples is None else {"min_samples": query.min_samples}
        return _call(
            lambda: session.learn(
                query.demonstrations,
                query.name,
                n_particles=query.n_particles,
                seed=query.seed,
                params=params,
            )
        )

    @r.get("/api/teach/mobile/learn")
    def learning() -> dict[str, Any]:
        return session.learning()

    @r.get("/api/teach/mobile/policies")
    def policies() -> dict[str, list[str]]:
        found = [f for f in workspace.files() if f.startswith("policies/") and f.endswith(".json")]
        return {"policies": found}

    @r.post("/api/teach/mobile/run", status_code=201)
    def run(query: RunQuery) -> dict[str, Any]:
        return _call(
            lambda: session.run_policy(
                query.policy, query.world, steps=query.steps, seed=query.seed
            )
        )

    @r.websocket("/ws/teach/mobile")
    async def live(socket: WebSocket) -> None:
        """A frame per control step; drive messages in. A browser that drove and goes away (or
        the last one watching) leaves the robot at a zero command, the recording kept."""
        await socket.accept()
        loop = asyncio.get_running_loop()
        queue: asyncio.Queue[dict[str, Any]] = asyncio.Queue(FRAMES_QUEUED)

        def put(frame: dict[str, Any]) -> None:  # on the event loop
            if queue.full():
                queue.get_nowait()
            queue.put_nowait(frame)

        def push(frame: dict[str, Any]) -> None:  # on the stepping thread
            loop.call_soon_threadsafe(put, frame)

        token = session.subscribe(push)
        session.attach()
        drove = False

        async def receive() -> None:
            nonlocal drove
            while True:
                text = await socket.receive_text()
                try:
                    message = DriveMessage.model_validate(json.loads(text))
                    if message.type != "drive":
                        raise ValueError(f"unknown message type {message.type!r}")
                    session.set_command(message.forward, message.turn)
                    drove = True
                except ValidationError as exc:
                    await socket.send_json({"type": "error", "detail": _one_line(exc)})
                except (ValueError, RepertoireError) as exc:
                    reason = str(exc).splitlines()[0]
                    await socket.send_json({"type": "error", "detail": reason})

        receiver = asyncio.ensure_future(receive())
        try:
            await socket.send_json({"type": "state", **session.describe()})
            while not receiver.done():
                frame = asyncio.ensure_future(queue.get())
                await asyncio.wait({frame, receiver}, return_when=asyncio.FIRST_COMPLETED)
                if frame.done():
                    await socket.send_json(frame.result())
                else:
                    frame.cancel()
        except (WebSocketDisconnect, RuntimeError):  # sending to a browser that has gone
            pass
        finally:
            receiver.cancel()
            with contextlib.suppress(asyncio.CancelledError, Exception):
                await receiver
            session.unsubscribe(token)
            if drove or session.watchers == 0:
                await asyncio.to_thread(session.disconnect)
            if session.watchers == 0 and session.mode == "driving":
                await asyncio.to_thread(session.pause)

    return r


def _one_line(exc: ValidationError) -> str:
    """A drive message's problems in one line: ``turn: Field required; forward: ...``."""
    return "; ".join(
        f"{'.'.join(str(p) for p in e['loc']) or 'message'}: {e['msg']}" for e in exc.errors()
    )


def _demonstrations(workspace: Workspace) -> list[dict[str, Any]]:
    """Every navigation demonstration (Parquet) in the workspace: name, rows, world, teacher."""
    import pyarrow.parquet as pq

    from repertoire.demonstration.dataset import METADATA_KEY

    found = []
    for name in workspace.files():
        if not name.endswith(".parquet"):
            continue
        try:
            meta_file = pq.ParquetFile(workspace.resolve(name))
            raw = (meta_file.schema_arrow.metadata or {}).get(METADATA_KEY, b"{}")
            meta = json.loads(raw)
            rows = meta_file.metadata.num_rows
        except (OSError, ValueError) as exc:
            log.info("skipping %s: %s", name, exc)
            continue
        if meta.get("kind") != "nav":
            continue
        found.append(
            {
                "name": name,
                "rows": int(rows),
                "world": meta.get("world"),
                "teacher": meta.get("teacher"),
            }
        )
    return found
