"""The Run page in a real browser: a run pauses for training, is driven there with the arrow keys
from the page, resumes and finishes; a planned behavior gets a penalty."""

import shutil
from pathlib import Path

from playwright.sync_api import expect

import repertoire as rp

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "programs"
GO = (
    '<?xml version="1.0" encoding="UTF-8"?>\n<PROGRAM name="go" version="1">\n'
    '  <BODY start="go">\n'
    '    <NODE id="go" primitive="MOVE_TO"/>\n'
    '    <NODE id="rest" primitive="WAIT"><VALUE port="seconds">1</VALUE></NODE>\n'
    '    <NEXT from="go" to="rest"/>\n'
    "  </BODY>\n</PROGRAM>\n"
)


def test_a_paused_run_is_driven_there_from_the_page_and_finishes(page, studio, screenshot):
    (studio.workspace / "go.xml").write_text(GO)
    page.goto(studio.url + "/#/run")
    page.get_by_label("program").select_option("go.xml")
    page.get_by_label("robot").select_option("world:open-room")
    page.get_by_role("button", name="Start", exact=True).click()

    status = page.get_by_label("run status")
    expect(status).to_have_text("paused", timeout=30_000)
    request = page.get_by_label("training request")
    expect(request).to_contain_text("drive the robot to the place it should go")
    expect(request).to_contain_text("MOVE_TO")
    go = page.locator('.run-node-label[data-node="go"]')
    expect(go).to_have_attribute("data-status", "NEEDS_DEMONSTRATION")
    expect(go).to_contain_text("waiting for training")
    expect(page.get_by_alt_text("the robot's camera")).to_be_visible()
    screenshot("paused")

    page.get_by_role("button", name="Start demonstration").click()
    expect(page.get_by_label("live demonstration")).to_be_visible()
    page.keyboard.down("ArrowUp")
    page.wait_for_timeout(2500)  # the person holds the key: 2.5 s at 0.4 m/s, in real time
    expect(page.locator(".key.held")).to_have_count(1)
    page.keyboard.up("ArrowUp")
    screenshot("driving")
    page.get_by_role("button", name="Finish").click()

    expect(status).to_have_text("succeeded", timeout=30_000)
    expect(go).to_have_attribute("data-status", "SUCCESS")
    expect(page.locator('.run-node-label[data-node="rest"]')).to_have_attribute(
        "data-status", "SUCCESS"
    )
    expect(page.get_by_label("path taken")).to_contain_text("go → rest")
    log = page.get_by_label("event log")
    expect(log).to_contain_text("run_resumed")
    expect(log).to_contain_text("demonstration_recorded")
    screenshot("succeeded")
    (demo,) = (studio.workspace / "training").glob("live-go-*.parquet")
    poses = rp.Demonstration.read(demo).poses()
    driven = float(((poses[-1, :2] - poses[0, :2]) ** 2).sum() ** 0.5)
    assert 0.6 < driven < 1.4  # held about 2.5 s at 0.4 m/s


def test_a_planned_behavior_is_shown_waiting_and_can_be_penalised(page, studio, screenshot):
    for name in ("pour.xml", "kitchen.xml"):
        shutil.copy(EXAMPLES / name, studio.workspace / name)
    page.goto(studio.url + "/#/run")
    page.get_by_label("program").select_option("pour.xml")
    page.get_by_label("database").select_option("kitchen.xml")
    page.get_by_label("robot").select_option("world:two-corridors")
    page.get_by_role("button", name="Start", exact=True).click()
    expect(page.get_by_label("run status")).to_have_text("paused", timeout=60_000)
    waiting = page.locator('.run-node-label[data-status="NEEDS_DEMONSTRATION"]')
    expect(waiting).to_have_attribute("data-node", "pour@plan/1-GO_TO_KITCHEN/drive")
    expect(page.get_by_label("path taken")).to_contain_text("pour → pour@plan/1-GO_TO_KITCHEN")
    feedback = page.get_by_label("feedback")
    feedback.get_by_label("behavior").select_option("GO_TO_KITCHEN")
    feedback.get_by_role("button", name="Penalty").click()
    expect(feedback).to_contain_text("Penalised GO_TO_KITCHEN: its cost is now")
    screenshot("feedback")
    page.get_by_role("button", name="Stop").click()


