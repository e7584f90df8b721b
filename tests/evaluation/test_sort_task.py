"""The programs paper's sorting task: taught once by the scripted person, then sorting alone.

The acceptance figures of the issue, on the tuning seed 0 with the default photographs (rice =
scikit-image's coffee, raisins = chelsea): 10 of 10 runs sorted with the object placed precisely,
at least 9 of 10 with it placed roughly (within 5 cm and 20 degrees, which needs VISUAL_SERVO),
and every recognition right.
"""

import json

import pytest

import repertoire.world.manipulator  # noqa: F401  (sets MUJOCO_GL=egl/osmesa before MuJoCo loads)


@pytest.fixture(scope="module")
def sorted_runs(tmp_path_factory):
    from repertoire.errors import RenderingError
    from repertoire.evaluation.sort_task import run_sort

    out = tmp_path_factory.mktemp("sort")
    try:
        return run_sort(out, runs=10, seed=0), out
    except RenderingError as exc:
        pytest.skip(f"no OpenGL backend for MuJoCo: {exc}")


def test_taught_once_it_sorts_precise_and_rough_placements(sorted_runs):
    result, _ = sorted_runs
    summary = result.summary
    assert summary["taught_pauses"] == 11  # camera, arm ready, object; 4 per pick-and-place
    assert summary["precise"]["sorted"] == 10
    assert summary["rough"]["sorted"] >= 9
    for kind in ("precise", "rough"):
        assert summary[kind]["recognised"] == summary[kind]["trials"] == 20
        assert summary[kind]["paused"] == 0  # no test run asked for more teaching
    rough = [t for t in result.trials if t.placement == "rough"]
    assert max(t.offset_mm for t in rough) > 30 and max(abs(t.yaw_deg) for t in rough) > 10


def test_each_teaching_request_was_answered_once_in_the_papers_order(sorted_runs):
    result, _ = sorted_runs
    nodes = [step["node"] for step in result.teaching]
    assert nodes[:3] == ["sort/ready", "sort/look", "sort/recognise"]
    assert nodes[3:7] == [f"sort/left/{n}" for n in ("approach", "servo", "descend", "carry")]
    assert nodes[7:] == [f"sort/right/{n}" for n in ("approach", "servo", "descend", "carry")]
    kinds = {step["node"].rsplit("/", 1)[-1]: step["kind"] for step in result.teaching}
    assert kinds == {
        "ready": "drag-arm",
        "look": "point-camera",
        "recognise": "show-object",
        "approach": "drag-arm",
        "servo": "show-view",
        "descend": "drag-arm",
        "carry": "drag-arm",
    }


def test_the_report_shows_the_segmentation_its_curve_and_every_run(sorted_runs):
    result, out = sorted_runs
    results = json.loads((out / "results.json").read_text())
    assert results["summary"] == result.summary
    assert len(results["trials"]) == 40
    (learned,) = results["segmentation"]
    assert learned["object"] == "rice" and learned["iou"] > 0.9
    page = (out / "report.html").read_text()
    for figure in ("learn-rice-curve.png", "learn-rice-mask.png", "rough-match.png"):
        assert figure in page and (out / "figures" / figure).stat().st_size > 1000
    assert "rough-sort-left-release.png" in page  # the steps of one run


def test_the_program_and_its_training_are_left_in_the_workspace(sorted_runs):
    from repertoire.programs.database import Program

    _, out = sorted_runs
    program = Program.read(out / "workspace" / "sort.xml")
    assert len(program.training) == 11
    for record in program.training.values():
        assert (out / "workspace" / record.source).is_file()


def test_the_planner_chains_behaviors_for_the_request_and_the_chain_runs(sorted_runs):
    result, out = sorted_runs
    planned = result.summary["planned"]
    assert planned["goal"] == "(in_bin rice right_bin)" and planned["valid"]
    assert planned["plan"] == ["GO_TO_TABLE(door)", "FIND_OBJECT(rice)", "PUT_IN_RIGHT_BIN(rice)"]
    assert planned["taught_pauses"] == 7  # drive, camera, object; 4 for the pick-and-place
    assert planned["taught_run_bin"] == "bin_right"
    assert planned["untaught_run"] == "succeeded" and planned["untaught_bin"] == "bin_right"
    assert planned["done"]
    assert planned["locate_error_mm"] < 15  # LOCATE_OBJECT from the head camera and the table
    assert (out / "planned" / "planned.json").is_file()
