"""Bad input: one clear line on stderr naming the problem and the fix, exit 2, no output file."""

import json

import pytest


def _assert_clean_failure(result, *needles, out=None):
    assert result.code == 2, (result.out, result.err)
    lines = result.err.strip().splitlines()
    assert len(lines) == 1, result.err
    assert "Traceback" not in result.err
    for needle in needles:
        assert needle in lines[0], lines[0]
    if out is not None:
        assert not out.exists()
        assert not list(out.parent.glob(f".{out.name}*"))


def _record(cli, out, *extra):
    return cli("record", "nav", "--out", out, "--steps", "20", *extra)


def test_unknown_world(cli, tmp_path):
    out = tmp_path / "d.parquet"
    result = _record(cli, out, "--world", "moon-base", "--teacher", "keep-right")
    _assert_clean_failure(result, "moon-base", "corridor-floor", out=out)


def test_unknown_teacher(cli, tmp_path):
    out = tmp_path / "d.parquet"
    result = _record(cli, out, "--world", "t-junction", "--teacher", "keep-up")
    _assert_clean_failure(result, "keep-up", "keep-right", out=out)


def test_start_pose_inside_an_obstacle(cli, tmp_path):
    out = tmp_path / "d.parquet"
    result = _record(
        cli, out, "--world", "t-junction", "--teacher", "center", "--start", "0.0,0.0,0.0"
    )
    _assert_clean_failure(result, "inside an obstacle", "--start", out=out)


def test_malformed_start_pose(cli, tmp_path):
    out = tmp_path / "d.parquet"
    result = _record(cli, out, "--world", "t-junction", "--teacher", "center", "--start", "1,2")
    _assert_clean_failure(result, "--start", "3 comma-separated", out=out)


def test_map_yaml_whose_image_is_missing(cli, tmp_path):
    yaml = tmp_path / "map.yaml"
    yaml.write_text(
        "image: nowhere.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
    )
    out = tmp_path / "d.parquet"
    result = _record(cli, out, "--world", yaml, "--teacher", "keep-right")
    _assert_clean_failure(result, "nowhere.pgm", out=out)


@pytest.mark.parametrize(
    "line, needle",
    [
        ("resolution: -1", "resolution"),
        ("negate: 3", "negate"),
        ("occupied_thresh: 1.5", "occupied_thresh"),
    ],
)
def test_map_yaml_with_invalid_values(cli, tmp_path, line, needle):
    from PIL import Image

    Image.new("L", (40, 40), 254).save(tmp_path / "m.pgm")
    values = {
        "image": "m.pgm",
        "resolution": "0.05",
        "origin": "[0, 0, 0]",
        "negate": "0",
        "occupied_thresh": "0.65",
        "free_thresh": "0.196",
    }
    key, value = line.split(": ")
    values[key] = value
    yaml = tmp_path / "m.yaml"
    yaml.write_text("".join(f"{k}: {v}\n" for k, v in values.items()))
    out = tmp_path / "d.parquet"
    _assert_clean_failure(
        _record(cli, out, "--world", yaml, "--teacher", "center"), needle, out=out
    )


def test_policy_with_an_unknown_primitive(cli, tmp_path):
    policy = tmp_path / "p.json"
    policy.write_text(
        json.dumps(
            {
                "format": "repertoire.fusion-policy/1",
                "primitives": [{"name": "teleport"}],
                "contexts": [],
                "default": {"weights": {"teleport": 1.0}},
            }
        )
    )
    out = tmp_path / "run.parquet"
    result = cli(
        "run", "nav", "--world", "t-junction", "--policy", policy, "--out", out, "--steps", "10"
    )
    _assert_clean_failure(result, "teleport", out=out)


def test_unreadable_parquet_file(cli, tmp_path):
    bad = tmp_path / "bad.parquet"
    bad.write_bytes(b"PAR1 but not really")
    png = tmp_path / "bad.png"
    _assert_clean_failure(cli("show", bad, "--out", png), "bad.parquet", "Parquet", out=png)


def test_usage_errors_are_one_line_too(cli, tmp_path):
    _assert_clean_failure(cli("record", "nav", "--world", "t-junction"), "--teacher")
    _assert_clean_failure(
        cli(
            "record",
            "nav",
            "--world",
            "t-junction",
            "--teacher",
            "center",
            "--out",
            tmp_path / "x.parquet",
            "--steps",
            "0",
        ),
        "--steps",
    )


def test_an_unknown_manipulator_task_is_named_as_a_task(cli, tmp_path):
    out = tmp_path / "m.parquet"
    result = cli("record", "manip", "--task", "kitchen", "--out", out)
    _assert_clean_failure(result, "--task", "manipulator task 'kitchen'", "door", out=out)
