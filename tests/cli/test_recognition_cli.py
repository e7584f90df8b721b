"""`repertoire learn recognizer`, `recognize`, `run diagram`, and their bad input (exit 2)."""

import json

import numpy as np
import pyarrow as pa
import pytest

pytest.importorskip("mujoco")

from repertoire.demonstration.dataset import Demonstration


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    """Door and window demonstrations (two seeds each) and a model trained on them."""
    import subprocess
    import sys

    folder = tmp_path_factory.mktemp("rec")
    for task in ("door", "window"):
        for seed in (1, 2):
            subprocess.run(
                [
                    sys.executable,
                    "-m",
                    "repertoire",
                    "record",
                    "manip",
                    "--task",
                    task,
                    "--seed",
                    str(seed),
                    "--out",
                    str(folder / f"{task}{seed}.parquet"),
                ],
                check=True,
                capture_output=True,
            )
    subprocess.run(
        [
            sys.executable,
            "-m",
            "repertoire",
            "record",
            "manip",
            "--task",
            "door",
            "--seed",
            "0",
            "--out",
            str(folder / "door0.parquet"),
        ],
        check=True,
        capture_output=True,
    )
    return folder


def _one_line_failure(result, *needles):
    assert result.code == 2, (result.out, result.err)
    lines = result.err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in result.err, result.err
    for needle in needles:
        assert needle in lines[0], lines[0]


@pytest.fixture(scope="module")
def model(recorded):
    import subprocess
    import sys

    path = recorded / "rec.model"
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "repertoire",
            "learn",
            "recognizer",
            *(str(recorded / f"{t}{s}.parquet") for t in ("door", "window") for s in (1, 2)),
            "--out",
            str(path),
            "--seed",
            "0",
        ],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 0, proc.stderr
    summary = json.loads(proc.stdout.strip().splitlines()[-1])
    assert len(summary["labels"]) == 6 and summary["features"]
    return path


def test_recognize_json_and_execute_the_diagram(cli, recorded, model, tmp_path):
    xml, png = tmp_path / "door.xml", tmp_path / "door.png"
    result = cli(
        "recognize", model, recorded / "door0.parquet", "--json", "--plot", png, "--diagram", xml
    )
    assert result.code == 0, result.err
    out = json.loads(result.out.strip())
    assert out["sequence"] == [s["label"] for s in out["segments"]]
    assert out["true_sequence"] == [
        "stand-still",
        "force-following",
        "turning",
        "pulling",
        "stand-still",
    ]
    assert out["frame_accuracy_final"] > 0.8 and out["segment_edit_distance"] == 0
    assert png.is_file() and xml.is_file()
    run = cli(
        "run", "diagram", xml, "--task", "door", "--seed", "13", "--out", tmp_path / "run.parquet"
    )
    assert run.code == 0, run.err
    summary = json.loads(run.out.strip().splitlines()[-1])
    assert summary["door_angle"] > 1.0 and summary["completed"]
    assert (tmp_path / "run.parquet").is_file()


def test_add_window_to_a_door_model(cli, recorded, tmp_path):
    door = tmp_path / "door.model"
    first = cli("learn", "recognizer", recorded / "door1.parquet", "--out", door)
    assert first.code == 0, first.err
    assert "plane-move" not in json.loads(first.out)["labels"]
    both = tmp_path / "both.model"
    added = cli(
        "learn", "recognizer", "--base", door, "--add", recorded / "window1.parquet", "--out", both
    )
    assert added.code == 0, added.err
    labels = json.loads(added.out)["labels"]
    assert labels[:4] == ["stand-still", "force-following", "turning", "pulling"]
    assert {"plane-move", "moving-back"} <= set(labels)


def test_model_file_that_is_not_ours(cli, recorded, tmp_path):
    fake = tmp_path / "fake.model"
    fake.write_bytes(b"not a model at all")
    _one_line_failure(cli("recognize", fake, recorded / "door0.parquet"), "fake.model")


def test_demonstration_without_channels_the_model_needs(cli, recorded, model, tmp_path):
    bare = tmp_path / "bare.parquet"
    Demonstration.from_columns(
        {"t": np.arange(100) / 50.0, "something": np.zeros(100)}, {"kind": "manip", "rate": 50.0}
    ).write(bare)
    _one_line_failure(cli("recognize", model, bare), "'ee.x'", "missing")


def test_label_column_with_a_single_class(cli, recorded, tmp_path):
    demo = Demonstration.read(recorded / "door1.parquet")
    table = demo.table.set_column(
        demo.table.column_names.index("label"), "label", pa.array(["turning"] * len(demo))
    )
    single = tmp_path / "single.parquet"
    Demonstration(table, demo.meta).write(single)
    out = tmp_path / "x.model"
    _one_line_failure(cli("learn", "recognizer", single, "--out", out), "single")
    assert not out.exists()


