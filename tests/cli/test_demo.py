"""`repertoire demo`: the whole pipeline on built-in worlds, writing plots and a summary."""

import json


def test_demo_writes_plots_and_a_summary(cli, tmp_path):
    out = tmp_path / "run"
    result = cli("demo", "--out", out, "--steps", "400", "--map", "none-given-skip")
    assert result.code == 2  # a --map that does not exist is refused, not silently skipped
    result = cli("demo", "--out", out, "--steps", "400")
    assert result.code == 0, result.err
    summary = json.loads((out / "summary.json").read_text())
    assert summary == json.loads(result.out.strip().splitlines()[-1])
    runs = summary["runs"]
    assert runs["demonstration"]["teacher"] == "keep-right"
    assert runs["demonstration"]["collisions"] == 0
    assert runs["policy-corridor-floor"]["collisions"] == 0
    for name in ("demonstration.png", "demonstration.parquet", "policy.json",
                 "policy-corridor-floor.png"):
        assert (out / name).stat().st_size > 0
