"""`learn recognizer` and `recognize` on another tool's CSV: --column OURS=THEIRS, --rate."""

import json

import pyarrow.csv as pacsv
import pytest

pytest.importorskip("mujoco")

import repertoire.world.manipulator  # noqa: F401  (before mujoco: the GL backend)
from repertoire.api import record_manip

#: what the other tool calls our channels (the features read these, 'label' is the target)
THEIRS = {
    **{f"ee.{a}": f"tcp_{a}" for a in ("x", "y", "z", "qw", "qx", "qy", "qz")},
    **{f"ee.v{a}": f"tcp_v{a}" for a in "xyz"},
    **{f"ee.w{a}": f"tcp_w{a}" for a in "xyz"},
    **{f"wrench.f{a}": f"F{a}" for a in "xyz"},
    **{f"wrench.t{a}": f"T{a}" for a in "xyz"},
    "label": "phase",
}


@pytest.fixture(scope="module")
def their_csv(tmp_path_factory):
    """A scripted door demonstration written as the other tool would: renamed, no 't'."""
    folder = tmp_path_factory.mktemp("their")
    demo = record_manip("door", seed=1).demonstration
    table = demo.table.select(list(THEIRS)).rename_columns(list(THEIRS.values()))
    pacsv.write_csv(table, folder / "their.csv")
    return folder / "their.csv", demo.meta["labels"]


def _column_flags(mapping):
    return [arg for ours, theirs in mapping.items() for arg in ("--column", f"{ours}={theirs}")]


def test_learn_and_recognize_their_csv(cli, their_csv, tmp_path):
    path, labels = their_csv
    learned = cli(
        "learn", "recognizer", path, *_column_flags(THEIRS), "--rate", "50", "--svm", "linear",
        "--out", "m.model",
    )  # fmt: skip
    assert learned.code == 0, learned.err
    summary = json.loads(learned.out)
    assert set(summary["labels"]) == set(labels)
    assert "command-gap" in summary["missing_features"]  # no cmd.* mapped: feature left out
    # the same mapping from a file, one pair of it overridden on the command line
    (tmp_path / "map.yaml").write_text(
        "".join(f"{o}: {t}\n" for o, t in {**THEIRS, "ee.x": "nope"}.items())
    )
    found = cli(
        "recognize", "m.model", path, "--columns", "map.yaml", "--column", "ee.x=tcp_x",
        "--rate", "50", "--json",
    )  # fmt: skip
    assert found.code == 0, found.err
    result = json.loads(found.out)
    assert result["sequence"] == labels
    assert result["frame_accuracy_final"] > 0.9


def test_bad_foreign_input_is_one_line(cli, their_csv):
    path, _ = their_csv
    for args, needles in (
        ((*_column_flags(THEIRS),), ("no time column 't'", "--rate HZ")),
        ((*_column_flags({**THEIRS, "ee.x": "pos_x"}), "--rate", "50"), ("'pos_x'", "tcp_y")),
        (("--column", "ee.x", "--rate", "50"), ("OURS=THEIRS",)),
        (("--column", "position=tcp_x", "--rate", "50"), ("'position'", "no column of a")),
        ((*_column_flags({"label": "phase", "ee.x": "phase"}), "--rate", "50"), ("a number",)),
    ):
        result = cli("learn", "recognizer", path, *args, "--out", "bad.model")
        assert result.code == 2, result.err
        lines = result.err.strip().splitlines()
        assert len(lines) == 1 and "Traceback" not in result.err, result.err
        for needle in needles:
            assert needle in lines[0], lines[0]


def test_no_derive_leaves_the_velocity_features_out(cli, their_csv):
    """Poses and wrench only: velocities derived by default, left out with --no-derive."""
    path, _ = their_csv
    poses = {k: v for k, v in THEIRS.items() if not k.startswith(("ee.v", "ee.w"))}
    for extra, missing in (((), False), (("--no-derive",), True)):
        learned = cli(
            "learn", "recognizer", path, *_column_flags(poses), "--rate", "50", "--svm",
            "linear", *extra, "--out", "d.model",
        )  # fmt: skip
        assert learned.code == 0, learned.err
        assert ("speed" in json.loads(learned.out)["missing_features"]) is missing
