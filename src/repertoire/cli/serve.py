"""The ``serve`` command: the studio's server on this machine (loopback unless told otherwise).

    $ repertoire serve                       # http://127.0.0.1:8765, workspace ./studio
    $ repertoire serve --port 9000 --workspace lab
    $ repertoire serve --host 0.0.0.0        # reachable from the network: prints a warning

The server binds 127.0.0.1 by default: anyone who can reach it can read and write the
workspace and move the robot, so opening it to the network is an explicit choice (``--host``).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from repertoire.errors import ParameterError

LOOPBACK = "127.0.0.1"
DEFAULT_PORT = 8765


def add_parsers(sub: Any, parser_class: type[argparse.ArgumentParser]) -> None:
    """Add the ``serve`` command to ``sub``."""
    serve = sub.add_parser("serve", help="start the browser studio's server (loopback only)")
    serve.add_argument(
        "--port", type=int, default=DEFAULT_PORT, help="TCP port (default: %(default)s)"
    )
    serve.add_argument(
        "--workspace",
        type=Path,
        default=Path("studio"),
        help="the folder the studio reads and writes (default: ./studio)",
    )
    serve.add_argument(
        "--host",
        default=None,
        help=f"address to bind (default {LOOPBACK}); any other address opens the studio to the "
        "network",
    )


def cmd_serve(args: argparse.Namespace) -> int:
    """Run the studio's server until interrupted."""
    import uvicorn

    from repertoire.web.app import create_app

    if not 0 < args.port < 65536:
        raise ParameterError(f"--port {args.port} is not a TCP port; use 1-65535", param="port")
    if args.workspace.exists() and not args.workspace.is_dir():
        raise ParameterError(
            f"--workspace {args.workspace} is a file; give a folder", param="workspace"
        )
    host = args.host or LOOPBACK
    if args.host is not None and host not in (LOOPBACK, "localhost", "::1"):
        print(
            f"warning: serving on {host}: anyone who can reach it can read and write "
            f"{args.workspace} and drive the robot",
            file=sys.stderr,
        )
    app = create_app(args.workspace)
    print(f"studio: http://{host}:{args.port} (workspace {args.workspace.resolve()})", flush=True)
    uvicorn.run(app, host=host, port=args.port, log_level="warning")
    return 0
