"""`repertoire demo`: demonstrate two styles, learn them, drive them in unseen worlds, report."""

import json


def test_demo_learns_both_styles_and_writes_the_report(cli, tmp_path):
    out = tmp_path / "run"
    refused = cli("demo", "--out", out, "--map", tmp_path / "no-such-map.yaml")
    assert refused.code == 2 and "no-such-map.yaml" in refused.err
    result = cli("demo", "--out", out, "--runs", "1")
    assert result.code == 0, result.err
    summary = json.loads((out / "summary.json").read_text())
    assert summary == json.loads(result.out.strip().splitlines()[-1])
    assert set(summary["demonstrations"]) == {"keep-left", "keep-right"}
    for figures in summary["demonstrations"].values():
        assert figures["agreement"] > 0.95
    tests = {(row["policy"], row["test"]): row for row in summary["tests"]}
    assert all(row["collisions"] == 0 for row in tests.values())
    assert tests[("keep-right", "t-junction (left or right)")]["turn_right"] == 1
    assert tests[("keep-left", "t-junction (left or right)")]["turn_left"] == 1
    html = (out / "report.html").read_text()
    assert "keep-left" in html and "<img" in html
    for name in (
        "figures/demo-keep-left.png",
        "policies/keep-right.json",
        "demos/keep-right.parquet",
        "results.json",
    ):
        assert (out / name).stat().st_size > 0
