"""The studio's manipulator camera stream: frames per second and frame size delivered over the
WebSocket at 320x240, against rendering and encoding the same frames directly.

    $ python benchmarks/studio_camera.py                     # door, 10 s of streaming
    $ python benchmarks/studio_camera.py --task window --seconds 20

Prints one JSON line. The server is the studio's own app (``create_app`` over a temporary
workspace) on uvicorn in a thread on a free loopback port; the client is a ``websockets``
connection to ``/ws/teach/manip`` in the same process, holding keys that sway the tool back and
forth so that every frame shows motion::

    session thread: robot.step at 50 Hz --every 5th step--> render head + hand --> JPEG
        --> updates_since --> WebSocket (binary: camera byte + JPEG) --> this client counts
            frames per camera, their sizes and the gaps between them

The issue's target is 10 frames per second per camera at 320x240. The reference, measured in
the same process after the stream, renders and encodes the same two cameras of the same scene
directly (``MobileManipulator.render`` and ``cv2.imencode``, no server, no physics):
``direct_ms_per_frame_pair`` is its wall time, ``direct_cpu_ms_per_frame_pair`` its CPU time,
and ``direct_cores_at_10fps`` the share of one core the bare images take at 10 frames per
second. ``stream_cores`` is the process's CPU time
per wall second while streaming (physics, control, rendering, encoding, JSON state, WebSocket,
and this client); ``ratio_stream_vs_direct`` is the one over the other: what the whole live
session costs per unit of bare camera work.
"""

from __future__ import annotations

import argparse
import asyncio
import itertools
import json
import platform
import socket
import statistics
import sys
import tempfile
import threading
import time
import urllib.request
from importlib.metadata import version
from pathlib import Path

import cv2
import numpy as np

import repertoire
import repertoire.world.manipulator  # sets MUJOCO_GL before MuJoCo loads (only ever after it)
from repertoire.web.manip_session import CAMERAS

TARGET_FPS = 10.0


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _serve(workspace: Path) -> tuple[object, int, threading.Thread]:
    import uvicorn

    from repertoire.web.app import create_app

    port = _free_port()
    config = uvicorn.Config(create_app(workspace), host="127.0.0.1", port=port, log_level="warning")
    server = uvicorn.Server(config)
    thread = threading.Thread(target=server.run, daemon=True)
    thread.start()
    deadline = time.monotonic() + 30
    while not server.started:
        if time.monotonic() > deadline or not thread.is_alive():
            raise RuntimeError("the studio's server did not start")
        time.sleep(0.05)
    return server, port, thread


def _post(port: int, path: str, body: dict[str, object]) -> dict[str, object]:
    request = urllib.request.Request(
        f"http://127.0.0.1:{port}{path}",
        data=json.dumps(body).encode(),
        headers={"Content-Type": "application/json"},
        method="POST",
    )
    with urllib.request.urlopen(request, timeout=60) as answer:
        return dict(json.loads(answer.read()))


async def _stream(port: int, seconds: float, warmup: float) -> dict[str, object]:
    """Count the frames of each camera over ``seconds`` after ``warmup`` s."""
    import websockets

    arrivals: dict[int, list[float]] = {i: [] for i in range(len(CAMERAS))}
    sizes: list[int] = []
    states = 0
    sample: bytes = b""
    async with websockets.connect(f"ws://127.0.0.1:{port}/ws/teach/manip", max_size=2**22) as ws:
        begin = time.perf_counter()
        start = begin + warmup
        end = start + seconds
        sway, cpu0 = 0, 0.0
        while (now := time.perf_counter()) < end:
            if int(now - begin) != sway:  # one second forward, one back
                sway = int(now - begin)
                await ws.send(json.dumps({"keys": ["w" if sway % 2 else "s"]}))
            if cpu0 == 0.0 and now >= start:
                cpu0 = time.process_time()
            try:
                message = await asyncio.wait_for(ws.recv(), timeout=max(0.01, end - now))
            except TimeoutError:
                break
            stamp = time.perf_counter()
            if stamp < start:
                continue
            if isinstance(message, bytes):
                arrivals[message[0]].append(stamp)
                sizes.append(len(message) - 1)
                sample = sample or message[1:]
            else:
                states += 1
        cpu = time.process_time() - cpu0
        await ws.send(json.dumps({"keys": []}))
    image = cv2.imdecode(np.frombuffer(sample, np.uint8), cv2.IMREAD_COLOR)
    gaps = [1e3 * (b - a) for times in arrivals.values() for a, b in itertools.pairwise(times)]
    return {
        "fps": {CAMERAS[i]: round(len(t) / seconds, 2) for i, t in arrivals.items()},
        "frame_bytes_mean": round(statistics.fmean(sizes)) if sizes else 0,
        "frame_bytes_max": max(sizes, default=0),
        "frame_shape": list(image.shape) if image is not None else None,
        "gap_ms_median": round(statistics.median(gaps), 1) if gaps else None,
        "gap_ms_p95": round(float(np.percentile(gaps, 95)), 1) if gaps else None,
        "states_per_s": round(states / seconds, 1),
        "stream_cores": round(cpu / seconds, 3),
    }


