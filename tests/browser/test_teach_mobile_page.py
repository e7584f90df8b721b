"""The Teach (mobile robot) page in a real browser: drive by held arrow keys, record, name,
learn fusion, see the weights per context, run the policy in another world."""

import re

from playwright.sync_api import expect

ROWS_AT_LEAST = """(n) => {
  const status = document.querySelector('[aria-label="robot status"]');
  const found = status && status.textContent.match(/Recording: (\\d+) rows/);
  return found !== null && Number(found[1]) >= n;
}"""


def _drive(page, key: str, rows: int) -> None:
    """Hold ``key`` until the recording shows at least ``rows`` rows, then let go."""
    page.keyboard.down(key)
    page.wait_for_function(ROWS_AT_LEAST, arg=rows)
    page.keyboard.up(key)


def test_keys_record_a_demonstration_that_learns_weights_and_drives(page, studio, screenshot):
    page.goto(studio.url + "/#/teach-mobile")
    page.get_by_label("World", exact=True).select_option("open-room")
    status = page.get_by_role("status", name="robot status")
    expect(status).to_have_text("Driving (not recording)")
    expect(page.get_by_text("live", exact=True)).to_be_visible()

    page.get_by_role("button", name="Record", exact=True).click()
    expect(status).to_contain_text("Recording")
    _drive(page, "ArrowUp", 20)  # ahead, a turn to the left, ahead, a turn to the right
    page.keyboard.down("ArrowUp")
    _drive(page, "ArrowLeft", 28)
    page.wait_for_function(ROWS_AT_LEAST, arg=40)
    _drive(page, "ArrowRight", 48)
    page.wait_for_function(ROWS_AT_LEAST, arg=60)
    page.keyboard.up("ArrowUp")
    screenshot("recording")
    page.get_by_role("button", name="Stop", exact=True).click()
    expect(status).to_have_text("Driving (not recording)")

    page.get_by_label("Demonstration name").fill("first-drive")
    page.get_by_role("button", name="Save").click()
    demos = page.get_by_role("region", name="demonstrations")
    expect(demos.get_by_label("demos/first-drive.parquet")).to_be_checked()
    saved = studio.workspace / "demos" / "first-drive.parquet"
    assert saved.is_file()
    expect(demos.get_by_role("link", name="Parquet")).to_have_attribute(
        "href", "/api/files/demos/first-drive.parquet"
    )

    page.get_by_label("Particles").fill("100")
    page.get_by_role("button", name="Learn fusion").click()
    table = page.get_by_role("table", name="Learned weights per context")
    expect(table).to_be_visible(timeout=90_000)
    for name in ("avoid", "wander", "wall-attract"):
        expect(table.get_by_role("columnheader", name=name, exact=True)).to_be_visible()
    expect(table.get_by_role("row").nth(1)).to_contain_text(re.compile(r"C1.*\d+\.\d\d"))
    expect(page.get_by_role("progressbar", name="Learning progress")).to_have_attribute(
        "value", "1"
    )
    expect(page.get_by_role("group", name="Particle posterior")).to_be_visible()
    expect(page.get_by_role("link", name="policies/first-drive.json")).to_be_visible()
    assert (studio.workspace / "policies" / "first-drive.json").is_file()
    screenshot("learned")

    page.get_by_label("Run in world").select_option("t-junction")
    page.get_by_label("Steps").fill("40")
    page.get_by_role("button", name="Run policy").click()
    expect(page.get_by_label("World", exact=True)).to_have_value("t-junction")
    expect(page.get_by_label("last run")).to_contain_text(
        "policies/first-drive.json in t-junction: 40 steps", timeout=30_000
    )
    expect(status).to_have_text("Driving (not recording)")
    screenshot("ran")


FAKE_GAMEPAD = """
window.__pad = { connected: true, axes: [0, 0, 0, 0], buttons: [], id: "test pad", index: 0 };
navigator.getGamepads = () => [window.__pad];
"""


def test_a_gamepad_stick_drives_and_letting_go_stops(page, studio):
    page.add_init_script(FAKE_GAMEPAD)
    page.goto(studio.url + "/#/teach-mobile")
    speed = page.get_by_text(re.compile(r"v = -?\d\.\d\d m/s"))
    expect(speed).to_contain_text("v = 0.00 m/s")
    page.evaluate("window.__pad.axes = [0, -1, 0, 0]")  # stick pushed ahead
    expect(speed).to_contain_text("v = 0.60 m/s")
    page.evaluate("window.__pad.axes = [0, 0, 0, 0]")  # let go
    expect(speed).to_contain_text("v = 0.00 m/s")
