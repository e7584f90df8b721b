"""Photos as object textures: bundled scikit-image photos, the user's own files, --object."""

import cv2
import numpy as np
import pytest

from repertoire.errors import ParameterError, UnknownNameError
from repertoire.world.manipulator import photos
from repertoire.world.manipulator.photos import (
    BUNDLED,
    DEFAULT_OBJECTS,
    ObjectSpec,
    bundled_photo,
    load_photo,
    parse_object,
    texture_png,
)


def one_line(info: pytest.ExceptionInfo) -> str:
    """The error's message, checked to be one line."""
    message = str(info.value)
    assert message and "\n" not in message
    return message


@pytest.mark.parametrize("name", BUNDLED)
def test_every_bundled_photo_loads_offline_as_rgb(name):
    image = bundled_photo(name)
    assert image.ndim == 3 and image.shape[2] == 3 and image.dtype == np.uint8
    assert min(image.shape[:2]) >= 100 and image.std() > 5.0  # a photo, not a blank


def test_the_defaults_are_the_tuning_photos():
    assert DEFAULT_OBJECTS == {"rice": "coffee", "raisins": "chelsea"}
    specs = photos.default_objects()
    assert [s.name for s in specs] == ["rice", "raisins"]
    np.testing.assert_array_equal(specs[0].image, bundled_photo("coffee"))
    assert specs[0].size == (0.10, 0.07, 0.06)


def test_a_grey_photo_is_expanded_to_rgb():
    image = bundled_photo("camera")
    assert image.shape == (512, 512, 3)
    np.testing.assert_array_equal(image[..., 0], image[..., 2])


def test_load_photo_reads_png_and_jpeg_in_rgb_order(tmp_path):
    rgb = np.zeros((40, 60, 3), np.uint8)
    rgb[..., 0] = 220  # red
    for suffix in (".png", ".jpg"):
        path = tmp_path / f"red{suffix}"
        cv2.imwrite(str(path), rgb[..., ::-1])
        image = load_photo(path)
        assert image.shape == (40, 60, 3)
        assert image[..., 0].mean() > 200 and image[..., 2].mean() < 20
    grey = tmp_path / "grey.png"
    cv2.imwrite(str(grey), np.full((10, 20), 90, np.uint8))
    assert load_photo(grey).shape == (10, 20, 3)


def test_bad_photo_files_are_one_line_errors(tmp_path, monkeypatch):
    with pytest.raises(ParameterError, match="does not exist") as info:
        load_photo(tmp_path / "missing.png")
    one_line(info)
    with pytest.raises(ParameterError, match="not a file") as info:
        load_photo(tmp_path)
    one_line(info)
    text = tmp_path / "notes.png"
    text.write_text("not an image")
    with pytest.raises(ParameterError, match="not a readable image") as info:
        load_photo(text)
    one_line(info)
    empty = tmp_path / "empty.jpg"
    empty.write_bytes(b"")
    with pytest.raises(ParameterError, match="not a readable image"):
        load_photo(empty)
    big = tmp_path / "big.png"
    cv2.imwrite(str(big), np.zeros((20, 30), np.uint8))
    monkeypatch.setattr(photos, "MAX_PIXELS", 500)  # a 40-megapixel file would be slow to make
    with pytest.raises(ParameterError, match="megapixels") as info:
        load_photo(big)
    one_line(info)


def test_parse_object_takes_a_bundled_name_or_a_file(tmp_path):
    spec = parse_object("rice=coffee")
    assert spec.name == "rice" and spec.image.shape == (400, 600, 3)
    path = tmp_path / "box.png"
    cv2.imwrite(str(path), np.full((30, 50, 3), 128, np.uint8))
    assert parse_object(f"my_box2={path}").image.shape == (30, 50, 3)


@pytest.mark.parametrize(
    ("text", "error", "match"),
    [
        ("rice", ParameterError, "NAME=IMAGE"),
        ("rice=", ParameterError, "NAME=IMAGE"),
        ("Rice=coffee", ParameterError, "lower-case"),
        ("2rice=coffee", ParameterError, "lower-case"),
        ("r" * 33 + "=coffee", ParameterError, "lower-case"),
        ("rice=espresso", UnknownNameError, "chelsea"),
    ],
)
def test_bad_object_options_are_one_line_errors(text, error, match):
    with pytest.raises(error, match=match) as info:
        parse_object(text)
    one_line(info)


def test_object_spec_checks_its_photo_and_size():
    with pytest.raises(ParameterError, match="uint8 RGB"):
        ObjectSpec("rice", np.zeros((10, 10), np.uint8))
    with pytest.raises(ParameterError, match="uint8 RGB"):
        ObjectSpec("rice", np.zeros((10, 10, 3)))
    with pytest.raises(ParameterError, match="length, width, height") as info:
        ObjectSpec("rice", np.zeros((10, 10, 3), np.uint8), size=(0.1, float("nan"), 0.05))
    one_line(info)
    with pytest.raises(UnknownNameError, match="coffee"):
        bundled_photo("espresso")


def test_textures_are_small_pngs():
    png = texture_png(bundled_photo("hubble_deep_field"))  # 872 x 1000
    image = cv2.imdecode(np.frombuffer(png, np.uint8), cv2.IMREAD_COLOR)
    assert image is not None and image.shape[:2] == (223, 256)
    small = texture_png(np.zeros((20, 30, 3), np.uint8))
    image = cv2.imdecode(np.frombuffer(small, np.uint8), cv2.IMREAD_COLOR)
    assert image is not None and image.shape == (20, 30, 3)
