"""`repertoire import rosbag`: the shared Neato bags in, and bad bags refused in one line."""

import json
from pathlib import Path

import pytest

from repertoire.demonstration.dataset import Demonstration

BAGS = Path(__file__).resolve().parents[3] / "shared" / "data" / "logs" / "neato-comprobo24"


def _one_line_failure(result, *needles):
    assert result.code == 2, (result.out, result.err)
    lines = result.err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in result.err, result.err
    for needle in needles:
        assert needle in lines[0], lines[0]


@pytest.mark.skipif(not BAGS.is_dir(), reason="../shared/data/logs is not beside the clone")
def test_the_teleop_bag_becomes_a_demonstration(cli, tmp_path):
    out = tmp_path / "teleop.parquet"
    result = cli("import", "rosbag", BAGS / "test-bag", "--out", out, "--cmd-timeout", "none")
    assert result.code == 0, result.err
    summary = json.loads(result.out.strip().splitlines()[-1])
    assert summary["rows"] == 568 and summary["topics"]["obs.laser"] == "/scan"
    assert summary["inactive_primitives"] == ["attract", "sonar-avoid"]
    demo = Demonstration.read(out)
    assert len(demo) == 568 and demo.has("cmd.v") and demo.has("vote.avoid.x")
    assert "/accel" in result.err  # the topics without a type definition, named once


def test_a_folder_that_is_not_a_bag_is_refused(cli, tmp_path):
    result = cli("import", "rosbag", tmp_path, "--out", tmp_path / "x.parquet")
    _one_line_failure(result, "not a rosbag2 bag", "metadata.yaml")
    assert not (tmp_path / "x.parquet").exists()


@pytest.mark.skipif(not BAGS.is_dir(), reason="../shared/data/logs is not beside the clone")
def test_a_topic_the_bag_lacks_is_refused_naming_the_topics_it_has(cli, tmp_path):
    result = cli(
        "import",
        "rosbag",
        BAGS / "test-bag",
        "--out",
        tmp_path / "x.parquet",
        "--map",
        "/no_such_scan=obs.laser",
    )
    _one_line_failure(result, "/no_such_scan", "/scan")


def test_a_bad_timeout_is_refused(cli, tmp_path):
    result = cli(
        "import", "rosbag", tmp_path, "--out", tmp_path / "x.parquet", "--cmd-timeout", "soon"
    )
    _one_line_failure(result, "--cmd-timeout", "'none'")
