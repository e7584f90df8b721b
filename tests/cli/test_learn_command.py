"""`repertoire learn fusion` and `repertoire experiment` through the real command."""

import json
import math

import pytest

from repertoire.behaviors.policy import FusionPolicy
from repertoire.learning.coverage import COVERAGE_MARGIN


def _record(cli, tmp_path, teacher="keep-right", steps=300):
    out = tmp_path / f"{teacher}.parquet"
    result = cli(
        "record",
        "nav",
        "--world",
        "two-corridors",
        "--teacher",
        teacher,
        "--out",
        out,
        "--steps",
        str(steps),
        "--start",
        "2.0,5.0,0.0",
    )
    assert result.code == 0, result.err
    return out


def test_learn_fusion_writes_a_policy_and_a_report(cli, tmp_path):
    demo = _record(cli, tmp_path)
    policy, report = tmp_path / "policy.json", tmp_path / "report"
    result = cli(
        "learn",
        "fusion",
        demo,
        "--primitives",
        "avoid,attract,wander,wall-attract-left,wall-attract-right,sonar-avoid",
        "--out",
        policy,
        "--particles",
        "300",
        "--report",
        report,
    )
    assert result.code == 0, result.err
    summary = json.loads(result.out.strip().splitlines()[-1])
    assert summary["contexts"] >= 2 and summary["agreement"][demo.name] > 0.9
    learned = FusionPolicy.load(policy)
    assert [p.name for p in learned.primitives][:2] == ["avoid", "attract"]
    assert learned.contexts and all(
        math.isfinite(v) for w in learned.contexts.values() for v in w.values()
    )
    for name in ("report.html", "posterior.png", "weights.png", "agreement.png"):
        assert (report / name).stat().st_size > 0
    page = (report / "report.html").read_text()
    assert "<td>default</td>" in page and "unseen, not confident, or pooled" in page
    run = cli(
        "run",
        "nav",
        "--world",
        "t-junction",
        "--policy",
        policy,
        "--out",
        tmp_path / "run.parquet",
        "--steps",
        "50",
    )
    assert run.code == 0, run.err


def test_learn_fusion_bad_input_is_one_line(cli, tmp_path):
    demo = _record(cli, tmp_path, steps=30)
    result = cli(
        "learn", "fusion", demo, "--primitives", "avoid,teleport", "--out", tmp_path / "p.json"
    )
    assert result.code == 2 and "teleport" in result.err and len(result.err.splitlines()) == 1
    assert not (tmp_path / "p.json").exists()
    missing = cli("learn", "fusion", tmp_path / "none.parquet", "--out", tmp_path / "p.json")
    assert missing.code == 2 and "does not exist" in missing.err


def test_unknown_experiment_is_refused(cli):
    result = cli("experiment", "scenario9")
    assert result.code == 2 and "scenario1" in result.err


def test_experiment_with_two_seeds_pools_their_runs(cli, tmp_path):
    out = tmp_path / "s2"
    result = cli(
        "experiment",
        "scenario2",
        "--seed",
        "0,1",
        "--runs",
        "1",
        "--particles",
        "200",
        "--out",
        out,
    )
    assert result.code == 0, result.err
    pooled = json.loads((out / "results.json").read_text())
    assert pooled["seeds"] == [0, 1] and set(pooled["per_seed"]) == {"0", "1"}
    made = pooled["provenance"]  # which software, commit and command made these results
    assert made["software"].startswith("robot-repertoire ") and "experiment" in made["command"]
    for seed in (0, 1):
        assert (out / f"seed-{seed}" / "report.html").stat().st_size > 0
        assert len(list((out / f"seed-{seed}" / "policies").glob("*.json"))) == 4
    per_seed = {
        s: {(r["policy"], r["test"]): r for r in v["tests"]} for s, v in pooled["per_seed"].items()
    }
    assert len(pooled["tests"]) == len(per_seed["0"]) == 16  # 4 policies x 4 tests
    for row in pooled["tests"]:
        key = (row["policy"], row["test"])
        assert row["seeds"] == 2
        assert row["runs"] == per_seed["0"][key]["runs"] + per_seed["1"][key]["runs"] == 2
        for column in ("turn_left", "turn_right", "turn_straight", "runs_with_collision"):
            if column in row:
                assert row[column] == per_seed["0"][key][column] + per_seed["1"][key][column]
    assert "runs of seeds 0, 1 pooled" in result.out
    assert 'href="seed-0/report.html"' in (out / "report.html").read_text()


def test_experiment_seed_lists_are_checked(cli, tmp_path):
    bad = cli("experiment", "scenario2", "--seed", "0,x")
    assert bad.code == 2 and "comma-separated list such as 0,1,2" in bad.err
    assert len(bad.err.splitlines()) == 1
    recognition = cli("experiment", "recognition", "--seed", "0,1", "--out", tmp_path / "r")
    assert recognition.code != 0 and "--seed" in recognition.err and "one seed" in recognition.err
    assert len(recognition.err.strip().splitlines()) == 1 and not (tmp_path / "r").exists()


def test_learn_fusion_saves_the_vote_cones_with_its_coverage_margin(cli, tmp_path):
    demo = _record(cli, tmp_path, steps=200)
    policy = tmp_path / "covered.json"
    result = cli("learn", "fusion", demo, "--out", policy, "--particles", "200")
    assert result.code == 0, result.err
    raw = json.loads(policy.read_text())
    assert raw["coverage"] == {"margin_deg": 20.0}
    cones = [c["votes"] for c in raw["contexts"] if "votes" in c]
    assert cones and all(0.0 <= v["half_width_deg"] <= 180.0 for c in cones for v in c.values())
    assert FusionPolicy.load(policy).coverage_margin == pytest.approx(COVERAGE_MARGIN)
    wider = tmp_path / "wider.json"
    assert (
        cli(
            "learn", "fusion", demo, "--out", wider, "--particles", "200", "--coverage-margin", "35"
        ).code
        == 0
    )
    assert json.loads(wider.read_text())["coverage"] == {"margin_deg": 35.0}
    off = tmp_path / "off.json"
    assert (
        cli(
            "learn", "fusion", demo, "--out", off, "--particles", "200", "--coverage-margin", "off"
        ).code
        == 0
    )
    raw = json.loads(off.read_text())
    assert "coverage" not in raw and not any("votes" in c for c in raw["contexts"])
    bad = cli("learn", "fusion", demo, "--out", tmp_path / "b.json", "--coverage-margin", "-5")
    assert (
        bad.code == 2 and "degrees from 0 to 180" in bad.err and not (tmp_path / "b.json").exists()
    )