def test_window_larger_than_the_demonstration(cli, recorded, model, tmp_path):
    demo = Demonstration.read(recorded / "door0.parquet")
    short = tmp_path / "short.parquet"
    Demonstration(demo.table.slice(0, 10), demo.meta).write(short)  # 10 rows, 0.2 s at 50 Hz
    _one_line_failure(cli("recognize", model, short, "--window", "0.5"), "--window", "25 samples")
    _one_line_failure(
        cli("learn", "recognizer", short, "--window", "0.5", "--out", tmp_path / "y.model"),
        "--window",
        "25 samples",
    )


def test_old_style_window_and_hits_are_refused_with_their_equivalent(cli, recorded, model):
    door = recorded / "door0.parquet"
    _one_line_failure(
        cli("recognize", model, door, "--window", "15", "--hits", "13"), "--hits 0.867"
    )
    _one_line_failure(cli("recognize", model, door, "--window", "15"), "--window 0.3")
    _one_line_failure(cli("recognize", model, door, "--hits", "1.5"), "fraction")
    _one_line_failure(
        cli("learn", "recognizer", door, "--window", "10", "--out", door.with_suffix(".model")),
        "--window",
        "in seconds",
    )


def test_window_and_hits_in_seconds_and_a_fraction(cli, recorded, model):
    door = recorded / "door0.parquet"
    result = cli("recognize", model, door, "--window", "0.3", "--hits", "0.867", "--json")
    assert result.code == 0 and json.loads(result.out)["sequence"][0] == "stand-still"


def test_run_diagram_bad_input(cli, tmp_path):
    missing = tmp_path / "none.xml"
    _one_line_failure(cli("run", "diagram", missing, "--task", "door"), "none.xml")
    from repertoire.learning.diagram import BehaviorDiagram, DiagramSegment

    xml = BehaviorDiagram([DiagramSegment("turning", 0, 1, {"duration": 1.0})], "door").to_xml(
        tmp_path / "turn.xml"
    )
    _one_line_failure(cli("run", "diagram", xml, "--task", "window"), "no door")
    _one_line_failure(cli("run", "diagram", xml, "--task", "attic"), "attic")


def test_a_parquet_file_written_by_pandas_is_recognised(cli, tmp_path):
    """A file from another tool: pandas' own Parquet writer, no repertoire metadata."""
    pd = pytest.importorskip("pandas")
    sources = {}
    for task in ("door", "window"):
        out = tmp_path / f"{task}.parquet"
        assert cli("record", "manip", "--task", task, "--seed", "0", "--out", str(out)).code == 0
        sources[task] = out
    columns = [
        "t",
        "ee.x",
        "ee.y",
        "ee.z",
        "ee.vx",
        "ee.vy",
        "ee.vz",
        "wrench.fx",
        "wrench.fy",
        "wrench.fz",
        "label",
    ]
    foreign = {}
    for task, path in sources.items():
        frame = pd.read_parquet(path)[columns]
        foreign[task] = tmp_path / f"foreign-{task}.parquet"
        frame.to_parquet(foreign[task], index=False)
    model = tmp_path / "foreign.model"
    learned = cli(
        "learn",
        "recognizer",
        str(foreign["door"]),
        str(foreign["window"]),
        "--svm",
        "linear",
        "--out",
        str(model),
    )
    assert learned.code == 0, learned.err
    result = cli("recognize", str(model), str(foreign["door"]), "--json")
    assert result.code == 0, result.err
    line = json.loads(result.out.strip().splitlines()[-1])
    assert line["sequence"][0] == "stand-still" and line["frame_accuracy_final"] > 0.7
    assert "metadata" in result.err


def test_the_diagram_decoder_is_learned_and_used_from_the_command_line(cli, recorded, tmp_path):
    demos = [recorded / f"{t}{s}.parquet" for t in ("door", "window") for s in (1, 2)]
    path = tmp_path / "decoding.model"
    few = cli("learn", "recognizer", *demos, "--out", path, "--decoder")
    _one_line_failure(few, "at least 5 (got 4)", "--decoder")
    assert not path.exists()
    learned = cli(
        "learn",
        "recognizer",
        *demos,
        recorded / "door0.parquet",
        "--out",
        path,
        "--decoder",
        "--seed",
        "0",
    )
    assert learned.code == 0, learned.err
    found = cli("recognize", path, recorded / "door0.parquet", "--decoder", "diagram", "--json")
    assert found.code == 0, found.err
    out = json.loads(found.out.strip())
    assert out["sequence"] == out["true_sequence"]
    assert out["frame_accuracy_final"] > 0.9


def test_the_diagram_decoder_of_a_model_without_one_is_refused(cli, recorded, model):
    result = cli("recognize", model, recorded / "door0.parquet", "--decoder", "diagram")
    _one_line_failure(result, "no diagram decoder", "--decoder")
