"""OBJECT_RECOGNITION: a SIFT model of a learned object and its detection in a new image.

Model
    SIFT keypoints (OpenCV ``cv2.SIFT_create``) detected on the grey image inside the object
    mask (normally a ``Segmentation`` from LEARN_OBJECT); kept as arrays: ``points`` (N, 2)
    float32 pixel positions (x, y) and ``descriptors`` (N, 128) float32. Fewer than
    ``min_keypoints`` (default 10) keypoints is refused: such an object cannot be recognised.

Match
    Every model descriptor's two nearest scene descriptors (L2, brute force); Lowe's ratio
    test keeps a match when ``d1 < ratio * d2`` (default 0.75). With at least 4 kept matches a
    homography model -> image is fitted by RANSAC (``cv2.findHomography``, reprojection
    threshold 5 px). The object is *found* when the RANSAC inlier count is at least
    ``min_inliers`` (default ``DEFAULT_MIN_INLIERS = 12``): unrelated scenes give a handful of
    chance inliers (0 in our tests), a shifted, rotated or scaled paste of the object
    gives dozens to hundreds.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import cv2
import numpy as np

from repertoire.errors import ParameterError
from repertoire.vision.segmentation import Segmentation, check_rgb

__all__ = ["DEFAULT_MIN_INLIERS", "Match", "ObjectModel", "learn_model", "match"]

log = logging.getLogger(__name__)

DEFAULT_MIN_INLIERS = 12


@dataclass(frozen=True)
class ObjectModel:
    """SIFT keypoints of one object: positions (N, 2) float32 and descriptors (N, 128)."""

    points: np.ndarray
    descriptors: np.ndarray

    def __len__(self) -> int:
        return len(self.points)


@dataclass(frozen=True)
class Match:
    """Outcome of OBJECT_RECOGNITION: found when ``inliers >= min_inliers``.

    ``homography`` (3, 3) maps model points to image points, None when none could be fitted;
    ``matches`` counts the descriptor matches that passed the ratio test.
    """

    found: bool
    inliers: int
    homography: np.ndarray | None
    matches: int


def _sift(image: np.ndarray, mask: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
    grey = cv2.cvtColor(image, cv2.COLOR_RGB2GRAY)
    m = None if mask is None else mask.astype(np.uint8) * 255
    sift = cv2.SIFT_create()  # type: ignore[attr-defined]
    keypoints, descriptors = sift.detectAndCompute(grey, m)
    points = np.array([k.pt for k in keypoints], dtype=np.float32).reshape(-1, 2)
    if descriptors is None:
        descriptors = np.empty((0, 128), np.float32)
    return points, descriptors.astype(np.float32)


def learn_model(
    image: np.ndarray | Segmentation, mask: np.ndarray | None = None, *, min_keypoints: int = 10
) -> ObjectModel:
    """SIFT model of the object in ``image`` (RGB) within ``mask``, or of a ``Segmentation``."""
    if isinstance(image, Segmentation):
        seg = image
        image, mask = seg.object_image, seg.mask
    image = check_rgb(image)
    if mask is not None:
        mask = np.asarray(mask)
        if mask.shape != image.shape[:2]:
            raise ParameterError(f"mask {mask.shape} must have the image's size {image.shape[:2]}")
    points, descriptors = _sift(image, mask)
    if len(points) < min_keypoints:
        raise ParameterError(
            f"too few keypoints to model the object: {len(points)} < {min_keypoints}; "
            "use a larger or more textured object"
        )
    log.debug("object model with %d SIFT keypoints", len(points))
    return ObjectModel(points, descriptors)


def match(
    model: ObjectModel,
    image: np.ndarray,
    *,
    ratio: float = 0.75,
    min_inliers: int = DEFAULT_MIN_INLIERS,
    ransac_threshold: float = 5.0,
) -> Match:
    """OBJECT_RECOGNITION: look for ``model`` in the RGB ``image``."""
    check_rgb(image)
    if not 0 < ratio < 1:
        raise ParameterError(f"ratio must be in (0, 1), got {ratio}", param="ratio")
    if min_inliers < 4:
        raise ParameterError(f"min_inliers must be >= 4, got {min_inliers}", param="min_inliers")
    points, descriptors = _sift(image, None)
    if len(points) < 2:
        return Match(False, 0, None, 0)
    pairs = cv2.BFMatcher(cv2.NORM_L2).knnMatch(model.descriptors, descriptors, k=2)
    good = [p[0] for p in pairs if len(p) == 2 and p[0].distance < ratio * p[1].distance]
    if len(good) < 4:
        return Match(False, 0, None, len(good))
    src = model.points[[g.queryIdx for g in good]]
    dst = points[[g.trainIdx for g in good]]
    homography, inlier_mask = cv2.findHomography(src, dst, cv2.RANSAC, ransac_threshold)
    inliers = 0 if inlier_mask is None else int(inlier_mask.sum())
    log.debug("%d ratio-test matches, %d RANSAC inliers", len(good), inliers)
    return Match(inliers >= min_inliers, inliers, homography, len(good))
