"""A corpus of malformed parameters for every command (issue 17, classes 1-4 and 12).

Each case is a command with one bad value (a seed out of 0..2**32-1, a huge, negative or NaN
number, an unknown name, conflicting options), run in a folder holding good inputs and good
existing outputs (given as the command's outputs where it has some). Each must end in exit 2
and one stderr line naming the flag, with no traceback, no new file, and every existing file
byte for byte as it was.
"""

import shutil
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "programs"

NAV = ("record", "nav", "--world", "two-corridors", "--teacher", "keep-left", "--steps", "20")
NAV_OUT = (*NAV, "--out", "good.parquet")
RUN = ("run", "nav", "--world", "t-junction", "--policy", "left.json", "--out", "good.parquet")
MANIP = ("record", "manip", "--task", "door", "--out", "good.parquet", "--max-seconds", "1")
DIAGRAM = ("run", "diagram", "door.xml", "--task", "door")
FUSION = ("learn", "fusion", "left.parquet", "--out", "good.json", "--particles", "50")
REC = ("learn", "recognizer", "door.parquet", "--out", "good.model", "--svm", "linear")
RECOGNIZE = ("recognize", "door.model", "door.parquet", "--plot", "good.png")
EXP = ("experiment", "scenario2", "--out", "exp", "--runs", "1")
DEMO = ("demo", "--out", "dd", "--runs", "1")
PROGRAM = ("program", "run", "pour.xml", "--db", "kitchen.xml", "--world", "two-corridors")
FEEDBACK = ("program", "feedback", "--db", "kitchen.xml", "--behavior", "POUR_MILK")
SEGMENT = ("vision", "segment", "a.png", "b.png", "--out", "good.png")
MATCH = ("vision", "match", "door.model", "a.png")

CASES = [
    # seeds: 0 .. 2**32 - 1 everywhere, checked by the parser
    ((*NAV_OUT, "--seed", "-1"), "--seed"),
    ((*NAV_OUT, "--seed", "4294967296"), "4294967295"),
    ((*NAV_OUT, "--seed", "one"), "--seed"),
    ((*RUN, "--seed", "-3"), "--seed"),
    ((*MANIP, "--seed", "-1"), "--seed"),
    ((*DIAGRAM, "--seed", "99999999999"), "--seed"),
    ((*FUSION, "--seed", "-1"), "--seed"),
    ((*FUSION, "--seed", "99999999999999"), "--seed"),  # was accepted and answered
    ((*REC, "--seed", "4294967296"), "--seed"),
    ((*REC, "--seed", "-1"), "--seed"),
    ((*EXP, "--seed", "-1"), "--seed"),
    ((*EXP, "--seed", "0,x"), "--seed"),
    ((*DEMO, "--seed", "-1"), "--seed"),
    ((*PROGRAM, "--seed", "-1"), "--seed"),
    # huge, negative, NaN numbers
    ((*NAV_OUT, "--steps", "-5"), "--steps"),
    ((*NAV_OUT, "--steps", "1e3"), "--steps"),
    ((*NAV_OUT, "--sensor-noise", "nan"), "--sensor-noise"),
    ((*NAV_OUT, "--sensor-noise", "-1"), "--sensor-noise"),
    ((*NAV_OUT, "--start", "nan,0,0"), "--start"),
    ((*NAV_OUT, "--start", "1,2"), "--start"),
    ((*NAV_OUT, "--goal", "inf,0"), "--goal"),
    ((*NAV_OUT, "--start", "-200,-0.5,0"), "start pose"),  # a negative pose reaches the check
    ((*MANIP, "--physics-rate", "nan"), "physics rate"),
    ((*MANIP, "--rate", "0"), "rate"),
    ((*MANIP, "--max-seconds", "-1"), "--max-seconds"),
    ((*RUN, "--steps", "0"), "--steps"),
    ((*DIAGRAM, "--timeout-factor", "nan"), "--timeout-factor"),
    ((*DIAGRAM, "--timeout-factor", "-1"), "--timeout-factor"),
    ((*FUSION, "--particles", "0"), "--particles"),
    ((*FUSION, "--particles", "-4"), "--particles"),
    ((*FUSION, "--coverage-margin", "200"), "--coverage-margin"),
    ((*REC, "--window", "1"), "--window"),
    ((*RECOGNIZE, "--window", "0"), "--window"),
    ((*RECOGNIZE, "--hits", "100"), "--hits"),
    ((*RECOGNIZE, "--max-pause", "nan"), "--max-pause"),
    ((*RECOGNIZE, "--max-pause", "-1"), "--max-pause"),
    ((*EXP, "--runs", "0"), "--runs"),
    ((*EXP, "--particles", "-1"), "--particles"),
    ((*EXP, "--coverage-margin", "nan"), "--coverage-margin"),
    ((*DEMO, "--runs", "0"), "--runs"),
    ((*DEMO, "--steps", "0"), "--steps"),
    ((*PROGRAM, "--max-seconds", "nan"), "--max-seconds"),
    ((*FEEDBACK, "--penalty", "nan"), "penalty"),
    ((*FEEDBACK, "--reward", "-1"), "reward"),
    ((*SEGMENT, "--penalty", "nan"), "--penalty"),
    ((*MATCH, "--ratio", "2"), "--ratio"),
    ((*MATCH, "--min-inliers", "2"), "--min-inliers"),
    # unknown names
    (("record", "nav", "--world", "moon", "--teacher", "center", "--out", "good.parquet"), "moon"),
    ((*NAV[:4], "--teacher", "keep-up", "--out", "good.parquet"), "keep-up"),
    (("record", "manip", "--task", "laundry", "--out", "good.parquet"), "laundry"),
    ((*FUSION, "--primitives", "teleport"), "teleport"),
    ((*FUSION, "--primitives", ","), "--primitives"),
    ((*FUSION, "--method", "magic"), "--method"),
    ((*REC, "--svm", "quantum"), "--svm"),
    (("experiment", "scenario9", "--out", "exp"), "scenario9"),
    (("experiment", "status-check", "--fixture", "window", "--out", "exp"), "--fixture"),
    ((*PROGRAM, "--planner", "oracle"), "oracle"),
    # conflicting options
    ((*NAV_OUT, "--start", "2,5,0", "--random-start"), "--random-start"),
    (("learn", "recognizer", "--base", "door.model", "--out", "good.model"), "--add"),
    (("learn", "recognizer", "--out", "good.model"), "demonstration"),
    (("experiment", "recognition", "--seed", "0,1", "--out", "exp"), "--seed"),
    (("experiment", "sort", "--particles", "5", "--out", "exp"), "--particles"),
    (("show", "door.parquet", "--out", "good.png", "--map", "t-junction"), "--map"),
    (("demo", "--out", "dd", "--map", "nowhere.yaml"), "--map"),
    # outputs of the wrong kind or in the wrong place, with good outputs beside them
    ((*NAV, "--out", "good.json"), "--out"),
    ((*FUSION, "--report", "good.png"), "--report"),
    ((*RECOGNIZE, "--diagram", "good.json"), "--diagram"),
    ((*RECOGNIZE, "--diagram", "left.parquet/d.xml"), "--diagram"),
    (("show", "left.parquet", "--out", "good.xml"), "--out"),
    (("experiment", "scenario1", "--out", "good.json"), "--out"),
    (("demo", "--out", "good.json"), "--out"),
]


