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

What else a model keeps (all optional, so ``ObjectModel(points, descriptors)`` still works)
    ``learn_model`` also keeps what OBJECT_SIMILARITY, VISUAL_SERVO and a report need: the
    object's ``crop`` (h, w, 3) uint8 RGB cut to its bounding box, the ``crop_mask`` (h, w)
    bool, the ``bbox`` (x0, y0, x1, y1) of the crop in the learning image, the learning
    ``image_size`` (width, height), the colour co-occurrence ``histogram`` of the masked crop
    (``histogram_radius``, ``histogram_levels``) and, when the model came from a
    ``Segmentation``, the chosen ``threshold`` with the score curve ``thetas``, ``scores``.
    ``points`` stay in the learning image's pixels; ``centre`` is the mask's centroid there.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import cv2
import numpy as np

from repertoire.errors import ParameterError
from repertoire.vision.histograms import cooccurrence_histogram, intersection
from repertoire.vision.segmentation import Segmentation, check_rgb

__all__ = ["DEFAULT_MIN_INLIERS", "Match", "ObjectModel", "learn_model", "match", "similarity_to"]

log = logging.getLogger(__name__)

DEFAULT_MIN_INLIERS = 12
# SIFT's contrast threshold, half OpenCV's 0.04: a photo box of about 110 px in the head camera
# keeps about twice the keypoints, which the box turned by 90 degrees needs (its top face is
# foreshortened the other way). Chosen on the room of seed 0 (every view found, no false
# accept, at most 4 inliers for the other object); held out, rooms 1-8 (see README).
CONTRAST_THRESHOLD = 0.02


@dataclass(frozen=True)
class ObjectModel:
    """SIFT keypoints of one object: positions (N, 2) float32 and descriptors (N, 128).

    The other fields are optional (None when unknown); see the module docstring.
    """

    points: np.ndarray
    descriptors: np.ndarray
    crop: np.ndarray | None = None
    crop_mask: np.ndarray | None = None
    bbox: tuple[int, int, int, int] | None = None
    image_size: tuple[int, int] | None = None
    histogram: np.ndarray | None = None
    histogram_radius: int = 2
    histogram_levels: int = 4
    threshold: int | None = None
    thetas: np.ndarray | None = None
    scores: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.points)

    @property
    def centre(self) -> np.ndarray:
        """(2,) float64 (x, y): the mask's centroid in the learning image, else the points' mean."""
        if self.crop_mask is not None and self.bbox is not None and self.crop_mask.any():
            ys, xs = np.nonzero(self.crop_mask)
            return np.array([xs.mean() + self.bbox[0], ys.mean() + self.bbox[1]])
        return self.points.astype(np.float64).mean(axis=0)

    @property
    def pixels(self) -> int:
        """Pixels of the object's mask (0 when the model keeps no mask)."""
        return 0 if self.crop_mask is None else int(self.crop_mask.sum())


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
    sift = cv2.SIFT_create(contrastThreshold=CONTRAST_THRESHOLD)  # type: ignore[attr-defined]
    keypoints, descriptors = sift.detectAndCompute(grey, m)
    points = np.array([k.pt for k in keypoints], dtype=np.float32).reshape(-1, 2)
    if descriptors is None:
        descriptors = np.empty((0, 128), np.float32)
    return points, descriptors.astype(np.float32)


def learn_model(
    image: np.ndarray | Segmentation, mask: np.ndarray | None = None, *, min_keypoints: int = 10
) -> ObjectModel:
    """SIFT model of the object in ``image`` (RGB) within ``mask``, or of a ``Segmentation``."""
    seg = image if isinstance(image, Segmentation) else None
    if seg is not None:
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
    full = np.ones(image.shape[:2], bool) if mask is None else mask.astype(bool)
    if not full.any():
        raise ParameterError("empty mask: it holds no pixel of the object; pass the object's mask")
    x0, y0, x1, y1 = _bbox(full)
    crop, crop_mask = image[y0:y1, x0:x1].copy(), full[y0:y1, x0:x1].copy()
    histogram = None
    if min(crop.shape[:2]) > 2:  # the histogram's radius 2 must stay below the crop's size
        histogram = cooccurrence_histogram(crop, crop_mask)
    return ObjectModel(
        points,
        descriptors,
        crop=crop,
        crop_mask=crop_mask,
        bbox=(x0, y0, x1, y1),
        image_size=(image.shape[1], image.shape[0]),
        histogram=histogram,
        threshold=None if seg is None else seg.theta,
        thetas=None if seg is None else np.asarray(seg.thetas).copy(),
        scores=None if seg is None else np.asarray(seg.scores).copy(),
    )


def _bbox(mask: np.ndarray) -> tuple[int, int, int, int]:
    rows, cols = np.flatnonzero(mask.any(axis=1)), np.flatnonzero(mask.any(axis=0))
    return int(cols[0]), int(rows[0]), int(cols[-1]) + 1, int(rows[-1]) + 1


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


def similarity_to(
    model: ObjectModel, image: np.ndarray, homography: np.ndarray | None = None
) -> float:
    """OBJECT_SIMILARITY of the model's object and ``image``: histogram intersection in [0, 1].

    With a model -> image ``homography`` (``Match.homography`` of a found object) only the
    region the model's mask maps to counts; without one, or when that region holds too few
    pixels, the whole image does. The model must keep its object image (``learn_model`` does).
    """
    check_rgb(image)
    radius, levels = model.histogram_radius, model.histogram_levels
    reference = model.histogram
    if reference is None and model.crop is not None:
        reference = cooccurrence_histogram(
            model.crop, model.crop_mask, radius=radius, levels=levels
        )
    if reference is None:
        raise ParameterError(
            "the model keeps no object image to compare; learn it with learn_model or load it "
            "from a file written by `repertoire vision learn-object`"
        )
    region = None
    if homography is not None and model.crop_mask is not None and model.bbox is not None:
        x0, y0 = model.bbox[:2]
        crop_to_image = np.asarray(homography, dtype=np.float64) @ np.array(
            [[1.0, 0.0, x0], [0.0, 1.0, y0], [0.0, 0.0, 1.0]]
        )
        h, w = image.shape[:2]
        warped = cv2.warpPerspective(
            model.crop_mask.astype(np.uint8), crop_to_image, (w, h), flags=cv2.INTER_NEAREST
        )
        if int(warped.sum()) >= 4 * radius * radius:
            region = warped.astype(bool)
    try:
        hist = cooccurrence_histogram(image, region, radius=radius, levels=levels)
    except ParameterError:  # a sliver of a region: no pixel pair within the radius
        hist = cooccurrence_histogram(image, radius=radius, levels=levels)
    return intersection(reference, hist)
