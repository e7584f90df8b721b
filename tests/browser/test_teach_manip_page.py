"""Teach (manipulator) in a real browser: watch both cameras, drive by keys with two behaviors
labelled, save the take, learn a recogniser and recognise a demonstration."""

import re
import time

import numpy as np
from playwright.sync_api import expect

import repertoire.world.manipulator  # noqa: F401  (before anything loads MuJoCo)
from repertoire.api import record_manip
from repertoire.demonstration.dataset import Demonstration

BOTH_CAMERAS = """() => {
  const images = [...document.querySelectorAll('.tm-cameras img')];
  return images.length === 2 && images.every((i) => i.complete && i.naturalWidth === 320);
}"""


def _rows_at_least(n: int) -> re.Pattern[str]:
    """'recording: N rows' with N >= n (n a multiple of 10 below 100)."""
    return re.compile(rf"recording: ([{n // 10}-9]\d|\d{{3,}}) rows")


def test_teach_by_keys_then_learn_and_recognise(page, studio, screenshot):
    demos = studio.workspace / "demos"
    for seed in (1, 2):  # a scripted person's door demonstrations, for learning (about 1 s each)
        record_manip("door", seed=seed).demonstration.write(demos / f"door-{seed}.parquet")

    page.goto(studio.url + "/#/teach-manipulator")
    page.wait_for_function(BOTH_CAMERAS)  # head and hand frames, 320 x 240
    expect(page.get_by_label("keyboard twist mapping")).to_contain_text("w / s")
    expect(page.get_by_label("wrist force")).to_contain_text("fx")
    screenshot("live")

    status = page.get_by_label("recording status")
    page.get_by_label("behavior", exact=True).select_option("force-following")
    expect(page.get_by_label("current label")).to_have_text("force-following")
    page.get_by_role("button", name="Record", exact=True).click()
    expect(status).to_contain_text("recording:")
    page.keyboard.down("w")  # forward
    expect(status).to_have_text(_rows_at_least(40), timeout=20_000)
    page.keyboard.up("w")
    page.get_by_label("behavior", exact=True).select_option("pulling")
    expect(page.get_by_label("current label")).to_have_text("pulling")
    page.locator("h1").click()  # focus off the dropdown, so the keys drive
    page.keyboard.down("r")  # up
    expect(status).to_have_text(_rows_at_least(90), timeout=20_000)
    page.keyboard.up("r")
    page.get_by_role("button", name="Stop", exact=True).click()
    page.get_by_label("demonstration name").fill("by-keys")
    page.get_by_role("button", name="Save", exact=True).click()
    expect(page.get_by_text("saved demos/by-keys.parquet")).to_be_visible()
    table = page.get_by_role("table", name="demonstrations")
    expect(table.get_by_role("row").filter(has_text="demos/by-keys.parquet")).to_contain_text(
        "force-following → pulling"
    )
    screenshot("recorded")
    taught = Demonstration.read(demos / "by-keys.parquet")
    assert taught.meta["labels"] == ["force-following", "pulling"]
    labels = taught.column("label")
    assert np.isclose(taught.column("cmd.vx")[labels == "force-following"], 0.1).sum() >= 20
    assert np.isclose(taught.column("cmd.vz")[labels == "pulling"], 0.1).sum() >= 20

    page.get_by_label("learn from demos/door-1.parquet").check()
    page.get_by_label("learn from demos/door-2.parquet").check()
    page.get_by_label("model name").fill("door")
    page.get_by_role("button", name="Learn from 2 demonstrations").click()
    learning = page.get_by_label("learning status")
    expect(learning).to_have_text("learned models/door.model", timeout=60_000)  # a few seconds
    expect(page.get_by_label("learned model")).to_contain_text(
        "stand-still, force-following, turning, pulling"
    )

    page.get_by_label("model", exact=True).select_option("models/door.model")
    page.get_by_label("demonstration to recognise").select_option("demos/door-2.parquet")
    page.get_by_role("button", name="Recognise").click()
    nodes = page.get_by_label("behavior diagram").locator(".tm-node-name")
    expect(nodes).to_have_text(
        ["stand-still", "force-following", "turning", "pulling", "stand-still"], timeout=30_000
    )
    plot = page.get_by_alt_text("recognition plot")
    expect(plot).to_be_visible()
    page.wait_for_function(
        "() => { const i = document.querySelector('img.tm-figure');"
        " return i && i.complete && i.naturalWidth > 400; }"
    )
    screenshot("recognised")


FAKE_PAD = """
window.__pad = {
  id: "test pad", index: 0, connected: true, mapping: "standard", axes: [0, 0, 0, 0],
  buttons: Array.from({ length: 17 }, () => ({ pressed: false, touched: false, value: 0 })),
};
navigator.getGamepads = () => [window.__pad];
"""


def test_a_gamepad_drives_and_leaving_mid_take_keeps_it(page, studio, screenshot):
    page.add_init_script(FAKE_PAD)
    page.goto(studio.url + "/#/teach-manipulator")
    expect(page.get_by_text("Gamepad: test pad")).to_be_visible()
    command = page.get_by_label("operator command")
    page.evaluate("window.__pad.axes[1] = -1")  # left stick pushed up: +vx
    expect(command).to_contain_text("vx 0.10")
    page.evaluate("window.__pad.axes[1] = 0; window.__pad.axes[2] = 1")  # right stick right: -wz
    expect(command).to_contain_text("wz -0.40")
    expect(command).to_contain_text("vx 0.00")
    page.evaluate("window.__pad.buttons[0] = { pressed: true, touched: true, value: 1 }")
    expect(page.get_by_text("gripper closed")).to_be_visible()
    screenshot("gamepad")

    page.get_by_role("button", name="Record", exact=True).click()
    expect(page.get_by_label("recording status")).to_have_text(_rows_at_least(20), timeout=20_000)
    page.goto("about:blank")  # the browser goes away mid-take
    demos = studio.workspace / "demos"
    deadline = time.monotonic() + 20
    while not list(demos.glob("unsaved-door-*.parquet")) and time.monotonic() < deadline:
        time.sleep(0.1)
    (kept,) = demos.glob("unsaved-door-*.parquet")
    take = Demonstration.read(kept)
    assert len(take) >= 20
    # the tool turned under the stick until the end, then the robot got a zero command
    assert np.isclose(take.column("cmd.wz")[:-1], -0.4).sum() >= 15
    assert take.column("cmd.wz")[-1] == 0.0
