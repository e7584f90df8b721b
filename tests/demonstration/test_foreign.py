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
from repertoire.demonstration.derive import WINDOW, derive_velocities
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
    learned = learn_recognizer(
        [files[0][0], files[1][0]], svm="linear", columns=partial, rate=RATE, derive=False
    )
    summary = learned.summary()
    assert set(summary["features"]) <= {
        "plane",
        "line",
        "flatness.plane",
        "flatness.line",
        "extent",
        "line-xy",  # the planar forms of the geometric features need positions only too
        "straightness-xy",
        "extent-xy",
    }
    assert "ee.vx" in summary["missing_features"]["speed-mean"]
    found = recognize(learned.model, files[0][0], columns=partial, rate=RATE, derive=False)
    assert found.diagram.sequence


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


POSE = ("ee.x", "ee.y", "ee.z", "ee.qw", "ee.qx", "ee.qy", "ee.qz")
LINEAR, ANGULAR = ("ee.vx", "ee.vy", "ee.vz"), ("ee.wx", "ee.wy", "ee.wz")


def test_velocities_derived_from_poses_match_the_logged_ones(recorded, tmp_path):
    """Poses, wrench and labels only (a kinesthetic recording): the derived velocities follow
    the simulator's measured ones. Measured on door seeds 1-2 at 50 Hz with the 0.1 s window:
    correlation 0.998 (linear) and 0.98-0.99 (angular), median absolute error 0.0003 m/s and
    0.003 rad/s; the bounds (0.002 m/s, 0.01 rad/s) leave a few times that, and 0.002 m/s stays
    under the 0.005 m/s above which the features count the tool as moving."""
    demos, _, _ = recorded
    for demo in demos:
        names = [*POSE, "wrench.fx", "wrench.fz", "label"]
        pacsv.write_csv(demo.table.select(names), tmp_path / "poses.csv")
        got = read_foreign(tmp_path / "poses.csv", {n: n for n in names}, rate=RATE)
        assert got.columns == ["t", *POSE[:3], *POSE[3:], *LINEAR, *ANGULAR, *names[-3:]]
        assert set(got.meta["derived"]) == {*LINEAR, *ANGULAR}
        assert "savgol derivative of ee.x, 0.1 s (5 samples" in got.meta["derived"]["ee.vx"]
        got.validate()
        for group, bound in ((LINEAR, 0.002), (ANGULAR, 0.01)):
            ours = np.concatenate([got.column(n) for n in group])
            logged = np.concatenate([demo.column(n) for n in group])
            assert np.corrcoef(ours, logged)[0, 1] > 0.95
            assert np.median(np.abs(ours - logged)) < bound
        # positions only: no orientation, so no angular velocity; commands, gripper never
        pacsv.write_csv(demo.table.select(["ee.x", "ee.y", "ee.z", "label"]), tmp_path / "p.csv")
        got = read_foreign(tmp_path / "p.csv", {"label": "label"}, rate=RATE)
        assert got.columns == ["t", "ee.x", "ee.y", "ee.z", *LINEAR, "label"]
        assert not any(n.startswith(("cmd.", "gripper", "ee.w")) for n in got.columns)


def test_derive_false_keeps_the_file_as_it_is(recorded, tmp_path):
    demos, _, _ = recorded
    names = [*POSE, "label"]
    pacsv.write_csv(demos[0].table.select(names), tmp_path / "poses.csv")
    got = read_foreign(tmp_path / "poses.csv", {n: n for n in names}, rate=RATE, derive=False)
    assert got.columns == ["t", *names] and "derived" not in got.meta
    # a file that has the velocities keeps them: nothing is derived over a measured channel
    got = read_foreign(recorded[1][0][0], MAPPING, rate=RATE)
    assert "derived" not in got.meta
    assert np.allclose(got.column("ee.vx"), demos[0].column("ee.vx"))


