"""The Parquet demonstration format: round trip, metadata, foreign files, bad files, and the
reader's validation against the kind's schema."""

import json

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from repertoire.demonstration.dataset import FORMAT, Demonstration, list_array, vote_columns
from repertoire.errors import DemonstrationError


def _demo(rows: int = 5) -> Demonstration:
    rng = np.random.default_rng(0)
    x, y, a = vote_columns("avoid")
    columns = {
        "t": np.arange(rows) / 10,
        "pose.x": rng.normal(size=rows),
        "pose.y": rng.normal(size=rows),
        "pose.theta": rng.uniform(-3, 3, rows),
        "cmd.v": np.full(rows, 0.4),
        "cmd.omega": rng.normal(size=rows),
        "cmd.x": np.ones(rows),
        "cmd.y": np.zeros(rows),
        x: rng.normal(size=rows),
        y: rng.normal(size=rows),
        a: rng.random(rows) > 0.5,
        "obs.laser": list_array(rng.uniform(0, 8, (rows, 181))),
        "obs.sonar": list_array(rng.uniform(0, 5, (rows, 16))),
        "obs.blobs": [[{"color": "green", "bearing": 0.1, "range": 2.0}]] + [[]] * (rows - 1),
        "collision": np.zeros(rows, dtype=bool),
    }
    return Demonstration.from_columns(columns, {"rate": 10.0, "world": "test", "seed": 3})


def test_round_trip_keeps_every_column_and_the_metadata(tmp_path):
    demo = _demo()
    path = demo.write(tmp_path / "d.parquet")
    back = Demonstration.read(path)
    assert back.columns == demo.columns
    assert back.meta["format"] == FORMAT and back.meta["seed"] == 3
    np.testing.assert_allclose(back.laser(), demo.laser(), rtol=1e-6)
    assert back.laser().shape == (5, 181) and back.sonar().shape == (5, 16)
    np.testing.assert_array_equal(back.votes("avoid"), demo.votes("avoid"))
    np.testing.assert_array_equal(back.active("avoid"), demo.active("avoid"))
    assert back.blobs()[0] == [{"color": "green", "bearing": pytest.approx(0.1), "range": 2.0}]
    assert back.primitives == ["avoid"]


def test_metadata_is_plain_json_under_the_repertoire_key(tmp_path):
    path = _demo().write(tmp_path / "d.parquet")
    meta = json.loads(pq.read_schema(path).metadata[b"repertoire"])
    assert meta["rate"] == 10.0 and meta["format"] == FORMAT


def test_write_is_atomic_no_temp_file_left(tmp_path):
    _demo().write(tmp_path / "d.parquet")
    assert [p.name for p in tmp_path.iterdir()] == ["d.parquet"]


def test_a_file_written_by_another_tool_reads_with_defaults_and_a_warning(tmp_path, caplog):
    path = tmp_path / "foreign.parquet"
    pq.write_table(pa.table({"t": [0.0, 0.1], "ee.x": [1.0, 1.1]}), path)
    demo = Demonstration.read(path)
    assert demo.rate == 10.0 and len(demo) == 2
    assert "no 'repertoire' metadata" in caplog.text


def test_missing_column_names_the_column(tmp_path):
    demo = _demo()
    with pytest.raises(DemonstrationError, match="vote.wander.x"):
        demo.votes("wander")


def test_unreadable_and_missing_files_are_one_line_errors(tmp_path):
    bad = tmp_path / "bad.parquet"
    bad.write_text("not parquet at all")
    with pytest.raises(DemonstrationError) as err:
        Demonstration.read(bad)
    assert "not a readable Parquet file" in str(err.value) and "\n" not in str(err.value)
    with pytest.raises(DemonstrationError, match="does not exist"):
        Demonstration.read(tmp_path / "nope.parquet")


def test_require_rows_and_non_finite_values_are_reported():
    demo = _demo(rows=3)
    with pytest.raises(DemonstrationError, match="3 rows"):
        demo.require_rows(10)
    broken = Demonstration.from_columns({"t": [0.0, float("nan")]}, {})
    with pytest.raises(DemonstrationError, match="'t'.*row 1"):
        broken.check_finite(["t"])


def _nav_file(tmp_path, drop=(), retype=None):
    """A navigation file as `repertoire record nav` writes it, less ``drop``, with one column
    rewritten as ``retype = (name, arrow array)``."""
    demo = _demo()
    demo.meta.update({"kind": "nav", "primitives": [{"name": "avoid", "params": {}}]})
    table = demo.table.drop_columns(list(drop))
    if retype is not None:
        name, array = retype
        table = table.set_column(table.column_names.index(name), name, array)
    path = tmp_path / "nav.parquet"
    Demonstration(table, demo.meta).write(path)
    return path


def test_a_file_written_before_the_schema_module_still_reads(tmp_path):
    path = _nav_file(tmp_path)
    assert Demonstration.read(path).primitives == ["avoid"]


@pytest.mark.parametrize("column", ["cmd.v", "pose.theta", "vote.avoid.y", "active.avoid"])
def test_a_missing_required_column_is_one_line_naming_it_and_the_fix(tmp_path, column):
    path = _nav_file(tmp_path, drop=[column])
    with pytest.raises(DemonstrationError) as err:
        Demonstration.read(path)
    message = str(err.value)
    assert f"{column!r}" in message and "re-record" in message and "\n" not in message


def test_sensor_columns_are_optional(tmp_path):
    path = _nav_file(tmp_path, drop=["obs.laser", "obs.sonar", "obs.blobs", "collision"])
    assert len(Demonstration.read(path)) == 5


def test_a_column_of_the_wrong_type_names_both_types(tmp_path):
    path = _nav_file(tmp_path, retype=("cmd.v", pa.array(["fast"] * 5)))
    with pytest.raises(DemonstrationError) as err:
        Demonstration.read(path)
    message = str(err.value)
    assert "'cmd.v'" in message and "string" in message and "float64" in message
    assert "\n" not in message


def test_compatible_types_from_other_tools_are_accepted(tmp_path):
    path = _nav_file(tmp_path, retype=("t", pa.array(np.arange(5), type=pa.int64())))
    np.testing.assert_array_equal(Demonstration.read(path).column("t"), np.arange(5))


def test_a_foreign_file_with_one_of_our_columns_mistyped_is_refused(tmp_path):
    path = tmp_path / "foreign.parquet"
    pq.write_table(pa.table({"t": [0.0, 0.1], "wrench.fz": ["a", "b"]}), path)
    with pytest.raises(DemonstrationError, match=r"'wrench\.fz'"):
        Demonstration.read(path)


def test_from_columns_gives_declared_columns_their_declared_types():
    demo = Demonstration.from_columns(
        {"t": [0, 1], "vote.avoid.x": [1, 2], "active.avoid": [1, 0], "extra": [1, 2]}, {}
    )
    types = {f.name: f.type for f in demo.table.schema}
    assert types["t"] == pa.float64() and types["vote.avoid.x"] == pa.float64()
    assert types["active.avoid"] == pa.bool_() and types["extra"] == pa.int64()


def test_vote_columns_come_from_the_nav_schema():
    assert vote_columns("wall-attract-left") == (
        "vote.wall-attract-left.x",
        "vote.wall-attract-left.y",
        "active.wall-attract-left",
    )
