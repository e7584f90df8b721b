"""A command checks every output before any work, and writes all of its outputs or none.

Issue 17, classes 1 and 2: ``learn fusion`` saved the policy before it tried ``--report``,
``recognize`` wrote ``--plot`` before ``--diagram``, ``experiment`` recorded into ``--out``
before it checked ``--particles``, ``demo`` created ``--out`` before failing. And the smaller
ones: outputs were created 0600 whatever the umask, missing folders were created silently.
"""

import os
import stat

import pytest

from repertoire.cli import main

LEARN = ("learn", "fusion", "left.parquet", "--particles", "50")


def _snapshot(folder):
    return {
        str(p.relative_to(folder)): p.read_bytes() if p.is_file() else None
        for p in sorted(folder.rglob("*"))
    }


def _assert_refused(result, before, folder, *needles):
    """Exit 2, one line naming the problem, no traceback, the folder exactly as it was."""
    assert result.code == 2, (result.out, result.err)
    lines = result.err.strip().splitlines()
    assert len(lines) == 1, result.err
    assert "Traceback" not in result.err
    for needle in needles:
        assert needle in lines[0], lines[0]
    assert _snapshot(folder) == before


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    """A navigation demonstration and a door demonstration with a recognizer of it."""
    import repertoire as rp

    folder = tmp_path_factory.mktemp("inputs")
    rp.record_nav("two-corridors", "keep-left", steps=200, seed=1).demonstration.write(
        folder / "left.parquet"
    )
    door = rp.record_manip("door", seed=1, max_seconds=20.0).demonstration
    door.write(folder / "door.parquet")
    rp.learn_recognizer([door], svm="linear").save(folder / "door.model")
    return folder


@pytest.fixture
def work(tmp_path, inputs):
    """tmp_path holding copies of the inputs and a good existing output of each kind."""
    for name in ("left.parquet", "door.parquet", "door.model"):
        (tmp_path / name).write_bytes((inputs / name).read_bytes())
    for name in ("good.json", "good.png", "good.xml"):
        (tmp_path / name).write_text(f"a good {name} made earlier")
    return tmp_path


def test_learn_fusion_with_a_bad_report_keeps_the_old_policy(cli, work):
    before = _snapshot(work)
    result = cli("learn", "fusion", "left.parquet", "--out", "good.json", "--report", "good.png")
    _assert_refused(result, before, work, "--report", "good.png", "is a file")


def test_learn_fusion_whose_report_fails_writes_no_policy(work, monkeypatch, capsys):
    from repertoire import api

    def broken(self, folder):
        (folder / "half.png").write_text("half a report")
        raise OSError(28, "No space left on device", str(folder / "half.png"))

    monkeypatch.chdir(work)
    monkeypatch.setattr(api.LearnedPolicy, "write_report", broken)
    before = _snapshot(work)
    code = main([*LEARN, "--out", "good.json", "--report", "rep"])
    err = capsys.readouterr().err
    assert code == 2 and len(err.strip().splitlines()) == 1, err
    assert "rep" in err and "No space left" in err
    assert ".rep." not in err  # the user's path, never the staging folder's
    assert _snapshot(work) == before


def test_learn_fusion_writes_the_policy_and_the_report_together(cli, work):
    result = cli(
        "learn", "fusion", "left.parquet", "--out", "p.json", "--particles", "50", "--report", "rep"
    )
    assert result.code == 0, result.err
    assert (work / "p.json").is_file() and (work / "rep" / "report.html").is_file()
    assert not list(work.glob(".*"))


def test_recognize_with_a_bad_diagram_path_keeps_the_old_plot(cli, work):
    before = _snapshot(work)
    result = cli(
        "recognize", "door.model", "door.parquet", "--plot", "good.png", "--diagram", "no/d.xml"
    )
    _assert_refused(result, before, work, "--diagram", "no", "does not exist")


