"""Teaching a paused run live from the Run page: drive it there, it resumes; feedback; camera."""

import shutil
import time
from pathlib import Path

import numpy as np
import pytest
from fastapi.testclient import TestClient

import repertoire as rp
from repertoire.programs.database import BehaviorDatabase
from repertoire.web.app import create_app

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "programs"
GO = (
    '<?xml version="1.0" encoding="UTF-8"?>\n<PROGRAM name="go" version="1">\n'
    '  <BODY start="go">\n'
    '    <NODE id="go" primitive="MOVE_TO"/>\n'
    '    <NODE id="rest" primitive="WAIT"><VALUE port="seconds">0.5</VALUE></NODE>\n'
    '    <NEXT from="go" to="rest"/>\n'
    "  </BODY>\n</PROGRAM>\n"
)


@pytest.fixture
def studio(tmp_path):
    lab = tmp_path / "lab"
    shutil.copytree(EXAMPLES, lab)
    (lab / "go.xml").write_text(GO)
    app = create_app(lab)
    with TestClient(app) as client:
        yield client, app.state.runs, lab
    app.state.runs.stop()


def _until(client, wanted, timeout=60.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        body = client.get("/api/runs/current").json()
        if body["status"] in wanted:
            return body
        time.sleep(0.05)
    raise AssertionError(f"the run never reached {wanted}")


def _drive(client, v, omega, seconds):
    """Hold keys for ``seconds`` of wall time (the page re-sends the twist while held)."""
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        assert client.post(
            "/api/runs/current/teach/drive", json={"v": v, "omega": omega}
        ).is_success
        time.sleep(0.2)


def test_a_paused_move_to_is_driven_live_and_the_run_goes_on_from_there(studio):
    client, slot, lab = studio
    start = {"program": "go.xml", "world": "open-room", "seed": 1}
    assert client.post("/api/runs", json=start).status_code == 201
    paused = _until(client, ("paused",))
    assert paused["request"]["kind"] == "drive" and paused["request"]["node"] == "go"
    before = np.array(slot.run.robot.pose[:2])
    began = client.post("/api/runs/current/teach/start").json()
    assert began["teaching"]["kind"] == "drive" and began["status"] == "paused"
    assert client.post("/api/runs/current/teach/start").status_code == 409  # one at a time
    _drive(client, 0.5, 0.0, 2.0)
    taught = client.post("/api/runs/current/teach/finish")
    assert taught.status_code == 200, taught.text
    name = taught.json()["demonstration"]
    assert name.startswith("training/live-go-") and (lab / name).is_file()
    demo = rp.Demonstration.read(lab / name)
    driven = float(np.hypot(*(demo.poses()[-1, :2] - before)))
    assert 0.6 < driven < 1.3  # about 2 s at 0.5 m/s, in real time
    assert _until(client, ("succeeded", "failed"))["status"] == "succeeded"
    kinds = [e["event"] for e in slot.events]
    assert (
        kinds.index("demonstration_started") < kinds.index("trained") < kinds.index("run_resumed")
    )
    reached = [e for e in slot.events if e["event"] == "node_finished" and e["node"] == "go"]
    x, y, _ = (float(v) for v in reached[-1]["outputs"]["reached"].split(","))
    assert np.hypot(x - demo.poses()[-1, 0], y - demo.poses()[-1, 1]) < 0.35
    assert "training" in (lab / "go.xml").read_text()  # the program keeps what it learned


def test_a_drive_that_never_moves_is_refused_and_the_run_stays_paused(studio):
    client, slot, _ = studio
    client.post("/api/runs", json={"program": "go.xml", "world": "open-room"})
    _until(client, ("paused",))
    client.post("/api/runs/current/teach/start")
    time.sleep(0.3)
    refused = client.post("/api/runs/current/teach/finish")
    assert refused.status_code == 400 and "never moves" in refused.json()["detail"]
    assert client.get("/api/runs/current").json()["status"] == "paused"
    assert client.post("/api/runs/current/teach/drive", json={"v": 1}).status_code == 409
    # again, cancelled this time: nothing is trained
    client.post("/api/runs/current/teach/start")
    assert client.post("/api/runs/current/teach/cancel").json()["teaching"] is None
    assert "trained" not in [e["event"] for e in slot.events]


def test_the_keys_twist_is_clipped_and_bad_commands_are_refused(studio):
    client, _, _ = studio
    client.post("/api/runs", json={"program": "go.xml", "world": "open-room"})
    _until(client, ("paused",))
    assert client.post("/api/runs/current/teach/drive", json={"v": 1}).status_code == 409
    client.post("/api/runs/current/teach/start")
    fast = client.post("/api/runs/current/teach/drive", json={"v": 3, "omega": -4}).json()
    assert fast == {"v": 0.5, "omega": -1.2}
    assert client.post("/api/runs/current/teach/drive", json={"v": "x"}).status_code == 422
    assert client.post("/api/runs/current/teach/drive", json={"v": 1e9}).status_code == 422
    client.post("/api/runs/current/teach/cancel")


def test_the_mobile_robot_camera_is_its_map_as_jpeg(studio):
    client, _, _ = studio
    assert client.get("/api/runs/current/camera").status_code == 404  # no run yet
    client.post("/api/runs", json={"program": "go.xml", "world": "open-room"})
    _until(client, ("paused",))
    picture = client.get("/api/runs/current/camera")
    assert picture.status_code == 200 and picture.headers["content-type"] == "image/jpeg"
    import cv2

    image = cv2.imdecode(np.frombuffer(picture.content, np.uint8), cv2.IMREAD_COLOR)
    assert max(image.shape[:2]) == 480  # the 12 x 10 m hall, longer side 480 px
    blue = (image[..., 0] > 150) & (image[..., 2] < 80)  # the robot's disc (BGR)
    assert blue.sum() > 20


def test_feedback_changes_a_behaviors_cost_in_the_database_file(studio):
    client, slot, lab = studio
    start = {"program": "pour.xml", "database": "kitchen.xml", "world": "two-corridors"}
    client.post("/api/runs", json=start)
    _until(client, ("paused",))
    before = BehaviorDatabase.read(lab / "kitchen.xml")
    cost = before.get("GO_TO_KITCHEN").signature.cost
    given = client.post(
        "/api/runs/current/feedback", json={"behavior": "GO_TO_KITCHEN", "penalty": 1}
    )
    assert given.status_code == 200 and given.json()["cost"] == pytest.approx(2 * cost)
    after = BehaviorDatabase.read(lab / "kitchen.xml")
    assert after.get("GO_TO_KITCHEN").signature.cost == pytest.approx(2 * cost)
    unknown = client.post("/api/runs/current/feedback", json={"behavior": "FLY", "reward": 1})
    assert unknown.status_code == 400
    neither = client.post("/api/runs/current/feedback", json={"behavior": "GO_TO_KITCHEN"})
    assert neither.status_code == 400 and "reward or a penalty" in neither.json()["detail"]
    assert "feedback" in [e["event"] for e in slot.events]


ARM = (
    '<?xml version="1.0" encoding="UTF-8"?>\n<PROGRAM name="arm" version="1">\n'
    '  <BODY start="arm">\n'
    '    <NODE id="arm" primitive="MOVE_ARM"/>\n'
    '    <NODE id="snap" primitive="CAPTURE_IMAGE"/>\n'
    '    <NEXT from="arm" to="snap"/>\n'
    "  </BODY>\n</PROGRAM>\n"
)
ROOM = (
    '<?xml version="1.0" encoding="UTF-8"?>\n<PROGRAM name="room" version="1">\n'
    '  <BODY start="look">\n'
    '    <NODE id="look" primitive="MOVE_CAMERA"/>\n'
    '    <NODE id="snap" primitive="CAPTURE_IMAGE"/>\n'
    '    <NODE id="see" primitive="OBJECT_RECOGNITION"><WIRE port="image" from="snap.image"/>'
    "</NODE>\n"
    '    <NODE id="same" primitive="IMAGE_SIMILARITY"><WIRE port="image" from="snap.image"/>'
    "</NODE>\n"
    '    <NEXT from="look" to="snap"/><NEXT from="snap" to="see"/><NEXT from="see" to="same"/>\n'
    "  </BODY>\n</PROGRAM>\n"
)


def _project(position, rotation, fovy, aspect, point):
    """Where a world point shows in the picture (u across, v down): the page's mouse."""
    local = rotation.T @ (np.asarray(point) - position)
    half = np.tan(np.radians(fovy) / 2)
    return (local[0] / -local[2] / (half * aspect) + 1) / 2, (1 - local[1] / -local[2] / half) / 2


def test_the_arm_is_dragged_to_a_point_of_the_camera_picture_and_the_run_goes_on(studio):
    client, slot, lab = studio
    (lab / "arm.xml").write_text(ARM)
    client.post("/api/runs", json={"program": "arm.xml", "task": "table"})
    paused = _until(client, ("paused",))
    assert paused["request"]["kind"] == "drag-arm" and paused["robot"] == "manipulator"
    robot = slot.run.robot
    start, pose, fovy = slot.call(
        lambda: (robot.observation().ee_pos.copy(), robot.camera_pose("head"), robot.camera_fovy())
    )
    goal = start + np.array([0.08, 0.05, 0.0])  # on the tool's level: height 0
    u, v = _project(*pose, fovy, 320 / 240, goal)
    client.post("/api/runs/current/teach/start")
    aimed = client.post("/api/runs/current/teach/target", json={"u": u, "v": v}).json()
    deadline = time.monotonic() + 20
    while time.monotonic() < deadline:
        teaching = client.get("/api/runs/current").json()["teaching"]
        tool = teaching["tool"]
        if (
            teaching["target"] is not None
            and tool
            and np.linalg.norm(np.array(tool) - goal) < 0.012
        ):
            break
        time.sleep(0.1)
    assert aimed["kind"] == "drag-arm"
    assert np.linalg.norm(np.array(teaching["target"]) - goal) < 1e-3  # the picture's point
    assert np.linalg.norm(np.array(teaching["tool"]) - goal) < 0.012  # the arm yielded to it
    taught = client.post("/api/runs/current/teach/finish").json()
    assert taught["demonstration"].endswith(".parquet")
    assert _until(client, ("succeeded", "failed"))["status"] == "succeeded"
    ended = robot.observation().ee_pos
    assert np.linalg.norm(ended - goal) < 0.02  # MOVE_ARM ended where the drag did
    picture = client.get("/api/runs/current/camera")  # rendered in the run's own thread
    assert picture.status_code == 200 and picture.content[:2] == b"\xff\xd8"
    far = client.post("/api/runs/current/teach/target", json={"u": 0.5, "v": 0.5})
    assert far.status_code == 409  # no live demonstration any more


def test_the_room_is_taught_by_keys_an_object_shown_and_a_view_captured(studio):
    from repertoire.programs.camera_actions import KEY_STEP_DEG
    from repertoire.world.manipulator.room import HEAD_HOME

    client, slot, lab = studio
    (lab / "room.xml").write_text(ROOM)
    client.post("/api/runs", json={"program": "room.xml", "task": "room"})
    assert _until(client, ("paused",))["request"]["kind"] == "point-camera"
    assert client.post("/api/runs/current/teach/capture", json={"what": "view"}).status_code == 409
    client.post("/api/runs/current/teach/start")
    for key in ("left", "left", "left", "down"):
        turned = client.post("/api/runs/current/teach/key", json={"key": key}).json()
        time.sleep(0.2)
    assert turned["presses"] == 4
    assert client.post("/api/runs/current/teach/key", json={"key": "jump"}).status_code == 422
    assert client.post("/api/runs/current/teach/finish").json()["demonstration"].endswith(".csv")

    shown = _until(client, ("paused", "failed"))
    assert shown["request"]["kind"] == "show-object", shown
    looked = next(e for e in slot.events if e["event"] == "node_finished" and e["node"] == "look")
    step = np.radians(KEY_STEP_DEG)
    assert looked["outputs"]["pan"] == pytest.approx(HEAD_HOME[0] + 3 * step, abs=0.011)
    assert looked["outputs"]["tilt"] == pytest.approx(HEAD_HOME[1] + step, abs=0.011)
    began = client.post("/api/runs/current/teach/start").json()
    assert began["objects"] == ["rice", "raisins"]
    early = client.post("/api/runs/current/teach/capture", json={"what": "object"})
    assert early.status_code == 409 and "background first" in early.json()["detail"]
    wrong = client.post(
        "/api/runs/current/teach/capture", json={"what": "background", "object": "tea"}
    )
    assert wrong.status_code == 400
    back = client.post(
        "/api/runs/current/teach/capture", json={"what": "background", "object": "rice"}
    ).json()
    assert back["captured"] == ["background"] and back["object"] == "rice"
    model = client.post("/api/runs/current/teach/capture", json={"what": "object"}).json()
    assert model["demonstration"].endswith(".model") and (lab / model["demonstration"]).is_file()

    viewed = _until(client, ("paused", "failed"))
    assert viewed["request"]["kind"] == "show-image"
    client.post("/api/runs/current/teach/start")
    png = client.post("/api/runs/current/teach/capture", json={"what": "view"}).json()
    assert (lab / png["demonstration"]).read_bytes()[:4] == b"\x89PNG"
    assert _until(client, ("succeeded", "failed"))["status"] == "succeeded"
    same = next(e for e in slot.events if e["event"] == "node_finished" and e["node"] == "same")
    assert same["outputs"]["similarity"] > 0.9  # the view it was shown, seen again
    trained = [e["node"] for e in slot.events if e["event"] == "trained"]
    assert trained == ["look", "see", "same"]


def test_a_mobile_robot_cannot_be_shown_an_arm_demonstration(studio):
    client, _, lab = studio
    (lab / "arm.xml").write_text(ARM)
    refused = client.post("/api/runs", json={"program": "arm.xml", "world": "open-room"})
    assert refused.status_code == 400 and "manipulator" in refused.json()["detail"]


def test_the_manipulators_base_is_driven_live_and_stop_ends_a_demonstration(studio):
    client, slot, lab = studio
    (lab / "go.xml").write_text(GO)
    client.post("/api/runs", json={"program": "go.xml", "task": "room"})
    assert _until(client, ("paused",))["request"]["kind"] == "drive"
    start = slot.call(lambda: slot.run.robot.observation().base.copy())
    client.post("/api/runs/current/teach/start")
    assert client.post("/api/runs/current/teach/drive", json={"v": 1}).json()["v"] == 0.3
    _drive(client, 0.3, 0.0, 1.5)
    taught = client.post("/api/runs/current/teach/finish").json()
    assert _until(client, ("succeeded", "failed"))["status"] == "succeeded"
    demo = rp.Demonstration.read(lab / taught["demonstration"])
    end = np.array([demo.column(c)[-1] for c in ("base.x", "base.y")])
    assert 0.25 < np.hypot(*(end - start[:2])) < 0.6  # about 1.5 s at 0.3 m/s
    # go.xml keeps its training now; an untrained copy pauses, and Stop in the middle of a
    # demonstration ends it and frees the slot
    (lab / "fresh.xml").write_text(GO)
    client.post("/api/runs", json={"program": "fresh.xml", "world": "open-room"})
    _until(client, ("paused",))
    client.post("/api/runs/current/teach/start")
    client.post("/api/runs/current/stop")
    assert client.get("/api/runs/current").json()["teaching"] is None
    assert client.post("/api/runs/current/teach/start").status_code == 200
    client.post("/api/runs/current/teach/cancel")


SERVO = (
    '<?xml version="1.0" encoding="UTF-8"?>\n<PROGRAM name="servo" version="1">\n'
    '  <BODY start="servo"><NODE id="servo" primitive="VISUAL_SERVO"/></BODY>\n</PROGRAM>\n'
)


def test_the_hand_cameras_view_is_captured_and_seen_again_where_it_was_shown(studio):
    client, slot, lab = studio
    (lab / "servo.xml").write_text(SERVO)
    client.post("/api/runs", json={"program": "servo.xml", "task": "room"})
    assert _until(client, ("paused",))["request"]["kind"] == "show-view"
    client.post("/api/runs/current/teach/start")
    wrong = client.post("/api/runs/current/teach/capture", json={"what": "background"})
    assert wrong.status_code == 400 and "captures the view" in wrong.json()["detail"]
    shown = client.post("/api/runs/current/teach/capture", json={"what": "view"})
    assert shown.status_code == 200, shown.text
    import cv2

    picture = cv2.imread(str(lab / shown.json()["demonstration"]))
    assert picture.shape == (480, 640, 3)  # the hand camera's size
    assert _until(client, ("succeeded", "failed"))["status"] == "succeeded"
    servo = next(e for e in slot.events if e["event"] == "node_finished")
    assert servo["outputs"]["offset"] < 0.005  # already where the view was shown
