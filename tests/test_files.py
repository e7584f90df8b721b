"""Writing outputs: atomically, with the umask's modes, all of a command's outputs or none."""

import os
import stat

import pytest

from repertoire.errors import ParameterError
from repertoire.files import (
    Outputs,
    atomic_path,
    check_output,
    removed_on_failure,
    write_text,
)


@pytest.fixture
def mask():
    """Run a test under umask 027, then restore the old one."""
    old = os.umask(0o027)
    yield 0o027
    os.umask(old)


def _mode(path):
    return stat.S_IMODE(path.stat().st_mode)


def test_a_written_file_has_the_umasks_modes_not_0600(tmp_path, mask):
    out = write_text(tmp_path / "a.json", "{}")
    assert _mode(out) == 0o640
    os.umask(0o022)
    assert _mode(write_text(tmp_path / "b.json", "{}")) == 0o644


def test_a_write_error_names_the_users_path_not_the_hidden_temp_file(tmp_path):
    target = tmp_path / "out.png"
    with pytest.raises(OSError) as caught, atomic_path(target) as tmp:
        (tmp / "inside").read_text()  # the temporary file is not a folder: NotADirectoryError
    assert caught.value.filename == str(target)
    assert not list(tmp_path.iterdir())


def test_outputs_appear_together_with_the_umasks_modes(tmp_path, mask):
    with Outputs() as outputs:
        outputs.file(tmp_path / "p.json").write_text("{}")
        folder = outputs.folder(tmp_path / "report")
        (folder / "report.html").write_text("<html/>")
        assert not (tmp_path / "p.json").exists() and not (tmp_path / "report").exists()
    assert (tmp_path / "p.json").read_text() == "{}"
    assert (tmp_path / "report" / "report.html").read_text() == "<html/>"
    assert _mode(tmp_path / "p.json") == 0o640
    assert _mode(tmp_path / "report") == 0o750
    assert sorted(p.name for p in tmp_path.iterdir()) == ["p.json", "report"]


def test_a_failure_writes_none_of_the_outputs_and_keeps_the_old_ones(tmp_path):
    (tmp_path / "p.json").write_text("good")
    (tmp_path / "report").mkdir()
    (tmp_path / "report" / "old.png").write_text("old")
    with pytest.raises(RuntimeError), Outputs() as outputs:
        outputs.file(tmp_path / "p.json").write_text("new")
        (outputs.folder(tmp_path / "report") / "old.png").write_text("new")
        raise RuntimeError("the report failed")
    assert (tmp_path / "p.json").read_text() == "good"
    assert (tmp_path / "report" / "old.png").read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["p.json", "report"]


def test_an_existing_output_folder_gets_the_new_files_and_keeps_the_others(tmp_path):
    (tmp_path / "report").mkdir()
    (tmp_path / "report" / "keep.txt").write_text("mine")
    (tmp_path / "report" / "report.html").write_text("old")
    with Outputs() as outputs:
        folder = outputs.folder(tmp_path / "report")
        (folder / "report.html").write_text("new")
        (folder / "figures").mkdir()
        (folder / "figures" / "a.png").write_text("a")
    report = tmp_path / "report"
    assert (report / "report.html").read_text() == "new"
    assert (report / "keep.txt").read_text() == "mine"
    assert (report / "figures" / "a.png").read_text() == "a"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report"]


def test_an_error_inside_the_staging_names_the_users_path(tmp_path):
    target = tmp_path / "rec.png"
    with pytest.raises(OSError) as caught, Outputs() as outputs:
        (outputs.file(target) / "x").read_text()
    assert caught.value.filename == str(target)
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize(
    "make, path, suffix, needle",
    [
        (None, "missing/p.json", ".json", "folder"),
        (None, "p.txt", ".json", "must be a .json file"),
        ("dir", "p.json", ".json", "is a folder"),
        ("file", "rep", None, "is a file"),
        ("file", "rep/p.json", ".json", "is a file, not a folder"),
    ],
)
def test_check_output_refuses_before_any_work(tmp_path, make, path, suffix, needle):
    first = tmp_path / path.split("/")[0]
    if make == "dir":
        first.mkdir()
    elif make == "file":
        first.write_text("x")
    before = sorted(tmp_path.rglob("*"))
    with pytest.raises(ParameterError, match=needle) as caught:
        check_output(tmp_path / path, suffix, "--out")
    assert str(caught.value).startswith("--out")
    assert sorted(tmp_path.rglob("*")) == before  # nothing created, not even the folder


