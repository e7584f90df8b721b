"""OBJECT_RECOGNITION: a SIFT model learned from a segmentation is found again in new scenes.

Object A (astronaut) is learned from a differencing segmentation of a rocket-background scene,
then looked for in new scenes where it is shifted, rotated and scaled, on both backgrounds
(rocket and retina), and in scenes holding object B (hubble_deep_field) instead.
"""

import cv2
import numpy as np
import pytest

from repertoire.errors import ParameterError
from repertoire.vision.features import DEFAULT_MIN_INLIERS, learn_model, match
from repertoire.vision.segmentation import segment_object

SIZE = (150, 120)
LEARN_AT = (150, 110)  # the scene fixture's default position


@pytest.fixture
def model_a(scene):
    back, shot, _ = scene("rocket", "astronaut", size=SIZE)
    return learn_model(segment_object(back, shot))


def true_map(at, angle, scale):
    """The 3x3 transform from the learning frame's pixels to the new scene's pixels."""

    def placement(at, angle, scale):
        m = cv2.getRotationMatrix2D((SIZE[0] / 2, SIZE[1] / 2), angle, scale)
        m[:, 2] += np.array(at) - np.array(SIZE) / 2
        return np.vstack([m, [0, 0, 1]])

    return placement(at, angle, scale) @ np.linalg.inv(placement(LEARN_AT, 0.0, 1.0))


def test_model_has_enough_keypoints(model_a):
    assert len(model_a) >= 10  # measured 118
    assert model_a.points.shape == (len(model_a), 2) and model_a.points.dtype == np.float32
    assert model_a.descriptors.shape == (len(model_a), 128)
    assert model_a.descriptors.dtype == np.float32


CASES = [
    ((150, 110), 0.0, 1.0),
    ((100, 90), 15.0, 0.85),
    ((210, 130), -15.0, 1.15),
    ((180, 120), 10.0, 1.0),
]


@pytest.mark.parametrize("bg", ["rocket", "retina"])
@pytest.mark.parametrize("at, angle, scale", CASES)
def test_object_is_found_shifted_rotated_and_scaled(bg, at, angle, scale, model_a, scene):
    _, shot, _ = scene(bg, "astronaut", size=SIZE, at=at, angle=angle, scale=scale, seed=3)
    result = match(model_a, shot)
    assert result.found
    assert result.inliers >= DEFAULT_MIN_INLIERS  # measured 52..76
    assert result.matches >= result.inliers
    # the homography puts the model's points where the object really is
    points = model_a.points[None].astype(np.float64)
    expected = cv2.perspectiveTransform(points, true_map(at, angle, scale))[0]
    mapped = cv2.perspectiveTransform(points, result.homography)[0]
    error = np.linalg.norm(mapped - expected, axis=1)
    assert np.median(error) < 1.0  # measured 0.04..0.2 px
    assert error.max() < 3.0  # measured below 0.9 px


@pytest.mark.parametrize("bg", ["rocket", "retina"])
def test_other_object_is_not_found(bg, model_a, scene):
    _, shot, _ = scene(bg, "hubble_deep_field", size=SIZE, seed=5)
    result = match(model_a, shot)
    assert not result.found
    assert result.inliers == 0  # measured 0


def test_flat_image_gives_no_match(model_a):
    grey = np.full((240, 320, 3), 128, np.uint8)
    result = match(model_a, grey)
    assert not result.found and result.inliers == 0 and result.homography is None


def test_bad_inputs_raise_parameter_error(model_a, scene):
    _, shot, mask = scene("rocket", "astronaut", size=SIZE)
    with pytest.raises(ParameterError, match="uint8"):
        learn_model(shot.astype(np.float32), mask)
    with pytest.raises(ParameterError, match="shape"):
        learn_model(shot[..., 0], mask)
    with pytest.raises(ParameterError, match="too few keypoints"):
        learn_model(np.full((120, 150, 3), 128, np.uint8))
    with pytest.raises(ParameterError, match="too few keypoints"):
        learn_model(shot, np.zeros(mask.shape, bool))  # a mask that holds nothing
    with pytest.raises(ParameterError, match="must have the image's size"):
        learn_model(shot, mask[:-1])
    with pytest.raises(ParameterError, match="uint8"):
        match(model_a, shot.astype(float))
    with pytest.raises(ParameterError, match="shape"):
        match(model_a, shot[..., :2])
    with pytest.raises(ParameterError, match="numpy array"):
        match(model_a, shot.tolist())
    with pytest.raises(ParameterError, match="ratio") as err:
        match(model_a, shot, ratio=1.0)
    assert err.value.param == "ratio"
    with pytest.raises(ParameterError, match="min_inliers") as err:
        match(model_a, shot, min_inliers=3)
    assert err.value.param == "min_inliers"
