"""The Teach (mobile robot) page's server: the live session and its endpoints."""

import time

import numpy as np
import pytest
from fastapi.testclient import TestClient

import repertoire as rp
from repertoire.demonstration.dataset import Demonstration
from repertoire.web.app import create_app
from repertoire.web.mobile_session import V_MAX, MobileSession
from repertoire.web.runs import BusyError
from repertoire.web.workspace import Workspace

API = "/api/teach/mobile"


def _until(check, timeout=20.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = check()
        if value:
            return value
        time.sleep(0.02)
    raise AssertionError("the condition never held")


@pytest.fixture
def session(tmp_path):
    s = MobileSession(Workspace(tmp_path / "lab"))
    yield s
    s.close()


@pytest.fixture
def client(tmp_path):
    with TestClient(create_app(tmp_path / "lab")) as c:
        yield c


def test_a_held_command_moves_the_robot_at_the_next_control_step(session):
    frames = []
    session.subscribe(frames.append)
    session.open("open-room")
    _until(lambda: len(frames) >= 3)
    still = frames[-1]["pose"]
    assert frames[-1]["votes"] and {v["name"] for v in frames[-1]["votes"]} >= {"avoid", "wander"}
    pressed, seen = time.monotonic(), len(frames)
    session.set_command(1.0, 0.0)
    moving = _until(lambda: next((f for f in frames[seen:] if f["pose"] != still), None))
    latency = time.monotonic() - pressed
    assert moving["pose"][0] > still[0]  # heading east: ahead is +x
    assert latency < 0.1
    # and steady keys keep the 10 Hz control rate
    start, count = time.monotonic(), len(frames)
    time.sleep(1.0)
    rate = (len(frames) - count) / (time.monotonic() - start)
    assert 8.5 <= rate <= 11.5


def test_a_recording_is_what_repertoire_record_writes_and_learn_fusion_reads(session):
    session.open("two-corridors")
    session.start_recording()
    with pytest.raises(BusyError):
        session.start_recording()
    session.set_command(1.0, 0.0)
    _until(lambda: session.rows >= 25)
    session.set_command(1.0, 0.6)
    _until(lambda: session.rows >= 40)
    state = session.stop()
    assert state["mode"] == "driving" and state["pending"]["rows"] >= 40
    saved = session.save("straight-then-left")
    assert saved["saved"] == "demos/straight-then-left.parquet"

    demo = Demonstration.read(session.workspace.resolve(saved["saved"]))
    scripted = rp.record_nav("two-corridors", "keep-left", steps=5).demonstration
    assert demo.columns == scripted.columns
    assert demo.meta["kind"] == "nav" and demo.meta["teacher"] == "person (studio)"
    assert demo.meta["world"] == "two-corridors" and demo.meta["rate"] == 10.0
    v = demo.table.column("cmd.v").to_numpy()
    assert len(demo) == saved["rows"] and np.isclose(v.max(), V_MAX)
    t = demo.table.column("t").to_numpy()
    assert t[0] == 0.0 and np.diff(t).min() == pytest.approx(0.1)

    learned = rp.learn_fusion([demo], n_particles=50)
    assert learned.summary()["contexts"] >= 1


def test_an_unsaved_recording_is_kept_when_the_next_one_starts(session):
    session.open("open-room")
    session.start_recording()
    _until(lambda: session.rows >= 5)
    first = session.stop()["pending"]["rows"]
    session.start_recording()
    kept = sorted(session.workspace.root.glob("demos/unsaved-*.parquet"))
    assert len(kept) == 1 and kept[0].name in session.describe()["notice"]
    assert len(Demonstration.read(kept[0])) == first
    session.stop()


def test_bad_names_are_refused_with_a_reason(session):
    session.open("open-room")
    for bad in ("", "../escape", "a/b", ".hidden", "x" * 70):
        with pytest.raises(rp.errors.ParameterError, match="name"):
            session.save(bad)
    with pytest.raises(Exception, match="no recording to save"):
        session.save("fine")


def test_the_api_records_saves_learns_and_runs(client, tmp_path):
    worlds = client.get(f"{API}/worlds").json()["worlds"]
    assert [w["name"] for w in worlds] == [n for n, _, _ in rp.describe_worlds()]
    assert client.post(f"{API}/world", json={"world": "nowhere"}).status_code == 400
    info = client.post(f"{API}/world", json={"world": "open-room"}).json()
    assert info["bounds"] == [0.0, 0.0, 12.0, 10.0] and len(info["laser"]["angles"]) == 181
    png = client.get(f"{API}/map.png").content
    assert png[:8] == b"\x89PNG\r\n\x1a\n"

    assert client.post(f"{API}/record").status_code == 201
    assert client.post(f"{API}/record").status_code == 409
    assert client.post(f"{API}/world", json={"world": "t-junction"}).status_code == 409
    assert client.post(f"{API}/command", json={"forward": 2, "turn": 0}).status_code == 422
    assert client.post(f"{API}/command", json={"forward": 1, "turn": 0.3}).json()["v"] == V_MAX
    _until(lambda: client.get(f"{API}/state").json()["rows"] >= 50)
    client.post(f"{API}/command", json={"forward": 0, "turn": 0})
    stopped = client.post(f"{API}/stop").json()
    assert stopped["mode"] == "driving" and stopped["pending"]["rows"] >= 50

    assert client.post(f"{API}/save", json={"name": "../up"}).status_code == 400
    saved = client.post(f"{API}/save", json={"name": "arc"})
    assert saved.status_code == 201 and saved.json()["saved"] == "demos/arc.parquet"
    listed = client.get(f"{API}/demos").json()["demonstrations"]
    assert listed == [
        {
            "name": "demos/arc.parquet",
            "rows": saved.json()["rows"],
            "world": "open-room",
            "teacher": "person (studio)",
        }
    ]
    assert client.get("/api/files/demos/arc.parquet").content[:4] == b"PAR1"

    missing = client.post(
        f"{API}/learn", json={"demonstrations": ["demos/no.parquet"], "name": "p"}
    )
    assert missing.status_code == 404
    started = client.post(
        f"{API}/learn",
        json={"demonstrations": ["demos/arc.parquet"], "name": "arc", "n_particles": 50},
    )
    assert started.status_code == 202
    done = _until(lambda: (s := client.get(f"{API}/learn").json())["status"] != "learning" and s)
    assert done["status"] == "done" and done["fraction"] == 1.0
    result = done["result"]
    assert result["primitives"][0] == "avoid" and result["weights"]
    top = result["weights"][0]
    assert top["id"] == "C1" and top["samples"] == max(w["samples"] for w in result["weights"])
    assert set(top["weights"]) == set(top["active"]) and all(
        v >= 0 for v in top["weights"].values()
    )
    assert result["posterior"] and len(result["posterior"][0]["estimates"][0]) == len(
        result["posterior"][0]["names"]
    )
    assert client.get(f"{API}/policies").json()["policies"] == ["policies/arc.json"]
    assert rp.run_policy("t-junction", tmp_path / "lab/policies/arc.json", steps=5).steps == 5

    ran = client.post(
        f"{API}/run", json={"policy": "policies/arc.json", "world": "t-junction", "steps": 20}
    )
    assert ran.status_code == 201 and ran.json()["name"] == "t-junction"
    assert client.post(f"{API}/record").status_code == 409
    last = _until(lambda: client.get(f"{API}/state").json()["last_run"])
    assert last["steps"] == 20 and last["world"] == "t-junction"
    assert (
        client.post(f"{API}/run", json={"policy": "nope.json", "world": "t-junction"}).status_code
        == 404
    )
    outside = client.post(f"{API}/run", json={"policy": "../x.json", "world": "t-junction"})
    assert outside.status_code == 403


def test_a_browser_gone_mid_recording_stops_the_robot_and_keeps_the_recording(client, tmp_path):
    client.post(f"{API}/world", json={"world": "open-room"})
    with client.websocket_connect("/ws/teach/mobile") as live:
        assert live.receive_json()["type"] == "state"
        client.post(f"{API}/record")
        live.send_json({"type": "drive", "forward": 1.0, "turn": 0.0})
        live.send_json({"type": "drive", "forward": 9})  # a bad message: one line back
        while (frame := live.receive_json())["type"] != "error":
            pass
        assert "turn" in frame["detail"]
        while (frame := live.receive_json()).get("rows", 0) < 20 or frame["velocity"][0] <= 0:
            pass
    state = _until(
        lambda: "went away" in ((s := client.get(f"{API}/state").json())["notice"] or "") and s
    )
    assert state["mode"] == "driving" and state["command"] == [0.0, 0.0]
    saved = sorted((tmp_path / "lab" / "demos").glob("unsaved-*.parquet"))
    assert len(saved) == 1 and saved[0].name in state["notice"]
    demo = Demonstration.read(saved[0])
    assert len(demo) >= 20 and demo.table.column("cmd.v").to_numpy().max() > 0


def test_a_workspace_map_is_a_world_and_names_outside_are_refused(client, tmp_path):
    rp.load_world("open-room").grid.save(tmp_path / "lab" / "maps" / "hall.yaml")
    assert "maps/hall.yaml" in client.get(f"{API}/worlds").json()["maps"]
    info = client.post(f"{API}/world", json={"world": "maps/hall.yaml"})
    assert info.status_code == 200 and info.json()["bounds"] == [0.0, 0.0, 12.0, 10.0]
    assert client.post(f"{API}/world", json={"world": "../hall.yaml"}).status_code == 403
    assert client.post(f"{API}/world", json={"world": "maps/none.yaml"}).status_code == 404
