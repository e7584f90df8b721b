"""Labelled tables from other tools: a column mapping and a rate instead of our names and 't'."""

import json

import numpy as np
import pyarrow as pa
import pyarrow.csv as pacsv
import pyarrow.parquet as pq
import pytest

pytest.importorskip("mujoco")

import repertoire.world.manipulator  # noqa: F401  (before mujoco: the GL backend)
from repertoire.api import learn_recognizer, recognize, record_manip
from repertoire.demonstration.foreign import column_map, parse_column_args, read_foreign
from repertoire.errors import DemonstrationError, ParameterError

#: the channels the recogniser's features read, and the label, each renamed as another tool might
CHANNELS = [
    *(f"ee.{p}" for p in ("x", "y", "z", "qw", "qx", "qy", "qz", "vx", "vy", "vz", "wx", "wy")),
    "ee.wz",
    *(f"cmd.{p}" for p in ("vx", "vy", "vz", "wx", "wy", "wz")),
    *(f"wrench.{p}" for p in ("fx", "fy", "fz", "tx", "ty", "tz")),
    "gripper",
    "label",
]
MAPPING = {ours: "Their " + ours.replace(".", "_").upper() for ours in CHANNELS}
RATE = 50.0


def _theirs(demo):
    """The demonstration as another tool writes it: its names, no 't', no metadata."""
    table = demo.table.select(CHANNELS)
    return table.rename_columns([MAPPING[c] for c in table.column_names])


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    """Two scripted door demonstrations, and each written as a renamed CSV and Parquet."""
    folder = tmp_path_factory.mktemp("foreign")
    demos = [record_manip("door", seed=seed).demonstration for seed in (1, 2)]
    files = []
    for k, demo in enumerate(demos):
        assert demo.rate == RATE
        pacsv.write_csv(_theirs(demo), folder / f"their{k}.csv")
        pq.write_table(_theirs(demo), folder / f"their{k}.parquet")
        files.append((folder / f"their{k}.csv", folder / f"their{k}.parquet"))
    return demos, files, folder


def test_a_renamed_file_reads_as_ours(recorded):
    demos, files, _ = recorded
    for path in files[0]:
        demo = read_foreign(path, MAPPING, rate=RATE)
        assert demo.columns == ["t", *CHANNELS]
        assert np.allclose(demo.column("t"), np.arange(len(demos[0])) / RATE)
        assert np.allclose(demo.column("t"), demos[0].column("t"))
        for name in ("ee.x", "wrench.fz", "gripper"):
            assert np.allclose(demo.column(name), demos[0].column(name))
        assert demo.table.column("label").to_pylist() == demos[0].table.column("label").to_pylist()
        assert demo.rate == RATE and demo.meta["source"]["columns"]["ee.x"] == "Their EE_X"
        demo.validate()


def test_learning_from_renamed_files_gives_the_same_labels(recorded):
    demos, files, _ = recorded
    ours = learn_recognizer(demos, svm="linear").model
    theirs = learn_recognizer(
        [files[0][0], files[1][1]], svm="linear", columns=MAPPING, rate=RATE
    ).model
    assert theirs.labels_ == ours.labels_ and theirs.features_ == ours.features_
    for demo, (csv_path, parquet_path) in zip(demos, files, strict=True):
        want = recognize(ours, demo)
        for path in (csv_path, parquet_path):
            got = recognize(theirs, path, columns=MAPPING, rate=RATE)
            assert np.array_equal(got.recognition.final, want.recognition.final)
            assert got.diagram.sequence == want.diagram.sequence
            assert got.summary()["frame_accuracy_final"] == want.summary()["frame_accuracy_final"]


def test_a_mapping_file_and_our_own_names(recorded, tmp_path):
    _, files, _ = recorded
    as_yaml = tmp_path / "map.yaml"
    as_yaml.write_text("".join(f"{o}: {t}\n" for o, t in MAPPING.items()))
    as_json = tmp_path / "map.json"
    as_json.write_text(json.dumps(MAPPING))
    assert column_map(as_yaml) == MAPPING == column_map(as_json)
    demo = read_foreign(files[0][1], as_yaml, rate=RATE)
    assert demo.columns == ["t", *CHANNELS]
    # a column that already has one of our names needs no mapping; a time column is used
    table = pq.read_table(files[0][1]).rename_columns(
        ["ee.x" if c == MAPPING["ee.x"] else c for c in pq.read_table(files[0][1]).column_names]
    )
    table = table.append_column("time_s", pa.array(np.arange(table.num_rows) / 100.0))
    pq.write_table(table, tmp_path / "mixed.parquet")
    demo = read_foreign(tmp_path / "mixed.parquet", {"t": "time_s", "label": MAPPING["label"]})
    assert demo.columns == ["t", "ee.x", "label"] and demo.rate == pytest.approx(100.0)


