"""The Teach page's live stream: its frame rate and the time from a key press to motion.

    $ python benchmarks/studio_latency.py                   # 50 presses, about 40 s
    $ python benchmarks/studio_latency.py --presses 20 --world two-corridors

Prints one JSON line. The studio's server (``create_app`` on uvicorn) runs in a thread on a
free loopback port over a temporary workspace; a WebSocket client (the ``websockets`` package,
as a browser would) opens ``/ws/teach/mobile`` and measures:

    (a) the stream: frames a second over ``--seconds`` with no key held (the control rate is
        10 Hz, so 10 is the target);
    (b) press -> motion: with the robot at rest, send ``{"type": "drive", "forward": 1}`` (a
        held arrow key) at a random phase of the control clock and time until the first frame
        whose pose differs from the resting pose arrives; release (``forward 0``), wait for
        rest, repeat ``--presses`` times, alternating ahead and back so the robot stays put.

The reference is the same press -> motion through a ``MobileSession`` directly, in the same
process (``set_command`` and a frame callback: no HTTP, no JSON, no socket), so
``ratio_median`` is what the WebSocket path adds on top of the session's own pacing. The
issue's bound is under 100 ms from press to motion; ``press_to_motion_ms.p95`` is the figure
to hold against it. Needs the ``test`` extra (``websockets``).
"""

from __future__ import annotations

import argparse
import itertools
import json
import logging
import platform
import random
import socket
import statistics
import sys
import tempfile
import threading
import time
import urllib.request
from collections.abc import Callable
from pathlib import Path
from typing import Any

import repertoire

REST_FRAMES = 2  # frames in a row with the same pose: the robot is at rest


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def serve(workspace: Path) -> tuple[Any, threading.Thread, str]:
    """The studio in a thread on a free port: (server, thread, base URL)."""
    import uvicorn

    from repertoire.web.app import create_app

    port = free_port()
    server = uvicorn.Server(
        uvicorn.Config(create_app(workspace), host="127.0.0.1", port=port, log_level="warning")
    )
    thread = threading.Thread(target=server.run, daemon=True)
    thread.start()
    deadline = time.monotonic() + 20
    while not server.started:
        if time.monotonic() > deadline or not thread.is_alive():
            raise RuntimeError("the studio's server did not start")
        time.sleep(0.05)
    return server, thread, f"127.0.0.1:{port}"


def post(base: str, path: str, body: dict[str, Any]) -> Any:
    request = urllib.request.Request(
        f"http://{base}{path}",
        data=json.dumps(body).encode(),
        headers={"Content-Type": "application/json"},
        method="POST",
    )
    with urllib.request.urlopen(request, timeout=10) as answer:
        return json.loads(answer.read())


def figures(samples: list[float]) -> dict[str, float]:
    """Median, 95th percentile, min and max in milliseconds."""
    ms = sorted(1000.0 * s for s in samples)
    p95 = ms[min(len(ms) - 1, round(0.95 * (len(ms) - 1)))]
    return {
        "median": round(statistics.median(ms), 1),
        "p95": round(p95, 1),
        "min": round(ms[0], 1),
        "max": round(ms[-1], 1),
    }


def presses(
    n: int,
    press: Callable[[float], None],
    frame: Callable[[float], tuple[list[float], float]],
    rng: random.Random,
) -> list[float]:
    """``n`` press -> motion times: ``press(forward)`` sends the command, ``frame(timeout)``
    gives the next frame's pose and its arrival time (perf_counter)."""
    times = []
    for i in range(n):
        press(0.0)
        pose, same = frame(5.0)[0], 0
        while same < REST_FRAMES:  # at rest: the pose stops changing
            now = frame(5.0)[0]
            same = same + 1 if now == pose else 0
            pose = now
        time.sleep(rng.uniform(0.0, 0.1))  # a random phase of the 10 Hz control clock
        start = time.perf_counter()
        press(1.0 if i % 2 == 0 else -1.0)
        while True:
            now, arrived = frame(5.0)
            if now != pose:
                times.append(arrived - start)
                break
    press(0.0)
    return times


