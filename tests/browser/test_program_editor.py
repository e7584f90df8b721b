"""The Program page in a real browser: Fig. 2's sort behavior built by drag and drop, a wrong
wire refused with the engine's reason, saved, reloaded and loaded back; undo and redo; a plan."""

from __future__ import annotations

import shutil
from pathlib import Path

from playwright.sync_api import Locator, Page, expect

LIBRARY = Path(__file__).parents[2] / "src/repertoire/programs/library/manipulation.xml"
KITCHEN = Path(__file__).parents[2] / "examples/programs/kitchen.xml"

#: Fig. 2's sort behavior: block, where it is dropped on the canvas (x, y), its node id.
SORT_BLOCKS = [
    ("OPEN_GRIPPER", 70, 120, "open_gripper"),
    ("MOVE_ARM", 330, 120, "move_arm"),
    ("MOVE_CAMERA", 590, 120, "move_camera"),
    ("CAPTURE_IMAGE", 850, 120, "capture_image"),
    ("OBJECT_RECOGNITION", 70, 330, "object_recognition"),
    ("branch", 330, 330, "branch"),
    ("PICK_AND_PLACE", 590, 330, "pick_and_place"),
    ("PICK_AND_PLACE", 850, 330, "pick_and_place-2"),
]
SORT_ARROWS = [
    ("open_gripper", "success", "move_arm"),
    ("move_arm", "success", "move_camera"),
    ("move_camera", "success", "capture_image"),
    ("capture_image", "success", "object_recognition"),
    ("object_recognition", "success", "branch"),
    ("branch", "true", "pick_and_place"),
    ("branch", "false", "pick_and_place-2"),
]
SORT_WIRES = [
    ("capture_image", "image", "object_recognition", "image"),
    ("object_recognition", "found", "branch", "condition"),
]

#: The node ids of Fig. 2's sort behavior in the shipped library, for the dropped blocks.
FIG2_IDS = {
    "open_gripper": "open",
    "move_arm": "ready",
    "move_camera": "look",
    "capture_image": "capture",
    "object_recognition": "recognise",
    "branch": "if",
    "pick_and_place": "left",
    "pick_and_place-2": "right",
}


def shape(graph) -> tuple:
    """A body's nodes (id, what they run, their wires), arrows and start: what the editor draws."""
    nodes = sorted(
        (n.id, n.ref, tuple(sorted((i.port, i.source, i.value) for i in n.inputs.values())))
        for n in graph.nodes.values()
    )
    return nodes, sorted((e.source, e.target, e.when) for e in graph.edges), graph.start


def handle(page: Page, node: str, handle_id: str) -> Locator:
    return page.locator(f'[data-nodeid="{node}"][data-handleid="{handle_id}"]')


def centre(locator: Locator) -> tuple[float, float]:
    box = locator.bounding_box()
    assert box is not None
    return box["x"] + box["width"] / 2, box["y"] + box["height"] / 2


def drop_block(page: Page, name: str, x: int, y: int, node: str) -> None:
    page.get_by_test_id(f"palette-{name}").drag_to(
        page.get_by_test_id("canvas"), target_position={"x": x, "y": y}
    )
    expect(page.get_by_test_id(f"node-{node}")).to_be_visible()


def start_wire(page: Page, source: Locator, target: Locator) -> None:
    """Press on ``source`` and move onto ``target`` (the mouse stays down)."""
    page.mouse.move(*centre(source))
    page.mouse.down()
    x, y = centre(target)
    page.mouse.move(x - 20, y - 20, steps=5)
    page.mouse.move(x, y, steps=5)


def wire(page: Page, source: Locator, target: Locator) -> None:
    start_wire(page, source, target)
    page.mouse.up()


def edge_ids(page: Page) -> set[str]:
    return {str(e.get_attribute("data-testid")) for e in page.locator(".react-flow__edge").all()}


def node_ids(page: Page) -> set[str]:
    return {str(n.get_attribute("data-testid")) for n in page.locator(".pnode").all()}


def open_program_page(page: Page, url: str) -> None:
    page.goto(url + "/#/program")
    expect(page.get_by_test_id("palette-OPEN_GRIPPER")).to_be_visible()
    expect(page.get_by_test_id("palette-PICK_AND_PLACE")).to_be_visible()


