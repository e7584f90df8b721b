"""Fuzzing the demonstration reader: mutated Parquet bytes, random metadata, column types.

Property: ``Demonstration.read`` returns a demonstration or raises a RepertoireError; a
demonstration it returns can be plotted-from (its poses and votes read as numbers).
"""

import json

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from hypothesis import given
from hypothesis import strategies as st
from mutations import FUZZ, JSON_VALUES, mutated_bytes, replaced_field
from valid_files import write_nav_demonstration

from repertoire.demonstration.dataset import METADATA_KEY, Demonstration
from repertoire.errors import RepertoireError


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    folder = tmp_path_factory.mktemp("demo")
    path = write_nav_demonstration(folder)
    table = pq.read_table(path)
    return folder, path, table, json.loads(table.schema.metadata[METADATA_KEY])


def _read(path):
    try:
        demo = Demonstration.read(path)
    except RepertoireError as error:
        assert "\n" not in str(error) and len(str(error)) < 1000
        return None
    if demo.has("pose.x") and demo.meta.get("kind") == "nav":
        assert demo.poses().dtype.kind == "f"
        for name in demo.primitives:
            assert demo.active(name).dtype == bool
    float(demo.meta.get("rate", 10.0))
    return demo


def _write(folder, table, raw):
    path = folder / "fuzzed.parquet"
    metadata = None if raw is None else {METADATA_KEY: raw}
    pq.write_table(table.replace_schema_metadata(metadata), path)
    return path


@FUZZ
@given(data=st.data())
def test_one_metadata_field_replaced(recorded, data):
    folder, _, table, meta = recorded
    doc = data.draw(replaced_field(meta))
    _read(_write(folder, table, json.dumps(doc).encode()))


@FUZZ
@given(doc=JSON_VALUES)
def test_random_metadata(recorded, doc):
    folder, _, table, _ = recorded
    _read(_write(folder, table, json.dumps(doc).encode()))


@FUZZ
@given(data=st.data())
def test_mutated_metadata_bytes(recorded, data):
    folder, _, table, meta = recorded
    _read(_write(folder, table, data.draw(mutated_bytes(json.dumps(meta).encode()))))


COLUMN_VALUES = {
    "strings": lambda n: pa.array([str(i) for i in range(n)]),
    "yes/no": lambda n: pa.array(["yes", "no"] * (n // 2) + ["yes"] * (n % 2)),
    "floats": lambda n: pa.array(np.linspace(0.0, 1.0, n)),
    "nan": lambda n: pa.array(np.full(n, np.nan)),
    "ints": lambda n: pa.array(np.arange(n)),
    "bools": lambda n: pa.array(np.arange(n) % 2 == 0),
    "nulls": lambda n: pa.nulls(n),
    "lists": lambda n: pa.array([[1.0, 2.0]] * n),
    "structs": lambda n: pa.array([{"a": 1}] * n),
}


@FUZZ
@given(data=st.data())
def test_a_column_of_another_type(recorded, data):
    folder, _, table, meta = recorded
    name = data.draw(st.sampled_from(table.column_names))
    values = COLUMN_VALUES[data.draw(st.sampled_from(sorted(COLUMN_VALUES)))](table.num_rows)
    table = table.set_column(table.schema.get_field_index(name), name, values)
    with_meta = data.draw(st.booleans())
    _read(_write(folder, table, json.dumps(meta).encode() if with_meta else None))


@FUZZ
@given(data=st.data())
def test_mutated_parquet_file(recorded, data):
    folder, path, _, _ = recorded
    (folder / "mutated.parquet").write_bytes(data.draw(mutated_bytes(path.read_bytes(), 3)))
    _read(folder / "mutated.parquet")
