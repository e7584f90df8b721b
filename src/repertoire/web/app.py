"""The studio's HTTP API (FastAPI): the palette, the engine's wire rules, workspace files, checks.

    >>> app = create_app(Path("lab"))            # then: uvicorn.run(app, host="127.0.0.1")
    >>> TestClient(app).get("/api/palette").json()["primitives"][0]["name"]

Every answer comes from the public API and the programs engine, never from logic of its own:

=======================  ==================================================================
``GET /api/health``      version and workspace
``GET /api/palette``     every registered primitive (ports, robot, what it needs taught) and
                         the port types' legend: the node editor's palette and tooltips
``POST /api/wire``       whether a wire fits a program's graph, and the engine's reason when
                         it does not (the editor's green or grey input)
``POST /api/check``      every problem of a program (and its database), as ``program check``
``GET /api/files``       the workspace's files
``GET /api/files/P``     one file; ``PUT`` writes it (atomically, at most ``MAX_UPLOAD``)
``POST /api/runs``       start a workspace program on the robot (409 while one runs)
``GET /api/runs/current``  its status and, when paused, the training request
``POST .../train``       teach the paused node from a workspace file; the run goes on
``POST .../stop``        stop it (a zero command to the robot)
``WS /ws/events``        the run's events, live; leaving mid-run stops the robot
``GET /``                the studio's pages (the bundle built from ``web/``, in ``static/``)
=======================  ==================================================================

The pages' own endpoints live beside them: ``teach_mobile`` (``/api/teach/mobile``),
``teach_manip`` (``/api/teach/manip``), ``program_routes`` (``/api/plan`` ...) and
``run_teach`` (teaching a paused run from the page, ``/api/runs/current/teach``).

Bad requests get the engine's one-line message: 400 for a malformed program, 403 for a file
name outside the workspace, 404 for a missing file, 413 for an upload over the limit, 422 for a
body that is not what the endpoint takes (pydantic). Programs are data: XML parsed safely
(defusedxml), never evaluated.
"""

from __future__ import annotations

import logging
import os
from pathlib import Path
from typing import Any

from fastapi import FastAPI, HTTPException, Request, Response, WebSocket, WebSocketDisconnect
from fastapi.responses import FileResponse, JSONResponse, PlainTextResponse
from fastapi.staticfiles import StaticFiles
from pydantic import BaseModel, Field

from repertoire.errors import RepertoireError
from repertoire.version import __version__
from repertoire.web.runs import BusyError, RunSlot
from repertoire.web.workspace import MAX_UPLOAD, OutsideWorkspace, TooLarge, Workspace

log = logging.getLogger(__name__)

MAX_XML = 4 * 1024 * 1024  # [characters] a program or database sent in a request body


class WireQuery(BaseModel):
    """Would a wire from ``source`` ("node.port" or "$input") to ``target`` fit ``program``?"""

    program: str = Field(max_length=MAX_XML, description="the program's XML, as edited")
    source: str = Field(max_length=200)
    target: str = Field(max_length=200)
    database: str | None = Field(None, max_length=1000, description="workspace file of the DB")


class RunQuery(BaseModel):
    """Start ``program`` (a workspace file) on the mobile robot in ``world`` or the manipulator
    at ``task``, with the behaviors of ``database``."""

    program: str = Field(max_length=1000)
    database: str | None = Field(None, max_length=1000)
    world: str | None = Field(None, max_length=1000)
    task: str | None = Field(None, max_length=100)
    seed: int = Field(0, ge=0, le=2**32 - 1)


class TrainQuery(BaseModel):
    """Teach node ``node`` of the paused run from the workspace file ``demonstration``."""

    node: str = Field(max_length=500)
    demonstration: str = Field(max_length=1000)


class CheckQuery(BaseModel):
    """The problems of ``program`` (XML) against the workspace database ``database``."""

    program: str = Field(max_length=MAX_XML)
    database: str | None = Field(None, max_length=1000)


