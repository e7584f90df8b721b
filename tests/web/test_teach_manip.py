"""Teaching the manipulator from the studio: drive, label, record, save, learn, recognise."""

import json
import time

import cv2
import numpy as np
import pytest
from fastapi.testclient import TestClient

import repertoire.world.manipulator  # noqa: F401  (before anything loads MuJoCo)
from repertoire.api import record_manip
from repertoire.demonstration.dataset import Demonstration
from repertoire.errors import ParameterError
from repertoire.web.app import create_app
from repertoire.web.manip_session import ManipSession, check_name


@pytest.fixture
def lab(tmp_path):
    app = create_app(tmp_path / "lab")
    with TestClient(app) as client:
        yield client, tmp_path / "lab"
        client.post("/api/teach/manip/stop")


def _wait_rows(client, rows, timeout=20.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        state = client.get("/api/teach/manip/session").json()
        if state.get("rows", 0) >= rows:
            return state
        time.sleep(0.05)
    raise AssertionError(f"fewer than {rows} rows recorded: {state}")


def test_a_labelled_take_is_saved_as_record_manip_writes_it(lab):
    client, root = lab
    setup = client.get("/api/teach/manip/setup").json()
    door = next(t for t in setup["tasks"] if t["name"] == "door")
    assert door["behaviors"][:4] == ["stand-still", "force-following", "turning", "pulling"]
    assert {"key": "w", "axis": "vx", "sign": 1.0} in setup["keys"]

    state = client.post("/api/teach/manip/session", json={"task": "door", "seed": 2}).json()
    assert (state["task"], state["seed"], state["recording"]) == ("door", 2, False)
    assert (
        client.post("/api/teach/manip/input", json={"label": "force-following"}).status_code == 200
    )
    assert client.post("/api/teach/manip/record").status_code == 201
    assert client.post("/api/teach/manip/record").status_code == 409  # a second recorder
    client.post("/api/teach/manip/input", json={"keys": ["w"]})
    _wait_rows(client, 30)
    client.post("/api/teach/manip/input", json={"keys": ["r", "u"], "label": "my push"})
    rows = _wait_rows(client, 60)["rows"]
    take = client.post("/api/teach/manip/stop").json()
    assert take["rows"] >= rows and take["labels"] == ["force-following", "my push"]

    assert client.post("/api/teach/manip/save", json={"name": "../x"}).status_code == 422
    saved = client.post("/api/teach/manip/save", json={"name": "mine"})
    assert saved.status_code == 201 and saved.json()["saved"] == "demos/mine.parquet"
    assert client.post("/api/teach/manip/save", json={"name": "mine"}).status_code == 409

    demo = Demonstration.read(root / "demos/mine.parquet")
    assert demo.meta["kind"] == "manip" and demo.meta["task"] == "door" and demo.meta["seed"] == 2
    assert demo.meta["labels"] == ["force-following", "my push"]
    labels = demo.column("label")
    pushed = labels == "force-following"
    # the keys are the operator's twist: w is +vx at 0.1 m/s, then r and u are +vz and +wz;
    # Stop lets go of every key, so the last row is a zero twist
    assert np.isclose(demo.column("cmd.vx")[pushed][-5:], 0.1).all()
    assert np.isclose(demo.column("cmd.vz")[~pushed][-6:-1], 0.1).all()
    assert np.isclose(demo.column("cmd.wz")[~pushed][-6:-1], 0.4).all()
    assert np.allclose([demo.column(f"cmd.{a}")[-1] for a in ("vx", "vz", "wz")], 0.0)
    x = demo.column("ee.x")
    assert x[pushed][-1] - x[0] > 0.02  # the tool went forward while w was held
    assert len(demo) / demo.rate == pytest.approx(len(demo) * 0.02)

    listed = client.get("/api/teach/manip/demos").json()["demos"]
    assert [(d["name"], d["labels"]) for d in listed] == [
        ("demos/mine.parquet", ["force-following", "my push"])
    ]


def test_the_live_view_streams_both_cameras_and_leaving_mid_take_keeps_it(lab):
    client, root = lab
    client.post("/api/teach/manip/session", json={"task": "window"})
    seen: dict[int, bytes] = {}
    wrench = []
    with client.websocket_connect("/ws/teach/manip") as ws:
        ws.send_text(json.dumps({"keys": ["a"], "label": "plane-move"}))
        deadline = time.monotonic() + 30
        state: dict = {}
        while time.monotonic() < deadline and not (
            len(seen) == 2 and len(wrench) >= 20 and state.get("label") == "plane-move"
        ):
            message = ws.receive()
            if message.get("bytes"):
                seen[message["bytes"][0]] = message["bytes"][1:]
            elif message.get("text"):
                state = json.loads(message["text"])
                wrench += state["wrench"]
        assert state["label"] == "plane-move" and state["operator"][1] == pytest.approx(0.1)
        assert client.post("/api/teach/manip/record").status_code == 201
        _wait_rows(client, 25)
    # the browser went away mid-take: the take stops, the robot gets a zero twist, it is kept
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        state = client.get("/api/teach/manip/session").json()
        if not state["recording"] and (state.get("take") or {}).get("saved_as"):
            break  # stopped, then written under its automatic name
        time.sleep(0.05)
    assert not state["recording"]
    assert state["take"]["saved_as"].startswith("demos/unsaved-window-")
    kept = Demonstration.read(root / state["take"]["saved_as"])
    assert len(kept) >= 25 and kept.meta["labels"] == ["plane-move"]
    assert client.post("/api/teach/manip/input", json={}).json()["operator"] == [0.0] * 6

    for camera in (0, 1):  # head and hand, 320 x 240 JPEG
        image = cv2.imdecode(np.frombuffer(seen[camera], np.uint8), cv2.IMREAD_COLOR)
        assert image.shape == (240, 320, 3) and image.std() > 5
    assert all(len(w) == 7 and all(np.isfinite(w)) for w in wrench)  # t, fx .. tz


def test_learning_a_recognizer_and_recognising_a_demonstration(lab):
    client, root = lab
    for seed in (1, 2):
        record_manip("door", seed=seed).demonstration.write(root / f"demos/door-{seed}.parquet")
    assert (
        client.post(
            "/api/teach/manip/learn", json={"demonstrations": ["demos/none.parquet"], "name": "m"}
        ).status_code
        == 404
    )
    answer = client.post(
        "/api/teach/manip/learn",
        json={"demonstrations": ["demos/door-1.parquet", "demos/door-2.parquet"], "name": "door"},
    )
    assert answer.status_code == 202 and answer.json()["total"] == 4
    deadline = time.monotonic() + 60
    while (job := client.get("/api/teach/manip/learn").json())["status"] == "learning":
        assert time.monotonic() < deadline
        time.sleep(0.1)
    assert job["status"] == "done" and job["done"] == job["total"]
    assert job["summary"]["labels"] == ["stand-still", "force-following", "turning", "pulling"]
    assert client.get("/api/teach/manip/models").json()["models"] == ["models/door.model"]

    rec = client.post(
        "/api/teach/manip/recognize",
        json={"model": "models/door.model", "demonstration": "demos/door-1.parquet"},
    ).json()
    assert rec["sequence"] == [
        "stand-still",
        "force-following",
        "turning",
        "pulling",
        "stand-still",
    ]
    assert rec["frame_accuracy_final"] > 0.9
    assert [s["label"] for s in rec["segments"]] == rec["sequence"]
    samples = rec["samples"]
    assert len(samples["t"]) == len(samples["raw"]) == len(samples["final"]) > 100
    png = (root / rec["plot"]).read_bytes()
    assert png[:4] == b"\x89PNG" and rec["plot"] == "recognitions/door-1--door.png"
    assert b"<BEHAVIORS" in (root / rec["diagram"]).read_bytes()

    outside = {"model": "../door.model", "demonstration": "demos/door-1.parquet"}
    assert client.post("/api/teach/manip/recognize", json=outside).status_code == 403
    missing = {"model": "models/door.model", "demonstration": "demos/nope.parquet"}
    assert client.post("/api/teach/manip/recognize", json=missing).status_code == 404


def test_bad_input_says_what_is_wrong():
    with pytest.raises(ParameterError, match="unknown manipulator task"):
        ManipSession("kitchen")
    with pytest.raises(ParameterError, match="demonstration name"):
        check_name("a/b")
    session = ManipSession("door")
    with pytest.raises(ParameterError, match="6 finite numbers"):
        session.set_axes([1.0, 2.0])
    with pytest.raises(ParameterError, match="label"):
        session.set_label(" ")
