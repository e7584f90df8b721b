"""`repertoire record manip` and `repertoire show` of a manipulator demonstration."""

import json

import pytest

pytest.importorskip("mujoco")


def test_record_door_and_show_it(cli, tmp_path):
    out = tmp_path / "door.parquet"
    result = cli("record", "manip", "--task", "door", "--out", out, "--seed", "4")
    assert result.code == 0, result.err
    summary = json.loads(result.out.strip().splitlines()[-1])
    assert summary["door_angle"] > 1.0 and summary["wrench_finite"]
    assert summary["labels"] == [
        "stand-still",
        "force-following",
        "turning",
        "pulling",
        "stand-still",
    ]
    assert out.is_file()
    png = tmp_path / "door.png"
    shown = cli("show", out, "--out", png)
    assert shown.code == 0, shown.err
    assert png.is_file() and png.stat().st_size > 10_000
    assert not list(tmp_path.glob(".door.png*"))


def _clean_failure(result, *needles, out=None):
    assert result.code == 2, (result.out, result.err)
    lines = result.err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in result.err, result.err
    for needle in needles:
        assert needle in lines[0], lines[0]
    if out is not None:
        assert not out.exists()


def test_unknown_task(cli, tmp_path):
    out = tmp_path / "x.parquet"
    _clean_failure(
        cli("record", "manip", "--task", "laundry", "--out", out),
        "laundry",
        "door, window, household",
        out=out,
    )


@pytest.mark.parametrize(
    "rate,needle",
    [
        ("10", "too slow"),
        ("30", "does not divide"),
        ("1000", "above the physics rate"),
        ("nan", "too slow"),
    ],
)
def test_a_rate_the_controller_cannot_hold(cli, tmp_path, rate, needle):
    out = tmp_path / "x.parquet"
    _clean_failure(
        cli("record", "manip", "--task", "door", "--out", out, "--rate", rate), needle, out=out
    )


def test_a_physics_rate_too_low(cli, tmp_path):
    out = tmp_path / "x.parquet"
    _clean_failure(
        cli(
            "record",
            "manip",
            "--task",
            "window",
            "--out",
            out,
            "--rate",
            "50",
            "--physics-rate",
            "100",
        ),
        "physics rate",
        out=out,
    )


def test_a_scene_that_fails_to_compile(monkeypatch, tmp_path, capsys):
    from repertoire.cli import main
    from repertoire.world.manipulator import scene

    monkeypatch.setattr(
        scene,
        "scene_xml",
        lambda task, layout, *a, **k: "<mujoco><worldbody><geom type='blob'/></worldbody></mujoco>",
    )
    out = tmp_path / "x.parquet"
    code = main(["record", "manip", "--task", "door", "--out", str(out)])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "failed to compile" in err[0], err
    assert not out.exists()


def test_show_rejects_a_map_for_a_manipulator_run(cli, tmp_path):
    out = tmp_path / "w.parquet"
    assert (
        cli(
            "record", "manip", "--task", "door", "--out", out, "--seed", "1", "--max-seconds", "2"
        ).code
        == 0
    )
    _clean_failure(cli("show", out, "--map", "t-junction"), "--map")
