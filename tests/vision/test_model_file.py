"""Object model files: a learned model survives save and load, and bad files are refused.

The model is learned from a differencing segmentation of a scikit-image photograph (astronaut
on rocket); after a round trip it must find the object exactly as before.
"""

import io
import json

import numpy as np
import pytest

from repertoire.errors import ModelError, ParameterError
from repertoire.vision.features import ObjectModel, learn_model, match, similarity_to
from repertoire.vision.histograms import cooccurrence_histogram
from repertoire.vision.model_file import (
    FORMAT,
    VERSION,
    load_model,
    model_from_segmentation,
    save_model,
)
from repertoire.vision.segmentation import segment_object

SIZE = (150, 120)


@pytest.fixture
def learned(scene):
    back, shot, truth = scene("rocket", "astronaut", size=SIZE)
    return model_from_segmentation(back, shot), shot, truth


def test_model_from_segmentation_keeps_what_similarity_and_reports_need(learned, scene):
    model, shot, truth = learned
    back, _, _ = scene("rocket", "astronaut", size=SIZE)
    seg = segment_object(back, shot)
    assert model.threshold == seg.theta
    np.testing.assert_array_equal(model.scores, seg.scores)
    np.testing.assert_array_equal(model.thetas, seg.thetas)
    assert model.bbox == seg.bbox and model.image_size == (320, 240)
    x0, y0, x1, y1 = model.bbox
    np.testing.assert_array_equal(model.crop_mask, seg.mask[y0:y1, x0:x1])
    np.testing.assert_array_equal(model.crop[model.crop_mask], shot[y0:y1, x0:x1][model.crop_mask])
    assert model.pixels == seg.mask.sum()
    np.testing.assert_allclose(model.histogram, cooccurrence_histogram(model.crop, model.crop_mask))
    ys, xs = np.nonzero(truth)
    np.testing.assert_allclose(model.centre, [xs.mean(), ys.mean()], atol=1.5)


def test_round_trip_keeps_every_field_and_the_match(learned, tmp_path, scene):
    model, _, _ = learned
    path = save_model(model, tmp_path / "astronaut.model")
    assert path == tmp_path / "astronaut.model"
    assert [p.name for p in tmp_path.iterdir()] == ["astronaut.model"]  # no temporary left
    loaded = load_model(path)
    for name in ("points", "descriptors", "crop", "crop_mask", "histogram", "thetas", "scores"):
        np.testing.assert_array_equal(getattr(loaded, name), getattr(model, name), err_msg=name)
        assert getattr(loaded, name).dtype == getattr(model, name).dtype, name
    assert loaded.bbox == model.bbox and loaded.image_size == model.image_size
    assert loaded.threshold == model.threshold
    assert (loaded.histogram_radius, loaded.histogram_levels) == (2, 4)
    _, new_view, _ = scene("retina", "astronaut", size=SIZE, at=(180, 120), angle=10.0, seed=3)
    before, after = match(model, new_view), match(loaded, new_view)
    assert after.found and after.inliers == before.inliers
    np.testing.assert_allclose(after.homography, before.homography)


def test_the_file_is_an_npz_led_by_a_json_header(learned, tmp_path):
    model, _, _ = learned
    path = save_model(model, tmp_path / "o.model")
    with np.load(path, allow_pickle=False) as archive:
        assert archive.files[0] == "header"
        header = json.loads(archive["header"].tobytes())
    assert header["format"] == FORMAT and header["version"] == VERSION == 1
    assert header["keypoints"] == len(model) and header["threshold"] == model.threshold
    assert header["bbox"] == list(model.bbox) and header["image_size"] == [320, 240]


def test_a_bare_model_of_points_and_descriptors_round_trips(learned, tmp_path):
    model, _, _ = learned
    bare = ObjectModel(model.points, model.descriptors)
    loaded = load_model(save_model(bare, tmp_path / "bare.model"))
    np.testing.assert_array_equal(loaded.descriptors, model.descriptors)
    assert loaded.crop is None and loaded.histogram is None and loaded.threshold is None
    np.testing.assert_allclose(loaded.centre, model.points.mean(axis=0), rtol=1e-6)


def test_a_model_learned_from_an_image_and_mask_has_no_curve(scene):
    _, shot, truth = scene("rocket", "astronaut", size=SIZE)
    model = learn_model(shot, truth)
    assert model.threshold is None and model.scores is None
    assert model.crop_mask.sum() == truth.sum()


