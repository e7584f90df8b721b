"""Map files a user might pass by mistake or malice: one MapError each, never a traceback.

Issue 17, classes 6 (the map YAML: alias bombs, huge numbers), 7 (images whose header claims
more pixels than any map) and 11 (inputs that are not regular files).
"""

import os
import struct
import threading
import zlib

import numpy as np
import pytest
from PIL import Image

from repertoire.errors import MapError
from repertoire.validation import MAX_SHOWN_CHARS, MAX_YAML_ALIASES
from repertoire.world.grid import MAX_MAP_CELLS, OccupancyGrid

GOOD = {
    "image": "m.pgm",
    "resolution": "0.05",
    "origin": "[0, 0, 0]",
    "negate": "0",
    "occupied_thresh": "0.65",
    "free_thresh": "0.196",
}


def _yaml(tmp_path, **values):
    Image.new("L", (40, 40), 254).save(tmp_path / "m.pgm")
    path = tmp_path / "m.yaml"
    path.write_text("".join(f"{k}: {v}\n" for k, v in {**GOOD, **values}.items()))
    return path


def _refused(path, *needles):
    with pytest.raises(MapError) as caught:
        OccupancyGrid.from_yaml(path)
    message = str(caught.value)
    assert "\n" not in message
    assert len(message) < 400, message
    for needle in needles:
        assert needle in message, message
    return message


def test_an_alias_bomb_is_refused_before_it_is_expanded(tmp_path):
    lines = ["a: &a [lol, lol, lol, lol, lol, lol, lol, lol, lol]"]
    for prev, name in zip("abcdefgh", "bcdefghi"):
        lines.append(f"{name}: &{name} [" + ", ".join([f"*{prev}"] * 9) + "]")
    lines.append("image: *i")
    path = tmp_path / "bomb.yaml"
    path.write_text("\n".join(lines) + "\n")
    assert path.stat().st_size < 1024
    _refused(path, "bomb.yaml", "aliases", f"at most {MAX_YAML_ALIASES}")


def test_a_few_aliases_are_still_fine(tmp_path):
    path = _yaml(tmp_path)
    path.write_text(path.read_text() + "extra: &e [1, 2]\nagain: *e\n")
    assert OccupancyGrid.from_yaml(path).shape == (40, 40)


@pytest.mark.parametrize("digits", [400, 5000])
def test_a_resolution_with_thousands_of_digits(tmp_path, digits):
    message = _refused(_yaml(tmp_path, resolution="9" * digits), "integer", f"{digits} digits")
    assert "9" * 30 not in message


def test_a_float_resolution_that_overflows_to_infinity(tmp_path):
    _refused(_yaml(tmp_path, resolution="1.0e999"), "resolution", "fix the 'resolution'")


def test_an_origin_of_huge_numbers_is_named_not_echoed(tmp_path):
    message = _refused(_yaml(tmp_path, origin="[1.0e400, 0, 0]"), "origin")
    assert len(message) < 300


def test_a_long_value_is_shortened_in_the_message(tmp_path):
    message = _refused(_yaml(tmp_path, mode="x" * 10_000), "mode")
    assert "x" * (MAX_SHOWN_CHARS + 1) not in message


def test_deeply_nested_yaml(tmp_path):
    path = tmp_path / "deep.yaml"
    path.write_text("image: " + "[" * 5000 + "]" * 5000 + "\n")
    _refused(path, "deep.yaml", "not valid YAML")


def test_a_pgm_whose_header_claims_30000_by_30000(tmp_path):
    (tmp_path / "m.pgm").write_bytes(b"P5\n30000 30000\n255\n" + bytes(64))
    path = tmp_path / "m.yaml"
    path.write_text("".join(f"{k}: {v}\n" for k, v in GOOD.items()))
    _refused(path, "m.pgm", f"at most {MAX_MAP_CELLS}")


def test_an_image_just_over_the_cell_limit_is_refused_without_decoding(tmp_path):
    side = int(np.sqrt(MAX_MAP_CELLS)) + 1
    (tmp_path / "m.pgm").write_bytes(f"P5\n{side} {side}\n255\n".encode() + bytes(64))
    path = tmp_path / "m.yaml"
    path.write_text("".join(f"{k}: {v}\n" for k, v in GOOD.items()))
    _refused(path, f"{side} x {side} pixels", "crop the map")


def _png_header(width, height):
    """A PNG signature and IHDR chunk claiming width x height gray pixels, and no data."""
    ihdr = struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)
    chunks = b""
    for kind, body in ((b"IHDR", ihdr), (b"IDAT", zlib.compress(bytes(16))), (b"IEND", b"")):
        chunks += struct.pack(">I", len(body)) + kind + body
        chunks += struct.pack(">I", zlib.crc32(kind + body))
    return b"\x89PNG\r\n\x1a\n" + chunks


def test_pillows_bomb_warning_becomes_the_one_error(tmp_path, recwarn):
    # 10000 x 10000: above Pillow's warning size, below its error size
    (tmp_path / "m.png").write_bytes(_png_header(10_000, 10_000))
    path = tmp_path / "m.yaml"
    path.write_text("".join(f"{k}: {v}\n" for k, v in {**GOOD, "image": "m.png"}.items()))
    _refused(path, "m.png", f"at most {MAX_MAP_CELLS}")
    assert not [w for w in recwarn if "DecompressionBomb" in w.category.__name__]


def test_a_folder_as_the_map_is_called_a_folder(tmp_path):
    message = _refused(tmp_path, "is a folder")
    assert "does not exist" not in message


def test_a_folder_as_the_image_is_called_a_folder(tmp_path):
    (tmp_path / "sub").mkdir()
    _refused(_yaml(tmp_path, image="sub"), "is a folder")


def test_dev_zero_as_the_map(tmp_path):
    _refused("/dev/zero", "a device", "not a regular file")


def test_a_fifo_as_the_map_does_not_hang(tmp_path):
    fifo = tmp_path / "map.yaml"
    os.mkfifo(fifo)
    done = []
    worker = threading.Thread(target=lambda: done.append(_refused(fifo, "FIFO")), daemon=True)
    worker.start()
    worker.join(10)
    assert done, "reading a FIFO as a map hung"


def test_a_fifo_as_the_image_does_not_hang(tmp_path):
    path = _yaml(tmp_path)
    (tmp_path / "m.pgm").unlink()
    os.mkfifo(tmp_path / "m.pgm")
    done = []
    worker = threading.Thread(target=lambda: done.append(_refused(path, "FIFO")), daemon=True)
    worker.start()
    worker.join(10)
    assert done, "reading a FIFO as a map image hung"
