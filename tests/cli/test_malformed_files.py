"""Every malformed file of the corpus through the command that reads it, as a user would.

The corpus is tests/data/malformed/ (made by tests/data/make_malformed.py, which lists each
file's command in CORPUS). For each: exit 2, one line on stderr naming the problem and no
traceback, no new file anywhere, and an existing output file left byte for byte as it was.
FIFOs, /dev/zero and folders as inputs are made here (issue 17, classes 5-11 and 13).
"""

import os
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

DATA = Path(__file__).resolve().parents[1] / "data"
SRC = Path(__file__).resolve().parents[2] / "src"
sys.path.insert(0, str(DATA))
from make_malformed import CORPUS, GOOD  # noqa: E402

#: What each command writes, so the existing output has the suffix it accepts.
SUFFIX = {"record": ".parquet", "run": ".parquet", "learn": ".json", "show": ".png"}
KEEP = b"an existing output the failed command must not touch\n"


def _listing(folder):
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


def _assert_one_clean_line(code, err, *needles):
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "Traceback" not in err
    assert len(lines[0]) < 600, lines[0]
    for needle in needles:
        assert needle in lines[0], lines[0]
    return lines[0]


@pytest.fixture
def workspace(tmp_path):
    """The corpus copied to ``in/``, and ``out/`` holding one existing output file per kind."""
    shutil.copytree(DATA / "malformed", tmp_path / "in")
    (tmp_path / "out").mkdir()
    for suffix in {*SUFFIX.values(), ".xml"}:
        (tmp_path / "out" / f"existing{suffix}").write_bytes(KEEP)
    return tmp_path


@pytest.mark.parametrize("name", sorted(CORPUS))
def test_a_malformed_file(cli, workspace, name):
    command, needle = CORPUS[name]
    first = command.split()[0]
    suffix = ".xml" if first == "recognize" else SUFFIX.get(first, ".parquet")
    out = workspace / "out" / f"existing{suffix}"
    args = command.format(
        file=workspace / "in" / name,
        out=out,
        **{key: workspace / "in" / value for key, value in GOOD.items()},
    )
    before = _listing(workspace)
    result = cli(*shlex.split(args))
    line = _assert_one_clean_line(result.code, result.err, needle)
    assert Path(name).stem in line, line
    assert _listing(workspace) == before, "a failed command left a file behind"
    for existing in (workspace / "out").iterdir():
        assert existing.read_bytes() == KEEP, f"{existing.name} was changed"


def _run(*args, cwd, timeout=60):
    """``repertoire ARGS`` with a short timeout: an input that hangs fails the test quickly."""
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(SRC), os.environ.get("PYTHONPATH", "")]),
    }
    proc = subprocess.run(
        [sys.executable, "-m", "repertoire", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=cwd,
        timeout=timeout,
        env=env,
    )
    return proc.returncode, proc.stderr


INPUTS = {
    "policy": lambda p, out: ("run", "nav", "--world", "t-junction", "--policy", p, "--out", out),
    "map": lambda p, out: ("record", "nav", "--world", p, "--teacher", "center", "--out", out),
    "demonstration": lambda p, out: ("learn", "fusion", p, "--out", out),
    "diagram": lambda p, out: ("run", "diagram", p, "--task", "door", "--out", out),
}
EXTENSION = {"policy": ".json", "map": ".yaml", "demonstration": ".parquet", "diagram": ".xml"}


@pytest.mark.parametrize("kind", sorted(INPUTS))
def test_a_fifo_as_input_is_refused_without_hanging(tmp_path, kind):
    fifo = tmp_path / f"input{EXTENSION[kind]}"
    os.mkfifo(fifo)
    out = tmp_path / "existing.json" if kind == "demonstration" else tmp_path / "existing.parquet"
    out.write_bytes(KEEP)
    before = _listing(tmp_path)
    code, err = _run(*INPUTS[kind](fifo, out), cwd=tmp_path)
    _assert_one_clean_line(code, err, "FIFO", str(fifo))
    assert _listing(tmp_path) == before and out.read_bytes() == KEEP


@pytest.mark.parametrize("kind", ["policy", "map", "demonstration"])
def test_dev_zero_as_input_is_not_read(tmp_path, kind):
    out = tmp_path / "existing.json" if kind == "demonstration" else tmp_path / "existing.parquet"
    out.write_bytes(KEEP)
    code, err = _run(*INPUTS[kind]("/dev/zero", out), cwd=tmp_path)
    _assert_one_clean_line(code, err, "/dev/zero", "not a regular file")
    assert out.read_bytes() == KEEP


@pytest.mark.parametrize("kind", sorted(INPUTS))
def test_a_folder_as_input_is_called_a_folder(tmp_path, kind):
    folder = tmp_path / f"inputs{EXTENSION[kind]}"
    folder.mkdir()
    out = tmp_path / "existing.json" if kind == "demonstration" else tmp_path / "existing.parquet"
    code, err = _run(*INPUTS[kind](folder, out), cwd=tmp_path)
    line = _assert_one_clean_line(code, err, "folder")
    assert "does not exist" not in line
    assert not out.exists()
