"""The studio's shell in a real browser: every page is one tab away and survives a reload."""

from playwright.sync_api import expect

PAGES = {
    "teach-mobile": "Teach (mobile robot)",
    "teach-manipulator": "Teach (manipulator)",
    "program": "Program",
    "run": "Run",
}


def test_every_page_opens_from_its_tab_and_a_reload_keeps_it(page, studio, screenshot):
    page.goto(studio.url + "/")
    nav = page.get_by_role("navigation", name="pages")
    for anchor, title in PAGES.items():
        nav.get_by_role("link", name=title, exact=True).click()
        expect(page.locator("main")).to_have_attribute("data-page", anchor)
        expect(nav.get_by_role("link", name=title, exact=True)).to_have_attribute(
            "aria-current", "page"
        )
    page.reload()
    expect(page.locator("main")).to_have_attribute("data-page", "run")
    screenshot("run")
