"""IMAGE_SIMILARITY and OBJECT_SIMILARITY: colour co-occurrence histograms and intersection.

The vectorised histogram is checked against a naive per-pixel loop written from the module's
documented definition; the similarities are checked on scenes of real photographs (objects
astronaut and hubble_deep_field on backgrounds rocket and retina, from scikit-image).
"""

import numpy as np
import pytest

from repertoire.errors import ParameterError
from repertoire.vision.histograms import (
    cooccurrence_histogram,
    image_similarity,
    intersection,
    object_similarity,
    offsets,
)


def naive_histogram(image, mask=None, radius=2, levels=4):
    """The documented definition, one pixel pair at a time (no vectorisation)."""
    h, w = image.shape[:2]
    k = levels**3
    if mask is None:
        mask = np.ones((h, w), bool)

    def code(y, x):
        r, g, b = (int(c) * levels // 256 for c in image[y, x])
        return (r * levels + g) * levels + b

    hist = np.zeros((k, k))
    pixels = [(y, x) for y in range(h) for x in range(w)]
    for i, (y, x) in enumerate(pixels):
        for y2, x2 in pixels[i + 1 :]:  # unordered pairs: each counted once
            d2 = (y - y2) ** 2 + (x - x2) ** 2
            if 0 < d2 <= radius * radius and mask[y, x] and mask[y2, x2]:
                a, b = code(y, x), code(y2, x2)
                hist[a, b] += 1
                hist[b, a] += 1  # H + H^T
    return hist / hist.sum()


@pytest.mark.parametrize("radius, levels", [(1, 2), (2, 4), (3, 3)])
@pytest.mark.parametrize("masked", [False, True])
def test_histogram_equals_the_naive_definition(radius, levels, masked):
    rng = np.random.default_rng(radius * 10 + levels)
    image = rng.integers(0, 256, (9, 11, 3), dtype=np.uint8)
    mask = rng.random((9, 11)) < 0.7 if masked else None
    fast = cooccurrence_histogram(image, mask, radius=radius, levels=levels, normalise=False)
    assert fast.shape == (levels**3, levels**3)
    np.testing.assert_allclose(fast, naive_histogram(image, mask, radius, levels), atol=1e-12)


def test_a_dimmer_or_brighter_light_on_the_same_scene_is_still_the_same_image(scene):
    _, shot, _ = scene("rocket", "astronaut")
    for light in (0.7, 0.85, 1.2):
        relit = np.clip(shot * light, 0, 255).astype(np.uint8)
        assert image_similarity(shot, relit) > 0.8
        raw = intersection(
            cooccurrence_histogram(shot, normalise=False),
            cooccurrence_histogram(relit, normalise=False),
        )
        assert image_similarity(shot, relit) > raw  # what the brightness normalisation buys


def test_offsets_cover_the_half_disc():
    assert sorted(offsets(2)) == sorted([(0, 1), (0, 2), (1, -1), (1, 0), (1, 1), (2, 0)])
    assert offsets(1) == [(0, 1), (1, 0)]


def test_histogram_is_normalised_and_symmetric(scene):
    _, shot, mask = scene("rocket", "astronaut")
    for m in (None, mask):
        hist = cooccurrence_histogram(shot, m)
        assert hist.shape == (64, 64)
        assert hist.sum() == pytest.approx(1.0)
        assert (hist >= 0).all()
        np.testing.assert_array_equal(hist, hist.T)
        assert intersection(hist, hist) == pytest.approx(1.0)


@pytest.mark.parametrize("bg", ["rocket", "retina"])
def test_object_similarity_same_object_beats_different_object(bg, scene):
    _, shot_a, mask_a = scene(bg, "astronaut", seed=0)
    _, shot_a2, mask_a2 = scene(bg, "astronaut", at=(100, 90), seed=1)
    _, shot_b, mask_b = scene(bg, "hubble_deep_field", at=(100, 90), seed=1)
    same = object_similarity(shot_a, mask_a, shot_a2, mask_a2)  # measured 0.98
    different = object_similarity(shot_a, mask_a, shot_b, mask_b)  # measured 0.21
    assert same > 0.8
    assert different < 0.5
    assert same > different
    assert object_similarity(shot_a, mask_a, shot_a2, mask_a2) == same  # deterministic


@pytest.mark.parametrize("bg, other", [("rocket", "retina"), ("retina", "rocket")])
def test_image_similarity_same_scene_beats_different_scene(bg, other, scene):
    _, shot, _ = scene(bg, "astronaut", seed=0)
    _, renoised, _ = scene(bg, "astronaut", seed=7)
    _, different_scene, _ = scene(other, "astronaut", seed=7)
    same = image_similarity(shot, renoised)  # measured 0.99
    different = image_similarity(shot, different_scene)  # measured about 0.2
    assert same > 0.8
    assert different < 0.5
    assert same > different
    assert image_similarity(shot, shot) == pytest.approx(1.0)


def test_bad_inputs_raise_parameter_error(scene):
    _, shot, mask = scene("rocket", "astronaut")
    with pytest.raises(ParameterError, match="radius"):
        cooccurrence_histogram(shot, radius=0)
    with pytest.raises(ParameterError, match="radius"):
        cooccurrence_histogram(shot[:3, :3], radius=3)  # not below the image size
    for levels in (1, 17):
        with pytest.raises(ParameterError, match="levels must be in 2..16") as err:
            cooccurrence_histogram(shot, levels=levels)
        assert err.value.param == "levels"
    with pytest.raises(ParameterError, match="must have the image's size"):
        cooccurrence_histogram(shot, mask[:-1])
    with pytest.raises(ParameterError, match="must have the image's size"):
        object_similarity(shot, mask, shot, mask[:, :-1])
    with pytest.raises(ParameterError, match="uint8"):
        cooccurrence_histogram(shot.astype(float))
    with pytest.raises(ParameterError, match="shape"):
        image_similarity(shot[..., 0], shot[..., 0])
    with pytest.raises(ParameterError, match="empty segmentation"):
        cooccurrence_histogram(shot, np.zeros(shot.shape[:2], bool))
    with pytest.raises(ParameterError, match="same shape"):
        intersection(np.zeros((8, 8)), np.zeros((64, 64)))