def test_features_without_channels_are_left_out(recorded, tmp_path):
    """Positions and labels only: the geometric features train, the rest are named missing."""
    _, files, _ = recorded
    partial = {o: MAPPING[o] for o in ("ee.x", "ee.y", "ee.z", "label")}
    learned = learn_recognizer([files[0][0], files[1][0]], svm="linear", columns=partial, rate=RATE)
    summary = learned.summary()
    assert set(summary["features"]) <= {
        "plane",
        "line",
        "flatness.plane",
        "flatness.line",
        "extent",
    }
    assert "ee.vx" in summary["missing_features"]["speed-mean"]
    assert recognize(learned.model, files[0][0], columns=partial, rate=RATE).diagram.sequence


def _one_line(excinfo, *needles):
    message = str(excinfo.value)
    assert "\n" not in message
    for needle in needles:
        assert needle in message, message
    return message


def test_bad_mappings_get_one_line_errors(recorded, tmp_path):
    _, files, _ = recorded
    csv_path = files[0][0]
    with pytest.raises(DemonstrationError) as err:  # not one of our names
        read_foreign(csv_path, {"ee.position_x": "Their EE_X"}, rate=RATE)
    _one_line(err, "'ee.position_x'", "no column of a manipulator demonstration", "ee.x/y/z")
    with pytest.raises(DemonstrationError) as err:  # not one of theirs
        read_foreign(csv_path, {**MAPPING, "ee.x": "pos_x", "ee.y": "pos_y"}, rate=RATE)
    message = _one_line(err, str(csv_path), "'pos_x'", "'pos_y'", "ee.x=pos_x", "Their EE_Z")
    assert "more)" in message  # the file's 27 columns, cut
    table = pq.read_table(files[0][1])
    table = table.append_column("note", pa.array(["ok"] * table.num_rows))
    pq.write_table(table, tmp_path / "text.parquet")
    with pytest.raises(DemonstrationError) as err:  # text where a number must be
        read_foreign(tmp_path / "text.parquet", {"wrench.fx": "note"}, rate=RATE)
    _one_line(err, "text.parquet", "'note' (mapped to 'wrench.fx')", "must be a number")
    with pytest.raises(DemonstrationError) as err:  # no time and no rate
        read_foreign(csv_path, MAPPING)
    _one_line(err, str(csv_path), "no time column 't'", "--rate HZ")
    with pytest.raises(DemonstrationError) as err:  # both
        read_foreign(csv_path, {**MAPPING, "t": MAPPING["ee.x"]}, rate=RATE)
    _one_line(err, "a rate was given too")
    with pytest.raises(DemonstrationError) as err:  # a time column that goes back
        read_foreign(csv_path, {**MAPPING, "t": MAPPING["ee.x"]})
    _one_line(err, "does not increase")
    with pytest.raises(ParameterError) as err:
        read_foreign(csv_path, MAPPING, rate=-5)
    _one_line(err, "rate", "-5")
    with pytest.raises(ParameterError) as err:
        parse_column_args(["ee.x"])
    _one_line(err, "OURS=THEIRS", "'ee.x'")
    with pytest.raises(DemonstrationError) as err:  # our names neither mapped nor present
        read_foreign(csv_path, rate=RATE)
    _one_line(err, "none of our column names", "--column OURS=THEIRS")


def test_missing_and_non_finite_values(tmp_path):
    path = tmp_path / "gaps.csv"
    path.write_text("px,phase\n0.1,a\n,a\n0.3,b\n")
    with pytest.raises(DemonstrationError) as err:
        read_foreign(path, {"ee.x": "px", "label": "phase"}, rate=10)
    _one_line(err, "gaps.csv", "'px' (mapped to 'ee.x')", "1 missing values", "row 1")
    path.write_text("px,phase\n0.1,a\ninf,a\n0.3,b\n")
    with pytest.raises(DemonstrationError) as err:
        read_foreign(path, {"ee.x": "px", "label": "phase"}, rate=10)
    _one_line(err, "non-finite", "row 1")
    path.write_text("px,px,phase\n0.1,0.1,a\n")
    with pytest.raises(DemonstrationError) as err:
        read_foreign(path, {"ee.x": "px", "label": "phase"}, rate=10)
    _one_line(err, "more than one column named 'px'")
    path.write_text("px,phase\n0.1,0\n0.2,0\n0.3,1\n")  # numeric phase ids are labels too
    demo = read_foreign(path, {"ee.x": "px", "label": "phase"}, rate=10)
    assert demo.table.column("label").to_pylist() == ["0", "0", "1"]


def test_a_demonstration_object_takes_no_mapping(recorded):
    demos, _, _ = recorded
    with pytest.raises(ParameterError) as err:
        learn_recognizer(demos, columns=MAPPING)
    _one_line(err, "read_foreign")