def test_recognize_whose_diagram_fails_writes_no_plot(work, monkeypatch, capsys):
    from repertoire import api
    from repertoire.errors import DiagramError

    def broken(self, path):
        raise DiagramError("the switching conditions could not be learned")

    monkeypatch.chdir(work)
    monkeypatch.setattr(api.RecognitionRun, "write_diagram", broken)
    before = _snapshot(work)
    code = main(
        ["recognize", "door.model", "door.parquet", "--plot", "good.png", "--diagram", "d.xml"]
    )
    err = capsys.readouterr().err
    assert code == 2 and len(err.strip().splitlines()) == 1, err
    assert _snapshot(work) == before


def test_experiment_checks_the_particles_before_recording(cli, work):
    before = _snapshot(work)
    result = cli("experiment", "scenario2", "--particles", "0", "--out", "exp")
    _assert_refused(result, before, work, "--particles")


def test_experiment_with_the_default_folder_leaves_no_runs_folder(cli, work):
    before = _snapshot(work)
    result = cli("experiment", "scenario1", "--particles", "-3")
    _assert_refused(result, before, work, "--particles")


def test_an_experiment_that_fails_half_way_leaves_no_folder(work, monkeypatch, capsys):
    from repertoire.errors import DemonstrationError
    from repertoire.evaluation import scenarios

    def half(name, out, **kwargs):
        (out / "demos").mkdir(parents=True)
        (out / "demos" / "one.parquet").write_text("half")
        raise DemonstrationError("the teacher got lost")

    monkeypatch.chdir(work)
    monkeypatch.setattr(scenarios, "run_scenario", half)
    (work / "old").mkdir()
    (work / "old" / "results.json").write_text("the last good results")
    before = _snapshot(work)
    for out in ("new", "old"):
        assert main(["experiment", "scenario1", "--out", out]) == 2
        assert len(capsys.readouterr().err.strip().splitlines()) == 1
    assert _snapshot(work) == before


def test_demo_with_a_bad_map_creates_no_folder(cli, work):
    (work / "map.yaml").write_text("image: nowhere.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n")
    before = _snapshot(work)
    result = cli("demo", "--out", "d", "--map", "map.yaml", "--runs", "1")
    _assert_refused(result, before, work, "map.yaml")  # refused, not skipped with a warning


@pytest.mark.parametrize(
    "args, flag, path",
    [
        (("record", "nav", "--world", "t-junction", "--teacher", "center"), "--out", "d.parquet"),
        (("show", "left.parquet"), "--out", "d.png"),
        (("recognize", "door.model", "door.parquet"), "--plot", "r.png"),
    ],
)
def test_a_missing_folder_is_refused_not_created(cli, work, args, flag, path):
    """A file's folder must exist (output folders are made: see below)."""
    before = _snapshot(work)
    result = cli(*args, flag, f"no/such/{path}")
    _assert_refused(result, before, work, flag, "no/such", "does not exist", "mkdir -p")


@pytest.mark.parametrize("umask", [0o022, 0o077])
def test_outputs_respect_the_umask(cli, work, umask):
    old = os.umask(umask)
    try:
        result = cli(
            "record", "nav", "--world", "two-corridors", "--teacher", "keep-left",
            "--steps", "5", "--out", "d.parquet",
        )  # fmt: skip
    finally:
        os.umask(old)
    assert result.code == 0, result.err
    assert stat.S_IMODE((work / "d.parquet").stat().st_mode) == 0o666 & ~umask


def test_an_output_folder_is_made_with_its_missing_parents(work, monkeypatch, capsys):
    """``--out runs/scenario2`` on a fresh clone: the folder and ``runs/`` are made; a failed
    run leaves neither."""
    from repertoire.errors import DemonstrationError
    from repertoire.evaluation import scenarios

    def half(name, out, **kwargs):
        (out / "demos").mkdir(parents=True)
        raise DemonstrationError("the teacher got lost")

    monkeypatch.chdir(work)
    monkeypatch.setattr(scenarios, "run_scenario", half)
    before = _snapshot(work)
    assert main(["experiment", "scenario1", "--out", "runs/deep/s1"]) == 2
    assert "the teacher got lost" in capsys.readouterr().err
    assert _snapshot(work) == before and not (work / "runs").exists()