def test_fig2_sort_is_built_by_drag_and_drop_refuses_a_wrong_wire_and_loads_back(
    page, studio, screenshot
):
    shutil.copy(LIBRARY, studio.workspace / "manipulation.xml")
    open_program_page(page, studio.url)

    for name, x, y, node in SORT_BLOCKS:
        drop_block(page, name, x, y, node)
    # a trainable primitive nobody taught yet carries a badge; one with nothing to teach none
    expect(page.get_by_test_id("untrained-move_arm")).to_be_visible()
    expect(page.get_by_test_id("untrained-open_gripper")).to_have_count(0)
    # each port's tooltip names its type and what the type means (the palette's legend)
    title = page.get_by_test_id("in-object_recognition-image").get_attribute("title") or ""
    assert "image (Image, required)" in title and "an RGB camera image" in title

    for source, when, target in SORT_ARROWS:
        wire(page, handle(page, source, f"ctl:{when}"), handle(page, target, "ctl:in"))
        expect(page.locator(f'[data-testid="rf__edge-c:{source}:{when}"]')).to_have_count(1)

    # dragging the camera's Image output: the Image input is green, the branch's Bool grey
    start_wire(
        page, handle(page, "capture_image", "out:image"), handle(page, "branch", "in:condition")
    )
    expect(page.get_by_test_id("in-object_recognition-image")).to_have_attribute(
        "data-fits", "true"
    )
    expect(page.get_by_test_id("in-branch-condition")).to_have_attribute("data-fits", "false")
    screenshot("dragging-a-wire")
    page.mouse.up()
    alert = page.get_by_role("alert")
    expect(alert).to_contain_text(
        "type mismatch: branch.condition is a Bool but capture_image.image is a Image"
    )
    expect(page.locator('[data-testid="rf__edge-w:branch.condition"]')).to_have_count(0)
    screenshot("wire-refused")

    for source, out, target, into in SORT_WIRES:
        wire(page, handle(page, source, f"out:{out}"), handle(page, target, f"in:{into}"))
        expect(page.locator(f'[data-testid="rf__edge-w:{target}.{into}"]')).to_have_count(1)
    expect(alert).to_have_text("")
    expect(page.get_by_test_id("problems")).to_contain_text("the program can run")

    # the blocks get Fig. 2's names; arrows and wires follow them
    for old, new in FIG2_IDS.items():
        page.get_by_test_id(f"node-{old}").locator(".pnode-ref").click()
        page.get_by_test_id("node-id").fill(new)
        page.get_by_test_id("node-id").press("Enter")
        expect(page.get_by_test_id(f"node-{new}")).to_be_visible()
    expect(page.locator('[data-testid="rf__edge-w:if.condition"]')).to_have_count(1)
    expect(page.locator('[data-testid="rf__edge-c:if:true"]')).to_have_count(1)
    expect(page.get_by_test_id("problems")).to_contain_text("the program can run")
    built_nodes, built_edges = node_ids(page), edge_ids(page)
    assert len(built_nodes) == 8 and len(built_edges) == 9

    page.get_by_test_id("save-name").fill("sort.xml")
    page.get_by_test_id("save").click()
    expect(page.get_by_test_id("program-status")).to_have_text("saved sort.xml: 8 nodes")
    screenshot("built")

    # the saved file is what `repertoire program check` accepts, with Fig. 2's structure
    from repertoire.program_api import check_program, load_database, load_program

    saved = load_program(studio.workspace / "sort.xml")
    assert check_program(saved, load_database(studio.workspace / "manipulation.xml")) == []
    sort = load_database(LIBRARY).get("SORT").body
    assert shape(saved.body) == shape(sort)
    assert saved.body.start == "open"

    page.reload()
    expect(page.get_by_test_id("palette-PICK_AND_PLACE")).to_be_visible()
    expect(page.locator(".pnode")).to_have_count(0)
    page.get_by_test_id("load-name").select_option("sort.xml")
    page.get_by_test_id("load").click()
    expect(page.get_by_test_id("program-status")).to_have_text(
        "loaded sort.xml: 8 nodes, 7 arrows, 2 wires"
    )
    expect(page.locator(".react-flow__edge")).to_have_count(9)
    assert node_ids(page) == built_nodes
    assert edge_ids(page) == built_edges
    screenshot("loaded")

    # a nested behavior opens as its subgraph, with a breadcrumb back
    page.get_by_test_id("node-left").dblclick()
    crumbs = page.get_by_role("navigation", name="breadcrumb")
    expect(crumbs).to_contain_text("left (PICK_AND_PLACE)")
    expect(page.get_by_test_id("node-servo")).to_be_visible()
    expect(page.get_by_test_id("untrained-servo")).to_be_visible()
    screenshot("nested")
    crumbs.get_by_role("button", name="sort").click()
    expect(page.get_by_test_id("node-if")).to_be_visible()
    assert edge_ids(page) == built_edges