#: The built front end (``npm run build`` in ``web/`` writes it here; it is committed).
STATIC = Path(__file__).with_name("static")


def static_folder() -> Path:
    """The bundle to serve: ``REPERTOIRE_STUDIO_STATIC`` when set (a development build), else
    the one in the package."""
    override = os.environ.get("REPERTOIRE_STUDIO_STATIC")
    return Path(override) if override else STATIC


def create_app(workspace: Path) -> FastAPI:
    """The studio's app over the folder ``workspace`` (made if missing)."""
    from repertoire.web import program_routes, run_teach, teach_manip, teach_mobile

    ws = Workspace(Path(workspace))
    app = FastAPI(title="repertoire studio", version=__version__)

    @app.exception_handler(OutsideWorkspace)
    async def outside(request: Request, exc: OutsideWorkspace) -> JSONResponse:
        return JSONResponse({"detail": str(exc)}, status_code=403)

    @app.exception_handler(TooLarge)
    async def too_large(request: Request, exc: TooLarge) -> JSONResponse:
        return JSONResponse({"detail": str(exc)}, status_code=413)

    @app.get("/api/health")
    def health() -> dict[str, Any]:
        return {"status": "ok", "version": __version__, "workspace": str(ws.root)}

    @app.get("/api/palette")
    def palette() -> dict[str, Any]:
        from repertoire.programs.ports import PORT_TYPES
        from repertoire.programs.registry import primitives

        return {
            "primitives": [cls.describe() for cls in primitives().values()],
            "types": PORT_TYPES.table(),
        }

    def _database(name: str | None) -> Any:
        from repertoire.programs.database import BehaviorDatabase

        if name is None:
            return BehaviorDatabase()
        path = ws.resolve(name)
        if not path.is_file():
            raise HTTPException(404, f"no database {name} in the workspace")
        return _engine(lambda: BehaviorDatabase.read(path))

    def _program(xml: str) -> Any:
        from repertoire.programs.database import program_from_element
        from repertoire.programs.xml_io import parse_xml

        return _engine(lambda: program_from_element(parse_xml(xml.encode(), "program"), "program"))

    @app.post("/api/wire")
    def wire(query: WireQuery) -> dict[str, Any]:
        from repertoire.programs.graph import wire_refusal

        program, db = _program(query.program), _database(query.database)
        reason = _engine(lambda: wire_refusal(program.body, query.source, query.target, db))
        return {"fits": reason is None, "reason": reason}

    @app.post("/api/check")
    def check(query: CheckQuery) -> dict[str, Any]:
        from repertoire.program_api import check_program

        program, db = _program(query.program), _database(query.database)
        problems = _engine(lambda: check_program(program, db))
        return {
            "ok": not problems,
            "problems": [
                {"where": p.where, "message": p.message, "line": p.line} for p in problems
            ],
        }

    slot = RunSlot()
    app.state.runs = slot

    @app.exception_handler(BusyError)
    async def busy(request: Request, exc: BusyError) -> JSONResponse:
        return JSONResponse({"detail": str(exc)}, status_code=409)

    @app.post("/api/runs", status_code=201)
    def start_run(query: RunQuery) -> dict[str, Any]:
        from repertoire.program_api import make_robot
        from repertoire.programs.database import Program
        from repertoire.programs.executor import ProgramRun

        if slot.status == "running":
            raise BusyError("a program is running on this robot; stop it first")
        path = ws.resolve(query.program)
        if not path.is_file():
            raise HTTPException(404, f"no program {query.program} in the workspace")
        program = _engine(lambda: Program.read(path))
        db = _database(query.database)
        slot.stop()  # a paused run being replaced: a live demonstration of it ends

        def build() -> ProgramRun:  # in the slot's worker: the robot's renderer lives there
            robot = make_robot(query.world, query.task)
            return ProgramRun(program, robot, database=db, seed=query.seed, snapshots=False)

        slot.start(_engine(lambda: slot.call(build)))
        return slot.describe()

    @app.get("/api/runs/current")
    def current_run() -> dict[str, Any]:
        return slot.describe()

    @app.post("/api/runs/current/train")
    def train_run(query: TrainQuery) -> dict[str, Any]:
        if slot.status != "paused":
            raise BusyError(f"no paused run to train (the run is {slot.status})")
        path = ws.resolve(query.demonstration)
        if not path.is_file():
            raise HTTPException(404, f"no file {query.demonstration} in the workspace")
        _engine(lambda: slot.train(query.node, path))
        return slot.describe()

    @app.post("/api/runs/current/stop")
    def stop_run() -> dict[str, Any]:
        slot.stop()
        slot.wait(5.0)
        return slot.describe()

    @app.websocket("/ws/events")
    async def events(socket: WebSocket) -> None:
        """The run's events as JSON messages, from the first on; a browser that goes away while
        the run is running stops it (the robot gets a zero command)."""
        import asyncio

        await socket.accept()
        gone = asyncio.ensure_future(socket.receive())  # the browser's close, whenever it comes
        sent = 0
        try:
            while not gone.done():
                fresh = await asyncio.to_thread(slot.events_since, sent, 0.2)
                for event in fresh:
                    await socket.send_json(event)
                sent += len(fresh)
                if not fresh and slot.status != "running":
                    await socket.send_json({"event": "idle", **slot.describe()})
                    await socket.close()
                    return
        except (WebSocketDisconnect, RuntimeError):  # sending to a browser that has gone
            pass
        finally:
            gone.cancel()
            if slot.status == "running":
                log.warning("the browser went away mid-run: stopping the robot")
                slot.stop()

    @app.get("/api/files")
    def files() -> dict[str, list[str]]:
        return {"files": ws.files()}

    @app.get("/api/files/{name:path}")
    def read_file(name: str) -> Response:
        try:
            data = ws.read(name)
        except FileNotFoundError:
            raise HTTPException(404, f"no file {name} in the workspace") from None
        return Response(data, media_type="application/octet-stream")

    @app.put("/api/files/{name:path}")
    async def write_file(name: str, request: Request) -> dict[str, Any]:
        ws.resolve(name)  # refuse a bad name before reading the body
        declared = request.headers.get("content-length")
        if declared is not None and declared.isdigit() and int(declared) > MAX_UPLOAD:
            raise TooLarge(f"{name}: {declared} bytes is over the {MAX_UPLOAD} byte limit")
        body = bytearray()
        async for chunk in request.stream():
            body += chunk
            if len(body) > MAX_UPLOAD:
                raise TooLarge(f"{name}: over the {MAX_UPLOAD} byte limit")
        ws.write(name, bytes(body))
        return {"written": name, "bytes": len(body)}

    app.include_router(teach_mobile.router(ws))
    app.include_router(teach_manip.router(ws))
    app.include_router(program_routes.router(ws))
    app.include_router(run_teach.router(ws, slot))
    _serve_pages(app, static_folder())
    return app


def _serve_pages(app: FastAPI, folder: Path) -> None:
    """``/`` answers the studio's page and ``/assets`` its scripts; without a built bundle
    ``/`` says how to build one."""
    index = folder / "index.html"
    if (folder / "assets").is_dir():
        app.mount("/assets", StaticFiles(directory=folder / "assets"), name="assets")

    @app.get("/", include_in_schema=False)
    def page() -> Response:
        if not index.is_file():
            return PlainTextResponse(
                f"the studio's pages are not built ({index} is missing); run "
                "`npm ci && npm run build` in web/",
                status_code=404,
            )
        return FileResponse(index, media_type="text/html")


def _engine(call: Any) -> Any:
    """Run an engine call; its RepertoireError becomes a 400 with the engine's own message."""
    try:
        return call()
    except RepertoireError as exc:
        raise HTTPException(400, str(exc)) from None
