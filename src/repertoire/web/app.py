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
=======================  ==================================================================

Bad requests get the engine's one-line message: 400 for a malformed program, 403 for a file
name outside the workspace, 404 for a missing file, 413 for an upload over the limit, 422 for a
body that is not what the endpoint takes (pydantic). Programs are data: XML parsed safely
(defusedxml), never evaluated.
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any

from fastapi import FastAPI, HTTPException, Request, Response
from fastapi.responses import JSONResponse
from pydantic import BaseModel, Field

from repertoire.errors import RepertoireError
from repertoire.version import __version__
from repertoire.web.workspace import MAX_UPLOAD, OutsideWorkspace, TooLarge, Workspace

log = logging.getLogger(__name__)

MAX_XML = 4 * 1024 * 1024  # [characters] a program or database sent in a request body


class WireQuery(BaseModel):
    """Would a wire from ``source`` ("node.port" or "$input") to ``target`` fit ``program``?"""

    program: str = Field(max_length=MAX_XML, description="the program's XML, as edited")
    source: str = Field(max_length=200)
    target: str = Field(max_length=200)
    database: str | None = Field(None, max_length=1000, description="workspace file of the DB")


class CheckQuery(BaseModel):
    """The problems of ``program`` (XML) against the workspace database ``database``."""

    program: str = Field(max_length=MAX_XML)
    database: str | None = Field(None, max_length=1000)


def create_app(workspace: Path) -> FastAPI:
    """The studio's app over the folder ``workspace`` (made if missing)."""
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

    return app


def _engine(call: Any) -> Any:
    """Run an engine call; its RepertoireError becomes a 400 with the engine's own message."""
    try:
        return call()
    except RepertoireError as exc:
        raise HTTPException(400, str(exc)) from None
