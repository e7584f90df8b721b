"""Fuzzing the map loader: mutated map YAML and images, random YAML, extreme numbers.

Property: ``OccupancyGrid.from_yaml`` returns a grid or raises a RepertoireError.
"""

import pytest
import yaml
from hypothesis import given
from hypothesis import strategies as st
from mutations import EXTREME_NUMBERS, FUZZ, JSON_VALUES, mutated_bytes, replaced_field
from valid_files import MAP_YAML, write_map

from repertoire.errors import RepertoireError
from repertoire.world.grid import OccupancyGrid

GOOD = yaml.safe_load(MAP_YAML)


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    folder = tmp_path_factory.mktemp("map")
    write_map(folder)
    return folder


def _load(path):
    try:
        grid = OccupancyGrid.from_yaml(path)
    except RepertoireError as error:
        assert "\n" not in str(error) and len(str(error)) < 1000
        return None
    assert grid.occupied.ndim == 2 and grid.resolution > 0
    return grid


@FUZZ
@given(data=st.data())
def test_mutated_yaml_text(folder, data):
    text = data.draw(mutated_bytes(MAP_YAML.encode()))
    (folder / "mutated.yaml").write_bytes(text)
    _load(folder / "mutated.yaml")


@FUZZ
@given(data=st.data())
def test_one_field_replaced(folder, data):
    doc = data.draw(replaced_field(GOOD, JSON_VALUES | EXTREME_NUMBERS | st.text(max_size=30)))
    (folder / "field.yaml").write_text(yaml.safe_dump(doc) if doc is not None else "")
    _load(folder / "field.yaml")


@FUZZ
@given(text=st.text(max_size=200))
def test_random_text(folder, text):
    (folder / "random.yaml").write_text(text)
    _load(folder / "random.yaml")


@FUZZ
@given(data=st.data())
def test_mutated_image(folder, data):
    image = (folder / "map.pgm").read_bytes()
    (folder / "bad.pgm").write_bytes(data.draw(mutated_bytes(image, max_edits=3)))
    (folder / "bad.yaml").write_text(MAP_YAML.replace("map.pgm", "bad.pgm"))
    _load(folder / "bad.yaml")


@FUZZ
@given(width=st.integers(0, 10**6), height=st.integers(0, 10**6), maxval=st.integers(0, 70000))
def test_pgm_headers_claiming_any_size(folder, width, height, maxval):
    (folder / "claim.pgm").write_bytes(f"P5\n{width} {height}\n{maxval}\n".encode() + bytes(32))
    (folder / "claim.yaml").write_text(MAP_YAML.replace("map.pgm", "claim.pgm"))
    _load(folder / "claim.yaml")
