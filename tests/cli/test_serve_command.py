"""`repertoire serve`: the studio's server on loopback, as a user starts it."""

import os
import socket
import subprocess
import sys
import time
from pathlib import Path

import httpx

SRC = Path(__file__).resolve().parents[2] / "src"


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _start(tmp_path, *args):
    env = {**os.environ, "PYTHONPATH": str(SRC)}
    return subprocess.Popen(
        [sys.executable, "-m", "repertoire", "serve", *args],
        cwd=tmp_path,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def _wait(port: int, host: str = "127.0.0.1") -> dict:
    for _ in range(100):
        try:
            return httpx.get(f"http://{host}:{port}/api/health", timeout=1).json()
        except httpx.HTTPError:
            time.sleep(0.1)
    raise AssertionError("the server did not answer")


def test_serve_answers_on_loopback_with_its_workspace(tmp_path):
    port = _free_port()
    server = _start(tmp_path, "--port", str(port), "--workspace", "lab")
    try:
        health = _wait(port)
        assert health["status"] == "ok" and health["workspace"] == str((tmp_path / "lab").resolve())
    finally:
        server.terminate()
        out, err = server.communicate(timeout=10)
    assert f"http://127.0.0.1:{port}" in out
    assert "warning" not in err


def test_another_host_is_served_only_when_asked_and_with_a_warning(tmp_path):
    port = _free_port()
    server = _start(tmp_path, "--port", str(port), "--host", "0.0.0.0")
    try:
        _wait(port)
    finally:
        server.terminate()
        _, err = server.communicate(timeout=10)
    assert "warning: serving on 0.0.0.0" in err


def test_a_bad_port_is_one_line_and_exit_2(cli):
    result = cli("serve", "--port", "0")
    assert result.code == 2 and len(result.err.strip().splitlines()) == 1
    assert "--port" in result.err
