"""`repertoire worlds / record nav / run nav / show` through the real command."""

import json

import numpy as np
import pyarrow.parquet as pq

from repertoire.behaviors.policy import hand_tuned_policy
from repertoire.demonstration.dataset import Demonstration

SUMMARY_KEYS = {
    "reached_goal",
    "collisions",
    "steps",
    "path_length_m",
    "min_clearance_m",
    "final_pose",
}


def test_worlds_lists_the_built_in_worlds(cli):
    result = cli("worlds")
    assert result.code == 0
    for name in ("corridor-floor", "two-corridors", "t-junction"):
        assert name in result.out


def test_record_writes_a_demonstration_with_every_primitive_and_the_metadata(cli, tmp_path):
    out = tmp_path / "demo.parquet"
    result = cli(
        "record",
        "nav",
        "--world",
        "two-corridors",
        "--teacher",
        "keep-right",
        "--out",
        out,
        "--steps",
        "150",
        "--seed",
        "3",
    )
    assert result.code == 0, result.err
    summary = json.loads(result.out.strip().splitlines()[-1])
    assert set(summary) >= SUMMARY_KEYS and summary["steps"] == 150
    demo = Demonstration.read(out)
    assert len(demo) == 150
    assert len(demo.primitives) == 9 and "wall-attract-left" in demo.primitives
    for column in (
        "t",
        "pose.x",
        "cmd.v",
        "cmd.omega",
        "cmd.x",
        "cmd.y",
        "obs.laser",
        "obs.sonar",
        "obs.blobs",
        "collision",
        "active.sonar-avoid",
    ):
        assert demo.has(column)
    meta = json.loads(pq.read_schema(out).metadata[b"repertoire"])
    assert meta["teacher"] == "keep-right" and meta["seed"] == 3 and meta["rate"] == 10.0
    assert meta["world"] == "two-corridors" and meta["robot"] == "pioneer-3dx"
    assert len(meta["sensors"]["laser"]["angles"]) == 181
    assert "software" in meta
    np.testing.assert_allclose(np.hypot(demo.column("cmd.x"), demo.column("cmd.y")), 1.0)


def test_record_is_reproducible_from_the_seed(cli, tmp_path):
    a, b = tmp_path / "a.parquet", tmp_path / "b.parquet"
    for out in (a, b):
        assert (
            cli(
                "record",
                "nav",
                "--world",
                "t-junction",
                "--teacher",
                "center",
                "--out",
                out,
                "--steps",
                "60",
                "--seed",
                "7",
            ).code
            == 0
        )
    np.testing.assert_array_equal(Demonstration.read(a).poses(), Demonstration.read(b).poses())


def test_run_drives_a_policy_to_a_goal_and_writes_the_trajectory(cli, tmp_path):
    policy = tmp_path / "policy.json"
    hand_tuned_policy().save(policy)
    out = tmp_path / "run.parquet"
    result = cli(
        "run",
        "nav",
        "--world",
        "two-corridors",
        "--policy",
        policy,
        "--out",
        out,
        "--steps",
        "100",
        "--start",
        "2.0,5.0,0.0",
        "--goal",
        "4.0,5.5",
    )
    assert result.code == 0, result.err
    summary = json.loads(result.out.strip().splitlines()[-1])
    assert set(summary) >= SUMMARY_KEYS
    assert summary["reached_goal"] is True and summary["collisions"] == 0
    demo = Demonstration.read(out)
    assert demo.poses()[0].tolist() == [2.0, 5.0, 0.0]
    assert demo.meta["teacher"] == "policy:policy.json"


def test_show_draws_a_png(cli, tmp_path):
    out = tmp_path / "demo.parquet"
    assert (
        cli(
            "record",
            "nav",
            "--world",
            "t-junction",
            "--teacher",
            "keep-left",
            "--out",
            out,
            "--steps",
            "80",
        ).code
        == 0
    )
    png = tmp_path / "demo.png"
    result = cli("show", out, "--out", png)
    assert result.code == 0, result.err
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000


def test_record_on_a_shared_real_map(cli, tmp_path, shared_maps):
    out = tmp_path / "willow.parquet"
    yaml = shared_maps / "willow_garage" / "willow-full-0.05.yaml"
    result = cli(
        "record",
        "nav",
        "--world",
        yaml,
        "--teacher",
        "keep-right",
        "--out",
        out,
        "--steps",
        "100",
        "--seed",
        "1",
    )
    assert result.code == 0, result.err
    assert json.loads(result.out.splitlines()[-1])["collisions"] == 0
    assert Demonstration.read(out).meta["world_source"] == str(yaml)