def test_undo_and_redo_cover_adding_wiring_moving_and_removing(page, studio, screenshot):
    shutil.copy(LIBRARY, studio.workspace / "manipulation.xml")
    open_program_page(page, studio.url)
    undo, redo = page.get_by_test_id("undo"), page.get_by_test_id("redo")
    drop_block(page, "CAPTURE_IMAGE", 100, 150, "capture_image")
    drop_block(page, "OBJECT_RECOGNITION", 450, 150, "object_recognition")
    wire(
        page,
        handle(page, "capture_image", "ctl:success"),
        handle(page, "object_recognition", "ctl:in"),
    )
    arrow = page.locator('[data-testid="rf__edge-c:capture_image:success"]')
    expect(arrow).to_have_count(1)
    wire(
        page,
        handle(page, "capture_image", "out:image"),
        handle(page, "object_recognition", "in:image"),
    )
    data = page.locator('[data-testid="rf__edge-w:object_recognition.image"]')
    expect(data).to_have_count(1)

    undo.click()  # the wire goes
    expect(data).to_have_count(0)
    expect(arrow).to_have_count(1)
    page.keyboard.press("Control+z")  # then the arrow
    expect(arrow).to_have_count(0)
    undo.click()  # then the second block
    expect(page.get_by_test_id("node-object_recognition")).to_have_count(0)
    redo.click()
    expect(page.get_by_test_id("node-object_recognition")).to_be_visible()
    page.keyboard.press("Control+Shift+z")
    expect(arrow).to_have_count(1)
    redo.click()
    expect(data).to_have_count(1)
    expect(redo).to_be_disabled()

    # moving a block is undone to where it was
    block = page.get_by_test_id("node-capture_image")
    before = block.bounding_box()
    assert before is not None
    page.mouse.move(before["x"] + 40, before["y"] + 8)
    page.mouse.down()
    page.mouse.move(before["x"] + 40, before["y"] + 208, steps=8)
    page.mouse.up()
    moved = block.bounding_box()
    assert moved is not None and moved["y"] > before["y"] + 150
    page.keyboard.press("Control+z")
    page.wait_for_function(
        "y => Math.abs(document.querySelector('[data-testid=node-capture_image]')"
        ".getBoundingClientRect().y - y) < 2",
        arg=before["y"],
    )

    # removing a block (with its wires) is one step back
    block.click()
    page.keyboard.press("Delete")
    expect(page.get_by_test_id("node-capture_image")).to_have_count(0)
    expect(page.locator(".react-flow__edge")).to_have_count(0)
    undo.click()
    expect(page.get_by_test_id("node-capture_image")).to_be_visible()
    expect(page.locator(".react-flow__edge")).to_have_count(2)
    screenshot("after-undo")


def test_a_plan_for_a_picked_goal_is_shown_and_runs(page, studio, screenshot):
    shutil.copy(KITCHEN, studio.workspace / "kitchen.xml")
    open_program_page_with(page, studio.url, "kitchen.xml")
    page.get_by_test_id("plan-goal").fill("(poured)")
    page.get_by_test_id("plan-state").fill("(at office)")
    page.get_by_test_id("plan-button").click()
    steps = page.get_by_test_id("plan-steps").locator("li")
    expect(steps).to_have_text(["GO_TO_KITCHEN office", "FETCH_MILK_IN_KITCHEN", "POUR_MILK"])
    screenshot("plan")
    page.get_by_test_id("robot").select_option("world:two-corridors")
    page.get_by_test_id("plan-run").click()
    expect(page.locator("main")).to_have_attribute("data-page", "run")
    saved = (studio.workspace / "plan.xml").read_text()
    assert '<NODE id="1-GO_TO_KITCHEN" behavior="GO_TO_KITCHEN" args="office"/>' in saved
    assert "<STATE>(at office)</STATE>" in saved
    import httpx

    status = httpx.get(studio.url + "/api/runs/current").json()
    assert status["status"] in ("running", "paused", "succeeded")
    httpx.post(studio.url + "/api/runs/current/stop")


def open_program_page_with(page: Page, url: str, database: str) -> None:
    page.goto(url + "/#/program")
    expect(page.get_by_test_id("palette-OPEN_GRIPPER")).to_be_visible()
    page.get_by_test_id("database").select_option(database)
    expect(page.get_by_test_id("palette-GO_TO_KITCHEN")).to_be_visible()