ARM = (
    '<?xml version="1.0" encoding="UTF-8"?>\n<PROGRAM name="arm" version="1">\n'
    '  <BODY start="arm"><NODE id="arm" primitive="MOVE_ARM"/></BODY>\n</PROGRAM>\n'
)


def test_the_arm_is_dragged_with_the_mouse_on_the_camera_picture(page, studio, screenshot):
    import time

    import numpy as np

    (studio.workspace / "arm.xml").write_text(ARM)
    slot = studio.app.state.runs
    page.goto(studio.url + "/#/run")
    page.get_by_label("program").select_option("arm.xml")
    page.get_by_label("robot").select_option("task:table")
    page.get_by_role("button", name="Start", exact=True).click()
    expect(page.get_by_label("run status")).to_have_text("paused", timeout=30_000)
    expect(page.get_by_label("training request")).to_contain_text("drag the gripper")
    robot = slot.run.robot
    start, (position, rotation), fovy = slot.call(
        lambda: (robot.observation().ee_pos.copy(), robot.camera_pose("head"), robot.camera_fovy())
    )
    goal = start + np.array([0.06, -0.06, 0.0])
    local = rotation.T @ (goal - position)
    half = np.tan(np.radians(fovy) / 2)
    u = (local[0] / -local[2] / (half * 4 / 3) + 1) / 2
    v = (1 - local[1] / -local[2] / half) / 2

    page.get_by_role("button", name="Start demonstration").click()
    picture = page.get_by_alt_text("the robot's camera")
    expect(page.get_by_role("heading", name="drag the gripper's target")).to_be_visible()
    box = picture.bounding_box()
    x, y = box["x"] + u * box["width"], box["y"] + v * box["height"]
    page.mouse.move(x - 20, y - 20)
    page.mouse.down()
    page.mouse.move(x, y, steps=5)
    page.mouse.up()
    deadline = time.monotonic() + 20  # the arm yields to the hand: wait until it is there
    while time.monotonic() < deadline:
        tool = slot.teaching.tool if slot.teaching is not None else None
        if tool is not None and np.linalg.norm(np.array(tool) - goal) < 0.015:
            break
        time.sleep(0.1)
    assert tool is not None and np.linalg.norm(np.array(tool) - goal) < 0.015
    screenshot("dragged")
    page.get_by_role("button", name="Finish").click()
    expect(page.get_by_label("run status")).to_have_text("succeeded", timeout=30_000)
    expect(page.locator('.run-node-label[data-node="arm"]')).to_have_attribute(
        "data-status", "SUCCESS"
    )
    screenshot("succeeded")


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


def test_the_camera_is_pointed_an_object_shown_and_a_view_captured(page, studio, screenshot):
    (studio.workspace / "room.xml").write_text(ROOM)
    page.goto(studio.url + "/#/run")
    page.get_by_label("program").select_option("room.xml")
    page.get_by_label("robot").select_option("task:room")
    page.get_by_role("button", name="Start", exact=True).click()
    status, request = page.get_by_label("run status"), page.get_by_label("training request")
    expect(status).to_have_text("paused", timeout=30_000)
    expect(request).to_contain_text("point the camera")
    page.get_by_role("button", name="Start demonstration").click()
    expect(page.get_by_label("live demonstration")).to_contain_text("one step a press")
    for _ in range(3):
        page.keyboard.press("ArrowLeft")
    page.get_by_role("button", name="Finish").click()

    expect(request).to_contain_text("show the object", timeout=30_000)
    page.get_by_role("button", name="Start demonstration").click()
    page.get_by_label("object").select_option("rice")
    page.get_by_role("button", name="Lift it away and capture the background").click()
    page.get_by_role("button", name="Put it back and capture the object").click()

    expect(request).to_contain_text("show the scene", timeout=30_000)
    page.get_by_role("button", name="Start demonstration").click()
    page.get_by_role("button", name="Capture the view").click()
    expect(status).to_have_text("succeeded", timeout=30_000)
    expect(page.get_by_label("path taken")).to_contain_text("look → snap → see → same")
    log = page.get_by_label("event log")
    expect(log).to_contain_text("training/live-look-1.csv")
    expect(log).to_contain_text("training/live-see-1.model")
    expect(log).to_contain_text("training/live-same-1.png")
    screenshot("taught")
    (keys,) = (studio.workspace / "training").glob("live-look-*.csv")
    assert keys.read_text().count("left") == 3  # one line per press
