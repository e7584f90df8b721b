"""docs/behavior-programs.md is rendered from the port types and the built-in primitives."""

from pathlib import Path

from repertoire.programs.doc import DOC_PATH, REGENERATE, markdown

ROOT = Path(__file__).resolve().parents[2]


def test_the_committed_page_matches_the_declarations():
    committed = (ROOT / DOC_PATH).read_text(encoding="utf-8")
    assert committed == markdown(), f"docs are stale; run: {REGENERATE}"


def test_the_page_lists_every_type_and_builtin_primitive():
    page = markdown()
    for name in ("`HandImage` | Image", "`MOVE_TO`", "`MOVE_ARM`", "`CLOSE_GRIPPER`", "drag-arm"):
        assert name in page
