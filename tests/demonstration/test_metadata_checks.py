"""Demonstration files whose metadata or columns are not what they claim: one error each.

Issue 17, classes 5 (metadata JSON nested too deep, integers over 4,300 digits), 8 (metadata
that is a list or a string, targets without ``y``, a ``kind`` the columns contradict, columns
of the wrong type), 11 (a folder or a FIFO as the file) and 13 (``active.*`` of "yes"/"no"
strings read as all true).
"""

import json
import os
import threading

import pyarrow as pa
import pyarrow.parquet as pq
import pytest

import repertoire as rp
from repertoire.demonstration.dataset import METADATA_KEY, Demonstration
from repertoire.errors import DemonstrationError
from repertoire.validation import MAX_JSON_DEPTH


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    """The table and metadata of a 20-step navigation demonstration."""
    path = rp.record_nav("t-junction", "keep-right", steps=20, seed=1).demonstration.write(
        tmp_path_factory.mktemp("nav") / "nav.parquet"
    )
    table = pq.read_table(path)
    return table, json.loads(table.schema.metadata[METADATA_KEY])


def _write(tmp_path, table, meta, name="d.parquet"):
    raw = None if meta is None else (meta if isinstance(meta, bytes) else json.dumps(meta).encode())
    path = tmp_path / name
    pq.write_table(
        table.replace_schema_metadata(None if raw is None else {METADATA_KEY: raw}), path
    )
    return path


def _column(table, name, values):
    return table.set_column(table.schema.get_field_index(name), name, pa.array(values))


def _refused(path, *needles):
    with pytest.raises(DemonstrationError) as caught:
        Demonstration.read(path)
    message = str(caught.value)
    assert "\n" not in message and len(message) < 500, message
    for needle in needles:
        assert needle in message, message
    return message


@pytest.mark.parametrize("meta", [[1, 2], "hello", 3])
def test_metadata_that_is_not_an_object(tmp_path, recorded, meta):
    _refused(_write(tmp_path, recorded[0], meta), "not a JSON object")


def test_targets_without_y(tmp_path, recorded):
    table, meta = recorded
    meta = {**meta, "targets": [{"x": 1.0, "color": "green"}]}
    _refused(_write(tmp_path, table, meta), "targets[0]", "'y'", "re-record")


@pytest.mark.parametrize(
    "key, value, needle",
    [
        ("targets", "abc", "targets must be a list"),
        ("targets", [{"x": "1", "y": 2.0}], "targets[0].x"),
        ("rate", "fast", "rate must be a positive"),
        ("rate", -10, "rate must be a positive"),
        ("rate", float("nan"), "rate must be a positive finite"),
        ("primitives", "avoid", "primitives must be a list"),
        ("primitives", [{"params": {}}], "primitives[0]"),
        ("sensors", [1], "sensors must be an object"),
        ("sensors", {"laser": {"angles": "wide"}}, "sensors.laser.angles"),
        ("final_pose", [1.0, 2.0], "final_pose must be a list of 3"),
        ("kind", [1], "kind must be a string"),
        ("kind", "submarine", "kind must be one of nav, manip"),
        ("seed", "one", "seed must be an integer"),
    ],
)
def test_metadata_values_of_the_wrong_type(tmp_path, recorded, key, value, needle):
    table, meta = recorded
    _refused(_write(tmp_path, table, {**meta, key: value}), needle)


def test_a_kind_that_contradicts_the_columns(tmp_path, recorded):
    table, meta = recorded
    _refused(_write(tmp_path, table, {**meta, "kind": "manip"}), "kind 'manip'", "navigation")


def test_metadata_nested_too_deep(tmp_path, recorded):
    raw = b'{"kind": "nav", "x": ' + b"[" * 50_000 + b"]" * 50_000 + b"}"
    _refused(_write(tmp_path, recorded[0], raw), "metadata", f"at most {MAX_JSON_DEPTH}")


def test_metadata_with_a_5000_digit_integer(tmp_path, recorded):
    raw = b'{"kind": "nav", "rate": ' + b"9" * 5000 + b"}"
    message = _refused(_write(tmp_path, recorded[0], raw), "5000 digits")
    assert "99999999999" not in message


def test_pose_x_stored_as_strings(tmp_path, recorded):
    table, meta = recorded
    table = _column(table, "pose.x", [str(i) for i in range(table.num_rows)])
    _refused(_write(tmp_path, table, meta), "pose.x", "string", "float64")


@pytest.mark.parametrize("with_meta", [True, False])
def test_active_yes_no_strings_are_refused_not_read_as_true(tmp_path, recorded, with_meta):
    table, meta = recorded
    table = _column(table, "active.avoid", ["yes", "no"] * (table.num_rows // 2))
    _refused(_write(tmp_path, table, meta if with_meta else None), "active.avoid", "bool")


def test_active_as_floats_is_refused(tmp_path, recorded):
    table, meta = recorded
    table = _column(table, "active.avoid", [0.5] * table.num_rows)
    _refused(_write(tmp_path, table, meta), "active.avoid", "bool")


def test_a_valid_file_still_reads(tmp_path, recorded):
    table, meta = recorded
    assert len(Demonstration.read(_write(tmp_path, table, meta))) == table.num_rows


def test_a_folder_is_called_a_folder(tmp_path):
    message = _refused(tmp_path, "is a folder")
    assert "does not exist" not in message


def test_a_fifo_does_not_hang(tmp_path):
    fifo = tmp_path / "d.parquet"
    os.mkfifo(fifo)
    done = []
    worker = threading.Thread(target=lambda: done.append(_refused(fifo, "FIFO")), daemon=True)
    worker.start()
    worker.join(10)
    assert done, "reading a FIFO as a demonstration hung"


def test_dev_zero():
    _refused("/dev/zero", "a device")