def _rewrite(path, tmp_path, change):
    """A copy of the model file whose arrays (header decoded) went through ``change``."""
    with np.load(path, allow_pickle=False) as archive:
        arrays = {name: archive[name] for name in archive.files}
    header = json.loads(arrays["header"].tobytes())
    change(header, arrays)
    arrays["header"] = np.frombuffer(json.dumps(header).encode(), np.uint8)
    buffer = io.BytesIO()
    np.savez(buffer, **arrays)
    out = tmp_path / "changed.model"
    out.write_bytes(buffer.getvalue())
    return out


def _version(header, arrays):
    header["version"] = 2


def _descriptors(header, arrays):
    arrays["descriptors"] = arrays["descriptors"][:, :64].copy()


def _points_dtype(header, arrays):
    arrays["points"] = arrays["points"].astype(np.float64)


def _count(header, arrays):
    header["keypoints"] += 1


def _mask(header, arrays):
    arrays["crop_mask"] = arrays["crop_mask"][:-1]


def _histogram(header, arrays):
    arrays["histogram"] = np.zeros((8, 8))


def _format(header, arrays):
    header["format"] = "someone.else"


@pytest.mark.parametrize(
    "change, needle",
    [
        (_version, "version 2, this software reads version 1"),
        (_descriptors, "'descriptors' is float32 (122, 64), expected float32 (122, 128)"),
        (_points_dtype, "'points' is float64"),
        (_count, "keypoints"),
        (_mask, "'crop_mask'"),
        (_histogram, "'histogram'"),
        (_format, "not an object model"),
    ],
)
def test_damaged_or_foreign_models_are_refused(learned, tmp_path, change, needle):
    model, _, _ = learned
    assert len(model) == 122  # the needle above names this count
    path = _rewrite(save_model(model, tmp_path / "o.model"), tmp_path, change)
    with pytest.raises(ModelError, match="learn-object") as err:
        load_model(path)
    assert needle in str(err.value) and "\n" not in str(err.value)


def test_files_that_are_not_models_are_refused(learned, tmp_path):
    model, _, _ = learned
    good = save_model(model, tmp_path / "o.model").read_bytes()
    cases = {
        "text.model": (b"just some text\n", "is not an object model file"),
        "half.model": (good[: len(good) // 2], "truncated or corrupt"),
        "empty.model": (b"", "is not an object model file"),
    }
    for name, (data, needle) in cases.items():
        (tmp_path / name).write_bytes(data)
        with pytest.raises(ModelError, match=needle):
            load_model(tmp_path / name)
    other = io.BytesIO()
    np.savez(other, weights=np.zeros(3))
    (tmp_path / "other.model").write_bytes(other.getvalue())
    with pytest.raises(ModelError, match="not an object model"):
        load_model(tmp_path / "other.model")
    pickled = io.BytesIO()
    np.savez(pickled, header=np.array([{"format": FORMAT}], dtype=object))
    (tmp_path / "pickled.model").write_bytes(pickled.getvalue())
    with pytest.raises(ModelError, match="pickled"):
        load_model(tmp_path / "pickled.model")


def test_a_missing_model_names_the_command_that_makes_it(tmp_path):
    with pytest.raises(ModelError, match="no object model at .*cup.model.*learn-object"):
        load_model(tmp_path / "cup.model")
    with pytest.raises(ModelError, match="folder"):
        load_model(tmp_path)


def test_model_from_segmentation_passes_bad_input_on(scene):
    back, shot, _ = scene("rocket", "astronaut", size=SIZE)
    with pytest.raises(ParameterError, match="empty segmentation"):
        model_from_segmentation(back, back)
    with pytest.raises(ParameterError, match="same size"):
        model_from_segmentation(back, shot[:-1])
    with pytest.raises(ParameterError, match="too few keypoints"):
        model_from_segmentation(back, shot, min_keypoints=10_000)


def test_similarity_to_compares_the_object_with_the_matched_region(learned, tmp_path, scene):
    model = load_model(save_model(learned[0], tmp_path / "o.model"))
    _, same, _ = scene("retina", "astronaut", size=SIZE, at=(180, 120), angle=10.0, seed=3)
    _, other, _ = scene("rocket", "hubble_deep_field", size=SIZE, seed=5)
    found = match(model, same)
    region = similarity_to(model, same, found.homography)  # measured 0.97
    whole = similarity_to(model, same)  # the retina background dilutes it: measured 0.3
    assert region > 0.8 and region > whole
    assert similarity_to(model, other) < 0.5  # measured 0.24
    squash = np.array([[1e-3, 0, 160], [0, 1e-3, 120], [0, 0, 1.0]])  # the object to a pixel
    assert similarity_to(model, same, squash) == whole
    with pytest.raises(ParameterError, match="no object image"):
        similarity_to(ObjectModel(model.points, model.descriptors), same)
