"""Runs in the studio: start a program, watch its events, teach it where it pauses, stop it."""

import shutil
import time
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from repertoire.web.app import create_app

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "programs"
WAITS = 10  # ten waits of 50 s: long enough to be caught running (about 10 s of wall time)
WAITING = (
    '<?xml version="1.0" encoding="UTF-8"?>\n<PROGRAM name="wait" version="1">\n'
    '  <BODY start="rest0">\n'
    + "".join(
        f'    <NODE id="rest{i}" primitive="WAIT"><VALUE port="seconds">50</VALUE></NODE>\n'
        for i in range(WAITS)
    )
    + "".join(f'    <NEXT from="rest{i}" to="rest{i + 1}"/>\n' for i in range(WAITS - 1))
    + "  </BODY>\n</PROGRAM>\n"
)


@pytest.fixture
def studio(tmp_path):
    lab = tmp_path / "lab"
    shutil.copytree(EXAMPLES, lab)
    (lab / "wait.xml").write_text(WAITING)
    app = create_app(lab)
    return TestClient(app), app.state.runs, lab


def _until(client, wanted, timeout=120.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        body = client.get("/api/runs/current").json()
        if body["status"] in wanted:
            return body
        time.sleep(0.05)
    raise AssertionError(f"the run never reached {wanted}")


def test_a_run_pauses_for_training_is_taught_from_a_file_and_finishes(studio):
    import repertoire as rp

    client, _, lab = studio
    start = {"program": "pour.xml", "database": "kitchen.xml", "world": "two-corridors", "seed": 1}
    assert client.post("/api/runs", json=start).status_code == 201
    paused = _until(client, ("paused",))
    request = paused["request"]
    assert request["kind"] == "drive" and request["node"].endswith("/drive")
    drive = rp.record_nav("two-corridors", "keep-left", steps=150, seed=1).demonstration
    drive.write(lab / "kitchen.parquet")
    taught = client.post(
        "/api/runs/current/train",
        json={"node": request["node"], "demonstration": "kitchen.parquet"},
    )
    assert taught.status_code == 200
    assert _until(client, ("succeeded", "failed"))["status"] == "succeeded"
    with client.websocket_connect("/ws/events") as socket:  # the whole stream, from the start
        seen = []
        while (event := socket.receive_json())["event"] != "idle":
            seen.append(event["event"])
    assert seen[0] == "run_started" and "training_requested" in seen and "trained" in seen
    assert seen.count("run_finished") == 2  # paused once, then finished


def test_a_second_run_is_refused_while_one_runs_and_stop_halts_the_robot(studio):
    client, slot, _ = studio
    start = {"program": "wait.xml", "world": "two-corridors"}
    assert client.post("/api/runs", json=start).status_code == 201
    again = client.post("/api/runs", json=start)
    assert again.status_code == 409 and "running" in again.json()["detail"]
    stopped = client.post("/api/runs/current/stop").json()
    assert stopped["status"] == "stopped"
    last = slot.run.actions[-1]
    assert (last.v, last.omega) == (0.0, 0.0)  # the zero command
    assert client.post("/api/runs", json=start).status_code == 201  # free again
    client.post("/api/runs/current/stop")


def test_a_browser_that_leaves_mid_run_stops_the_robot(studio):
    client, slot, _ = studio
    client.post("/api/runs", json={"program": "wait.xml", "world": "two-corridors"})
    with client.websocket_connect("/ws/events") as socket:
        assert socket.receive_json()["event"] == "run_started"
    assert slot.wait(10.0) == "stopped"


def test_bad_run_requests_are_refused_before_anything_moves(studio):
    client, slot, _ = studio
    missing = client.post("/api/runs", json={"program": "none.xml", "world": "two-corridors"})
    assert missing.status_code == 404
    outside = client.post("/api/runs", json={"program": "../x.xml", "world": "two-corridors"})
    assert outside.status_code == 403
    neither = client.post("/api/runs", json={"program": "wait.xml"})
    assert neither.status_code == 400 and "world" in neither.json()["detail"]
    assert client.post("/api/runs", json={"program": "wait.xml", "seed": -1}).status_code == 422
    untrained = client.post(
        "/api/runs/current/train", json={"node": "rest0", "demonstration": "pour.xml"}
    )
    assert untrained.status_code == 409 and slot.status == "none"


CAMERA = (
    '<?xml version="1.0" encoding="UTF-8"?>\n<PROGRAM name="cam" version="1">\n'
    '  <BODY start="look"><NODE id="look" primitive="MOVE_CAMERA"/></BODY>\n</PROGRAM>\n'
)


def test_a_run_is_built_run_taught_and_resumed_in_one_thread_and_a_broken_one_fails(studio):
    import threading

    from repertoire.demonstration.keypresses import KeyPress, write_key_presses

    client, slot, lab = studio
    (lab / "cam.xml").write_text(CAMERA)
    seen = []
    client.post("/api/runs", json={"program": "cam.xml", "task": "table"})
    _until(client, ("paused",))
    step = slot.run.send
    slot.run.send = lambda action: (seen.append(threading.get_ident()), step(action))
    write_key_presses(lab / "keys.csv", [KeyPress(0.5, "left")])
    taught = client.post(
        "/api/runs/current/train", json={"node": "look", "demonstration": "keys.csv"}
    )
    assert taught.status_code == 200
    ended = _until(client, ("succeeded", "failed"))
    # the table's head camera is fixed: the robot refuses head commands; the slot says so
    assert ended["status"] == "failed" and "fixed head camera" in ended["error"]
    assert client.get("/api/runs/current").json()["status"] == "failed"
    worker = slot.call(threading.get_ident)
    assert seen and set(seen) == {worker} != {threading.get_ident()}
