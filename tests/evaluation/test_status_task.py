"""The status check experiment: taught once in four pauses, then it tells open from closed.

One teaching and six test runs of the door (seed 0, about 10 s), four of the button; what a
user reads off ``results.json`` and ``report.html`` is checked against the trials.
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import pytest

from repertoire.errors import ParameterError, RepertoireError
from repertoire.evaluation.status_task import (
    START_RADIUS,
    START_YAW,
    StatusResult,
    run_status_check,
)


@pytest.fixture(scope="module")
def door(tmp_path_factory: pytest.TempPathFactory) -> StatusResult:
    return run_status_check(tmp_path_factory.mktemp("door"), runs=6, seed=0, fixture="door")


@pytest.fixture(scope="module")
def button(tmp_path_factory: pytest.TempPathFactory) -> StatusResult:
    return run_status_check(tmp_path_factory.mktemp("button"), runs=4, seed=0, fixture="button")


def test_it_is_taught_once_at_the_four_untrained_primitives(door: StatusResult) -> None:
    assert door.summary["taught_pauses"] == 4
    assert [t["node"] for t in door.teaching] == [
        "check/go",
        "check/look",
        "check/first",
        "check/second",
    ]
    kinds = [t["kind"] for t in door.teaching]
    assert kinds == ["drive", "point-camera", "show-image", "show-image"]


def test_six_untaught_runs_tell_an_open_door_from_a_closed_one(door: StatusResult) -> None:
    trials = door.trials
    assert len(trials) == 6 and door.summary["runs"] == 6
    assert {t.truth for t in trials} == {"open", "closed"}
    assert all(t.status == "succeeded" and not t.failure for t in trials)
    assert all(t.decided in ("open", "closed") for t in trials)
    for t in trials:
        assert t.door_angle is not None and t.margin is not None
        assert t.correct == (t.decided == t.truth)
        assert (t.door_angle > 0) == (t.truth == "open")
        if t.truth == "open":
            assert 0.6 <= t.door_angle <= 1.4
        assert 0.8 <= t.lighting <= 1.2
        assert (t.margin > 0) == (t.decided == "open")
    # measured on seed 0: 5 of 6 (an open door at 0.71 rad under 1.19 lighting looks closed)
    assert door.summary["correct"] >= 5
    assert door.summary["correct"] == sum(t.correct for t in trials)
    by_state = door.summary["open"]["correct"] + door.summary["closed"]["correct"]
    assert by_state == door.summary["correct"]


def test_the_lamp_lit_or_off_is_told_every_time(button: StatusResult) -> None:
    assert button.summary["fixture"] == "button"
    assert button.summary["taught_pauses"] == 4
    assert {t.state for t in button.trials} == {"lit", "off"}
    assert all(t.door_angle is None for t in button.trials)
    assert button.summary["correct"] == 4


def test_move_to_brings_the_base_from_varied_starts_to_the_taught_place(
    door: StatusResult,
) -> None:
    starts = {(t.start_x, t.start_y, t.start_yaw) for t in door.trials}
    assert len(starts) == 6  # every run starts elsewhere
    for t in door.trials:
        assert math.hypot(t.start_x, t.start_y) <= START_RADIUS + 1e-9
        assert abs(t.start_yaw) <= START_YAW + 1e-9
        assert t.start_x < 0.05  # not pushed into the work table ahead of the start
        assert t.stop_offset_m is not None and t.stop_offset_m < 0.1
        assert t.stop_heading_deg is not None and abs(t.stop_heading_deg) < 3.0
    assert door.summary["stop_offset_m"]["max"] < 0.1


def test_results_and_report_are_written(door: StatusResult) -> None:
    out = door.report.parent
    results = json.loads((out / "results.json").read_text())
    assert results["summary"] == door.summary
    assert [r["decided"] for r in results["trials"]] == [t.decided for t in door.trials]
    page = door.report.read_text()
    assert door.report.name == "report.html"
    figures = re.findall(r'<img src="([^"]+)"', page)
    names = {Path(f).name for f in figures}
    assert {"taught-first.png", "taught-second.png", "roadmap.png"} <= names
    assert {"test-open.png", "test-closed.png"} <= names
    assert all((out / f).is_file() for f in figures)


@pytest.mark.parametrize(
    ("kwargs", "word"),
    [({"fixture": "window"}, "fixture"), ({"runs": 0}, "runs"), ({"runs": 2.5}, "runs")],
)
def test_a_bad_parameter_is_one_line_before_any_file(
    tmp_path: Path, kwargs: dict[str, object], word: str
) -> None:
    out = tmp_path / "out"
    with pytest.raises(ParameterError) as caught:
        run_status_check(out, **kwargs)  # type: ignore[arg-type]
    message = str(caught.value)
    assert word in message and "\n" not in message
    assert isinstance(caught.value, RepertoireError)
    assert not out.exists()