def _direct(task: str, frames: int, width: int, height: int) -> tuple[float, float]:
    """Wall and CPU seconds per pair of frames (head + hand) rendered and JPEG-encoded
    directly."""
    from repertoire.world.manipulator.robot import MobileManipulator

    robot = MobileManipulator(task)
    for camera in CAMERAS:  # the renderer's first use makes its OpenGL context
        robot.render(camera, width, height)
    start, cpu = time.perf_counter(), time.process_time()
    for _ in range(frames):
        for camera in CAMERAS:
            rgb = robot.render(camera, width, height)
            cv2.imencode(
                ".jpg", np.ascontiguousarray(rgb[:, :, ::-1]), [cv2.IMWRITE_JPEG_QUALITY, 80]
            )
    return (time.perf_counter() - start) / frames, (time.process_time() - cpu) / frames


def main(argv: list[str] | None = None) -> int:
    """Stream, then time the reference; print one JSON line."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", default="door", choices=["door", "window", "household"])
    parser.add_argument("--seconds", type=float, default=10.0, help="streaming time measured")
    parser.add_argument("--warmup", type=float, default=1.5, help="streaming time not measured")
    parser.add_argument("--frames", type=int, default=100, help="reference frame pairs")
    args = parser.parse_args(argv)
    if not (args.seconds > 0 and args.warmup >= 0 and args.frames > 0):
        print("studio_camera: error: --seconds and --frames must be > 0", file=sys.stderr)
        return 2
    with tempfile.TemporaryDirectory() as folder:
        server, port, thread = _serve(Path(folder) / "studio")
        try:
            _post(port, "/api/teach/manip/session", {"task": args.task, "seed": 0})
            stream = asyncio.run(_stream(port, args.seconds, args.warmup))
        finally:
            server.should_exit = True  # type: ignore[attr-defined]
            thread.join(10)
    pair, pair_cpu = _direct(args.task, args.frames, 320, 240)
    fps = stream["fps"]
    assert isinstance(fps, dict)
    direct_cores = pair_cpu * TARGET_FPS
    print(
        json.dumps(
            {
                "task": args.task,
                "width": 320,
                "height": 240,
                "seconds": args.seconds,
                "target_fps": TARGET_FPS,
                **{f"fps_{c}": v for c, v in fps.items()},
                "meets_target": all(v >= 0.95 * TARGET_FPS for v in fps.values()),
                **{k: v for k, v in stream.items() if k != "fps"},
                "direct_ms_per_frame_pair": round(1e3 * pair, 2),
                "direct_cpu_ms_per_frame_pair": round(1e3 * pair_cpu, 2),
                "direct_fps_max": round(1.0 / pair, 1),
                "direct_cores_at_10fps": round(direct_cores, 3),
                "ratio_stream_vs_direct": round(float(stream["stream_cores"]) / direct_cores, 2),  # type: ignore[arg-type]
                "versions": {
                    "repertoire": repertoire.__version__,
                    "mujoco": version("mujoco"),
                    "opencv": cv2.__version__,
                    "python": platform.python_version(),
                },
            }
        )
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