def test_check_output_accepts_new_and_existing_outputs(tmp_path):
    (tmp_path / "old.json").write_text("{}")
    (tmp_path / "rep").mkdir()
    for path, suffix in [("new.json", ".json"), ("old.json", ".json"), ("rep", None), ("n", None)]:
        check_output(tmp_path / path, suffix, "--out")
    check_output(None, ".json", "--out")


def test_a_folder_made_by_a_failed_run_is_removed_but_an_old_one_is_kept(tmp_path):
    with pytest.raises(RuntimeError), removed_on_failure(tmp_path / "new") as new:
        (new / "work").mkdir(parents=True)
        raise RuntimeError
    assert not (tmp_path / "new").exists()
    (tmp_path / "old").mkdir()
    with pytest.raises(RuntimeError), removed_on_failure(tmp_path / "old") as old:
        (old / "work").mkdir()
        raise RuntimeError
    assert (tmp_path / "old").is_dir()


def test_a_library_error_naming_the_temp_file_in_its_text_names_the_users_path(tmp_path):
    target = tmp_path / "d.parquet"
    with pytest.raises(OSError) as caught, atomic_path(target) as tmp:
        raise OSError(f"Failed to open local file '{tmp}'. Detail: [errno 28] No space left")
    assert caught.value.filename == str(target)
    assert str(target) in str(caught.value) and ".d.parquet." not in str(caught.value)


def test_an_output_folder_may_be_new_with_its_parents_but_a_files_folder_must_exist(tmp_path):
    from repertoire.errors import ParameterError
    from repertoire.files import check_output, removed_on_failure

    check_output(tmp_path / "runs" / "deep" / "s1", None, "--out")  # made at the end
    with pytest.raises(ParameterError, match="mkdir -p"):
        check_output(tmp_path / "runs" / "d.parquet", ".parquet", "--out")
    with removed_on_failure(tmp_path / "runs" / "deep" / "s1") as out:
        assert out.parent.is_dir()  # the parents are there for the run
        out.mkdir()
        (out / "results.json").write_text("{}")
    assert (tmp_path / "runs" / "deep" / "s1" / "results.json").is_file()
    with pytest.raises(RuntimeError), removed_on_failure(tmp_path / "new" / "x") as out:
        out.mkdir()
        raise RuntimeError("the run failed half way")
    assert not (tmp_path / "new").exists()


def test_provenance_names_the_software_its_commit_and_the_command():
    import re

    from repertoire.files import provenance
    from repertoire.version import __version__

    made = provenance()
    assert made["software"] == f"robot-repertoire {__version__}" and made["command"]
    # a checkout gives its commit (marked -dirty with uncommitted changes); a wheel none
    assert "commit" not in made or re.fullmatch(r"[0-9a-f]{40}(-dirty)?", made["commit"])
    assert all(isinstance(v, str) for v in made.values())  # written as XML attributes too


def test_the_commit_is_read_only_from_a_checkout(tmp_path, monkeypatch):
    import subprocess

    from repertoire import files

    copy = tmp_path / "repo" / "files.py"
    copy.parent.mkdir()
    copy.write_text("# a copy\n")
    monkeypatch.setattr(files, "__file__", str(copy))
    files.source_commit.cache_clear()
    try:
        assert files.source_commit() is None  # not in a git checkout: an installed copy
        git = ["git", "-C", str(copy.parent), "-c", "user.name=t", "-c", "user.email=t@t"]
        subprocess.run([*git, "init", "-q"], check=True)
        subprocess.run([*git, "add", "files.py"], check=True)
        subprocess.run([*git, "commit", "-qm", "one"], check=True)
        files.source_commit.cache_clear()
        head = subprocess.run([*git, "rev-parse", "HEAD"], capture_output=True, text=True).stdout
        assert files.source_commit() == head.strip()
        copy.write_text("# changed\n")
        files.source_commit.cache_clear()
        assert files.source_commit() == head.strip() + "-dirty"
    finally:
        files.source_commit.cache_clear()


def test_the_command_reads_as_a_user_types_it():
    from repertoire.files import command_line

    assert command_line(["/venv/bin/repertoire", "experiment", "sort", "--seed", "0"]) == (
        "repertoire experiment sort --seed 0"
    )
    main = "/src/repertoire/__main__.py"
    assert command_line([main, "demo", "--out", "my runs"]) == "repertoire demo --out 'my runs'"
    assert command_line(["benchmarks/check_vision_accuracy.py", "--out", "v.json"]) == (
        "benchmarks/check_vision_accuracy.py --out v.json"
    )