def _motion(rate, seconds=4.0):
    """A smooth reach and turn sampled at ``rate``: times, poses, and the exact velocities."""
    t = np.arange(int(seconds * rate)) / rate
    x = np.column_stack([0.2 * np.sin(1.5 * t), 0.1 * t**2 / seconds, 0.05 * np.cos(2.0 * t)])
    v = np.column_stack([0.3 * np.cos(1.5 * t), 0.2 * t / seconds, -0.1 * np.sin(2.0 * t)])
    angle, axis = 0.8 * np.sin(t), np.array([1.0, 2.0, 2.0]) / 3.0  # about a fixed axis
    q = np.column_stack([np.cos(angle / 2), np.sin(angle / 2)[:, None] * axis])
    w = (0.8 * np.cos(t))[:, None] * axis
    channels = {n: x[:, k] for k, n in enumerate(POSE[:3])}
    channels.update({n: q[:, k] for k, n in enumerate(POSE[3:])})
    return t, channels, v, w


def test_the_derivative_does_not_depend_on_the_rate():
    """The same motion at 50 and 200 Hz: the same velocities at the common instants, both
    close to the exact ones (a 0.1 s window spans 5 samples at 50 Hz, 21 at 200 Hz)."""
    derived = {}
    for rate in (50.0, 200.0):
        t, channels, v, w = _motion(rate)
        out, notes = derive_velocities(t, channels)
        assert (
            f"{WINDOW:g} s ({round(WINDOW * rate) + 1 - round(WINDOW * rate) % 2}" in notes["ee.vx"]
        )
        lin = np.column_stack([out[n] for n in LINEAR])
        ang = np.column_stack([out[n] for n in ANGULAR])
        assert np.max(np.abs(lin - v)) < 0.01 and np.max(np.abs(ang - w)) < 0.01
        derived[rate] = (lin, ang)
    for k in range(2):  # every 4th sample at 200 Hz is a sample at 50 Hz
        slow, fast = derived[50.0][k], derived[200.0][k][::4]
        assert np.max(np.abs(slow - fast)) < 0.005
    # a quaternion's sign is arbitrary: flipping some rows changes nothing
    t, channels, _, w = _motion(50.0)
    flipped = {n: np.where(np.arange(len(t)) % 7 == 3, -c, c) for n, c in channels.items()}
    flipped.update({n: channels[n] for n in POSE[:3]})
    out, _ = derive_velocities(t, flipped)
    assert np.max(np.abs(np.column_stack([out[n] for n in ANGULAR]) - w)) < 0.01


def _planar(seed, rate=400.0):
    """A person's planar motion (x, y only) at ``rate`` Hz: strokes and circles, labelled."""
    rng = np.random.default_rng(seed)
    parts, labels, start = [], [], np.zeros(2)
    for k in range(4):
        s = np.linspace(0.0, 1.0, int(rate * rng.uniform(1.5, 2.5)))
        if k % 2 == 0:
            path = start + np.column_stack([0.3 * s, 0.02 * s])
        else:
            a = 2 * np.pi * s
            path = start + 0.05 * np.column_stack([np.sin(a), 1 - np.cos(a)])
        parts.append(path)
        labels += ["stroke" if k % 2 == 0 else "circle"] * len(s)
        start = path[-1]
    xy = np.vstack(parts) + rng.normal(0.0, 1e-4, (len(labels), 2))
    return pa.table({"x": xy[:, 0], "y": xy[:, 1], "phase": labels})


def test_a_planar_file_trains_and_recognises_with_the_xy_features(tmp_path):
    mapping = {"ee.x": "x", "ee.y": "y", "label": "phase"}
    paths = []
    for seed in (1, 2, 3):
        pacsv.write_csv(_planar(seed), tmp_path / f"planar{seed}.csv")
        paths.append(tmp_path / f"planar{seed}.csv")
    demo = read_foreign(paths[0], mapping, rate=400.0)
    assert "ee.vx" in demo.columns and "ee.vz" not in demo.columns  # derived from x, y only
    learned = learn_recognizer(paths[:2], columns=mapping, rate=400.0)
    summary = learned.summary()
    assert summary["labels"] == ["stroke", "circle"]
    assert summary["missing_features"]["plane"] == ["ee.z"]  # needs z: listed, not refused
    assert any(f.endswith("-xy") or f.startswith("line-xy") for f in summary["features"])
    found = recognize(learned.model, paths[2], columns=mapping, rate=400.0)
    assert found.scores["frame_accuracy_final"] > 0.9
    assert found.diagram.sequence == ["stroke", "circle", "stroke", "circle"]
    assert "force-mean" in found.summary()["missing_features"]