def _snapshot(folder):
    return {
        str(p.relative_to(folder)): p.read_bytes() if p.is_file() else None
        for p in sorted(folder.rglob("*"))
    }


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    """Good inputs of every kind, made once: demonstrations, a policy, a model, a diagram,
    a program with its database, two pictures."""
    import numpy as np
    from PIL import Image

    import repertoire as rp

    folder = tmp_path_factory.mktemp("inputs")
    left = rp.record_nav("two-corridors", "keep-left", steps=200, seed=1).demonstration
    left.write(folder / "left.parquet")
    rp.learn_fusion([left], n_particles=50).save(folder / "left.json")
    door = rp.record_manip("door", seed=1, max_seconds=20.0).demonstration
    door.write(folder / "door.parquet")
    model = rp.learn_recognizer([door], svm="linear")
    model.save(folder / "door.model")
    rp.recognize(model.model, door).write_diagram(folder / "door.xml")
    for name in ("pour.xml", "kitchen.xml"):
        shutil.copy(EXAMPLES / name, folder / name)
    rng = np.random.default_rng(0)
    for name in ("a.png", "b.png"):
        Image.fromarray(rng.integers(0, 255, (48, 64, 3), dtype=np.uint8)).save(folder / name)
    for name in ("good.json", "good.png", "good.xml", "good.parquet", "good.model"):
        (folder / name).write_text(f"a good {name} made earlier")
    return folder


@pytest.mark.parametrize("args, needle", CASES, ids=[" ".join(a) for a, _ in CASES])
def test_a_malformed_parameter_is_one_line_and_touches_nothing(cli, tmp_path, inputs, args, needle):
    work = tmp_path / "work"
    shutil.copytree(inputs, work)
    before = _snapshot(work)
    result = cli(*args, cwd=work)
    assert result.code == 2, (result.out, result.err)
    lines = result.err.strip().splitlines()
    assert len(lines) == 1, result.err
    assert "Traceback" not in result.err
    assert needle in lines[0], lines[0]
    assert _snapshot(work) == before  # no new file, no temp file, every old one as it was


def test_warnings_before_the_error_are_not_printed(cli, tmp_path):
    """A foreign Parquet file warns (no repertoire metadata), then fails: one line only."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    pq.write_table(pa.table({"t": [0.0, 0.1, 0.2]}), tmp_path / "foreign.parquet")
    result = cli("learn", "fusion", "foreign.parquet", "--out", "p.json")
    assert result.code == 2
    lines = result.err.strip().splitlines()
    assert len(lines) == 1, result.err
    assert lines[0].startswith("repertoire: error:") and "foreign.parquet" in lines[0]
    assert "WARNING" not in result.err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["foreign.parquet"]


def test_a_succeeding_command_still_prints_its_warnings(cli, tmp_path, inputs):
    """Warnings held while a command runs are printed once it has succeeded."""
    result = cli("learn", "fusion", inputs / "left.parquet", "--out", "p.json", "--particles", "50")
    assert result.code == 0, result.err
    assert "WARNING" in result.err and "repertoire: error" not in result.err


def test_negative_coordinates_need_no_equals_sign(cli, tmp_path):
    """``--start -2,-0.5,0`` (a ROS map with a negative origin) is a value, not an option."""
    from PIL import Image

    Image.new("L", (200, 200), 254).save(tmp_path / "m.pgm")
    (tmp_path / "m.yaml").write_text(
        "image: m.pgm\nresolution: 0.05\norigin: [-5.0, -5.0, 0.0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
    )
    result = cli(
        "record", "nav", "--world", "m.yaml", "--teacher", "center", "--steps", "5",
        "--start", "-2,-0.5,0", "--goal", "-1.5,-3", "--out", "d.parquet",
    )  # fmt: skip
    assert result.code == 0, result.err
    assert (tmp_path / "d.parquet").is_file()
