"""Accuracy of LEARN_OBJECT and OBJECT_RECOGNITION in the simulated room, on fixed seeds.

The issue's goals: the segmentation's IoU against MuJoCo's segmentation render at least 0.9
median over 20 placements; recognition at least 95 % correct on held-out views (other poses,
lighting, partial occlusion) with no false accept of the other object. The seeds are the ones
these tests were written with (room 0, draws 0); held-out seeds are measured apart (the
figures are in the README). Skipped without an OpenGL backend for MuJoCo.
"""

import math

import numpy as np
import pytest

from repertoire.errors import ParameterError, RenderingError
from repertoire.evaluation.vision_accuracy import (
    IOU_GOAL,
    RECOGNITION_GOAL,
    VIEW_KINDS,
    recognition_accuracy,
    recognition_summary,
    segmentation_iou,
    segmentation_summary,
    summary,
)
from repertoire.world.manipulator import MobileManipulator

ROBOT_SEED, SEED = 0, 0


@pytest.fixture(scope="module")
def robot() -> MobileManipulator:
    """The room robot of the test seed; skips the module when no OpenGL backend works here."""
    robot = MobileManipulator("room", seed=ROBOT_SEED)
    try:
        robot.render("head", 64, 48)
    except RenderingError as exc:
        pytest.skip(f"no OpenGL backend for MuJoCo: {exc}")
    return robot


@pytest.fixture(scope="module")
def iou_rows(robot) -> list[dict]:
    return segmentation_iou(ROBOT_SEED, placements=20, seed=SEED, robot=robot)


@pytest.fixture(scope="module")
def recognition_rows(robot) -> list[dict]:
    return recognition_accuracy(ROBOT_SEED, SEED, per_kind=2, robot=robot)


def test_segmentation_iou_median_reaches_the_goal_over_20_placements(iou_rows):
    figures = segmentation_summary(iou_rows)
    assert figures["placements"] == 20
    assert figures["median_iou"] >= IOU_GOAL, figures
    assert figures["passed"] and summary(iou_rows) == figures


def test_segmentation_rows_follow_the_placement_protocol(iou_rows):
    assert {r["object"] for r in iou_rows} == {"rice", "raisins"}
    assert all(r["offset_mm"] <= 50.0 and abs(r["yaw_deg"]) <= 30.0 for r in iou_rows)
    assert all(0.8 <= r["lighting"] <= 1.2 for r in iou_rows)
    assert all(r["pixels_true"] > 1000 and 0.0 <= r["iou"] <= 1.0 for r in iou_rows)
    assert len({(r["dx_mm"], r["dy_mm"]) for r in iou_rows}) == 20  # every placement differs


def test_recognition_finds_95_percent_of_own_views_and_never_the_other_object(
    recognition_rows,
):
    figures = recognition_summary(recognition_rows)
    assert figures["own_views"] >= 20 and figures["other_checks"] >= 20
    assert figures["correct_share"] >= RECOGNITION_GOAL, figures["wrong"]
    assert figures["false_accepts"] == 0, figures["wrong"]
    assert figures["passed"] and summary(recognition_rows)["found"] == figures["found"]


def test_recognition_views_cover_every_kind_with_their_variation(recognition_rows):
    own = [r for r in recognition_rows if r["expected"]]
    assert {r["kind"] for r in own} == set(VIEW_KINDS)
    assert {r["object"] for r in own} == {"rice", "raisins"}
    turned = sorted({abs(r["yaw_deg"]) for r in own if r["kind"] == "turned"})
    assert turned == [90.0, 180.0]
    occluded = [r["occluded"] for r in own if r["kind"] == "occlusion"]
    assert occluded and all(0.15 <= v <= 0.45 for v in occluded), occluded
    assert all(r["occluded"] == 0.0 for r in own if r["kind"] != "occlusion")
    lit = [r["lighting"] for r in own if r["kind"] == "lighting"]
    assert all(0.7 <= v <= 1.3 for v in lit) and any(v != 1.0 for v in lit)
    # every view is checked against the other object's model too
    assert len(recognition_rows) == 2 * len(own)


def test_summaries_refuse_no_rows():
    with pytest.raises(ParameterError, match="segmentation_iou"):
        segmentation_summary([])
    with pytest.raises(ParameterError, match="recognition_accuracy"):
        recognition_summary([])


def test_recognition_summary_counts_false_accepts_and_kinds():
    def row(kind: str, expected: bool, found: bool) -> dict:
        return {
            "kind": kind,
            "expected": expected,
            "found": found,
            "correct": found == expected,
            "inliers": 30 if found else 3,
        }

    rows = [row("yaw", True, True), row("yaw", True, False), row("yaw", False, True)]
    figures = recognition_summary(rows)
    assert figures["correct_share"] == 0.5 and figures["false_accepts"] == 1
    assert figures["by_kind"] == {"yaw": 0.5} and not figures["passed"]
    assert len(figures["wrong"]) == 2 and math.isclose(
        figures["all_correct_share"], 1 / 3, rel_tol=1e-3
    )
    assert np.isclose(segmentation_summary([{"iou": 0.5}, {"iou": 1.0}])["median_iou"], 0.75)