def over_websocket(base: str, n: int, seconds: float, rng: random.Random) -> dict[str, Any]:
    """Frame rate and press -> motion through ``/ws/teach/mobile``."""
    from websockets.sync.client import connect

    with connect(f"ws://{base}/ws/teach/mobile", max_size=None) as ws:

        def frame(timeout: float) -> tuple[list[float], float]:
            while True:
                data = json.loads(ws.recv(timeout=timeout))
                if data.get("type") == "frame":
                    return data["pose"], time.perf_counter()

        def press(forward: float) -> None:
            ws.send(json.dumps({"type": "drive", "forward": forward, "turn": 0.0}))

        press(0.0)
        frame(5.0)
        arrivals, end = [], time.perf_counter() + seconds
        while time.perf_counter() < end:
            arrivals.append(frame(5.0)[1])
        hz = (len(arrivals) - 1) / (arrivals[-1] - arrivals[0])
        gaps = [b - a for a, b in itertools.pairwise(arrivals)]
        return {
            "hz": hz,
            "gap": figures(gaps),
            "frames": len(arrivals),
            "latency": presses(n, press, frame, rng),
        }


def direct(world: str, n: int, rng: random.Random) -> list[float]:
    """Press -> motion through a ``MobileSession`` in this process: the reference."""
    import queue

    from repertoire.web.mobile_session import MobileSession
    from repertoire.web.workspace import Workspace

    with tempfile.TemporaryDirectory() as tmp:
        session = MobileSession(Workspace(Path(tmp)))
        frames: queue.Queue[tuple[list[float], float]] = queue.Queue()
        session.subscribe(lambda f: frames.put((f["pose"], time.perf_counter())))
        session.open(world)
        try:
            return presses(
                n, lambda f: session.set_command(f, 0.0), lambda t: frames.get(True, t), rng
            )
        finally:
            session.close()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--presses", type=int, default=50, help="key presses timed")
    parser.add_argument("--seconds", type=float, default=5.0, help="seconds of stream timed")
    parser.add_argument("--world", default="open-room", help="built-in world to drive in")
    parser.add_argument("--seed", type=int, default=0, help="seed of the presses' phases")
    args = parser.parse_args(argv)
    if args.presses < 2 or args.seconds <= 0.5:
        parser.error("--presses must be at least 2 and --seconds more than 0.5")
    logging.basicConfig(level=logging.WARNING)
    rng = random.Random(args.seed)

    with tempfile.TemporaryDirectory() as tmp:
        server, thread, base = serve(Path(tmp))
        try:
            try:
                post(base, "/api/teach/mobile/world", {"world": args.world})
            except urllib.error.HTTPError as exc:
                print(f"error: {json.loads(exc.read())['detail']}", file=sys.stderr)
                return 2
            ws = over_websocket(base, args.presses, args.seconds, rng)
        finally:
            server.should_exit = True
            thread.join(10)
    reference = direct(args.world, args.presses, rng)

    ws_ms, ref_ms = figures(ws["latency"]), figures(reference)
    report = {
        "benchmark": "studio_latency",
        "stream_hz": round(ws["hz"], 2),
        "frame_gap_ms": ws["gap"],
        "press_to_motion_ms": ws_ms,
        "direct_press_to_motion_ms": ref_ms,
        "ratio_median": round(ws_ms["median"] / ref_ms["median"], 2),
        "ratio_p95": round(ws_ms["p95"] / ref_ms["p95"], 2),
        "under_100ms": sum(t < 0.1 for t in ws["latency"]),
        "presses": args.presses,
        "stream_seconds": args.seconds,
        "control_rate_hz": 10.0,
        "world": args.world,
        "seed": args.seed,
        "repertoire_version": repertoire.__version__,
        "python": platform.python_version(),
        "machine": platform.machine(),
    }
    print(json.dumps(report))
    return 0


if __name__ == "__main__":
    sys.exit(main())
