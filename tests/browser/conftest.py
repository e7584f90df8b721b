"""Browser tests of the studio: a real server on a free loopback port, Debian's Chromium driven
by Playwright, and a screenshot of each page kept for the test report.

Chromium is the system's (``apt-get install chromium``, ``/usr/bin/chromium``), never one
Playwright downloads. Without it the tests skip, unless ``REPERTOIRE_REQUIRE_BROWSER=1`` (set by
``.ci/run``, which installs it), where a missing browser fails them. Screenshots go to
``build/screenshots`` (or ``REPERTOIRE_SCREENSHOTS``) and their paths are recorded as test
properties, so the JUnit report names them.
"""

from __future__ import annotations

import os
import socket
import threading
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import pytest

CHROMIUM = Path(os.environ.get("REPERTOIRE_CHROMIUM", "/usr/bin/chromium"))
SHOTS = Path(
    os.environ.get("REPERTOIRE_SCREENSHOTS", Path(__file__).parents[2] / "build/screenshots")
)
#: Flags for a headless Chromium as root on a machine with no network but loopback.
CHROMIUM_ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]


@dataclass
class Studio:
    """A running studio: its address and its workspace folder."""

    url: str
    workspace: Path
    app: object


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@pytest.fixture
def studio(tmp_path: Path) -> Iterator[Studio]:
    """``repertoire serve`` in a thread, over a fresh workspace."""
    import uvicorn

    from repertoire.web.app import create_app

    workspace = tmp_path / "studio"
    app = create_app(workspace)
    port = _free_port()
    server = uvicorn.Server(uvicorn.Config(app, host="127.0.0.1", port=port, log_level="warning"))
    thread = threading.Thread(target=server.run, daemon=True)
    thread.start()
    deadline = time.monotonic() + 20
    while not server.started:
        if time.monotonic() > deadline or not thread.is_alive():
            raise RuntimeError("the studio's server did not start")
        time.sleep(0.05)
    yield Studio(f"http://127.0.0.1:{port}", workspace, app)
    server.should_exit = True
    thread.join(10)


@pytest.fixture(scope="session")
def browser():
    """One headless Chromium per test process."""
    if not CHROMIUM.is_file():
        if os.environ.get("REPERTOIRE_REQUIRE_BROWSER") == "1":
            pytest.fail(f"no browser at {CHROMIUM}; apt-get install -y chromium")
        pytest.skip(f"no browser at {CHROMIUM} (apt-get install -y chromium)")
    from playwright.sync_api import sync_playwright

    with sync_playwright() as pw:
        chromium = pw.chromium.launch(
            executable_path=str(CHROMIUM), headless=True, args=CHROMIUM_ARGS
        )
        yield chromium
        chromium.close()


@pytest.fixture
def page(browser, studio: Studio):
    """A fresh page (1400 x 900) on the studio; console errors fail the test at the end."""
    context = browser.new_context(viewport={"width": 1400, "height": 900})
    tab = context.new_page()
    errors: list[str] = []
    tab.on("pageerror", lambda exc: errors.append(str(exc)))
    tab.set_default_timeout(20_000)
    yield tab
    context.close()
    assert not errors, f"the page raised: {errors}"


@pytest.fixture
def screenshot(request, page):
    """``screenshot(name)``: the page as ``build/screenshots/<test>-<name>.png``."""

    def take(name: str) -> Path:
        SHOTS.mkdir(parents=True, exist_ok=True)
        path = SHOTS / f"{request.node.name}-{name}.png"
        page.screenshot(path=str(path), full_page=True)
        request.node.user_properties.append(("screenshot", str(path)))
        return path

    return take
