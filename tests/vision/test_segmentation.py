"""LEARN_OBJECT: a real photograph pasted on another one is segmented by differencing.

Test images (disjoint from the tuning images named in repertoire.vision.segmentation):
objects cut from skimage.data.astronaut and hubble_deep_field, backgrounds rocket and retina,
all bundled in the scikit-image wheel (no download).
"""

import cv2
import numpy as np
import pytest

from repertoire.errors import ParameterError
from repertoire.vision.segmentation import (
    THETAS,
    segment_object,
    threshold_scores,
    threshold_scores_reference,
)


def iou(a, b):
    return (a & b).sum() / (a | b).sum()


@pytest.mark.parametrize("bg", ["rocket", "retina"])
@pytest.mark.parametrize("obj", ["astronaut", "hubble_deep_field"])
@pytest.mark.parametrize("size", [(60, 50), (150, 120)])
def test_segmentation_matches_the_true_object(bg, obj, size, scene):
    back, shot, truth = scene(bg, obj, size=size)
    seg = segment_object(back, shot)
    assert iou(seg.mask, truth) > 0.8
    assert 10 <= seg.theta <= 60  # above the noise and lighting change, below object contrast
    assert len(seg.curve) == 150 and seg.thetas[0] == 1 and seg.thetas[-1] == 150
    assert seg.scores[seg.theta - 1] == min(seg.scores)


def test_object_image_keeps_original_pixels_and_bbox(scene):
    back, shot, truth = scene("rocket", "astronaut")
    seg = segment_object(back, shot)
    assert np.array_equal(seg.object_image[seg.mask], shot[seg.mask])
    assert not seg.object_image[~seg.mask].any()
    rows, cols = np.nonzero(truth)
    x0, y0, x1, y1 = seg.bbox
    assert abs(x0 - cols.min()) <= 3 and abs(x1 - cols.max() - 1) <= 3
    assert abs(y0 - rows.min()) <= 3 and abs(y1 - rows.max() - 1) <= 3
    assert seg.crop.shape == (y1 - y0, x1 - x0, 3)


def test_vectorised_scores_equal_the_naive_loop(scene):
    back, shot, _ = scene("retina", "hubble_deep_field")
    diff = cv2.absdiff(back, shot).max(axis=2)
    np.testing.assert_allclose(threshold_scores(diff), threshold_scores_reference(diff), rtol=1e-9)
    assert len(threshold_scores(diff, THETAS)) == 150


def test_bad_inputs_raise_parameter_error(scene):
    back, shot, _ = scene("rocket", "astronaut")
    with pytest.raises(ParameterError, match="same size"):
        segment_object(back, shot[:-1])
    with pytest.raises(ParameterError, match="shape"):
        segment_object(back[..., 0], shot[..., 0])
    with pytest.raises(ParameterError, match="uint8"):
        segment_object(back.astype(float), shot.astype(float))
    with pytest.raises(ParameterError, match="empty segmentation"):
        segment_object(back, back)
    with pytest.raises(ParameterError, match="penalty"):
        segment_object(back, shot, penalty=-1)


def test_refine_mask_snaps_a_shifted_rough_mask_back_onto_the_object(scene):
    from repertoire.vision.segmentation import refine_mask

    _, shot, truth = scene("rocket", "astronaut")
    rough = np.roll(truth, (3, -4), axis=(0, 1))  # a homography a few pixels off
    refined = refine_mask(shot, rough)

    def iou(a, b):
        return (a & b).sum() / (a | b).sum()

    assert iou(refined, truth) > 0.95 > iou(rough, truth)
    assert not refine_mask(shot, np.zeros_like(truth)).any()  # nothing to refine
