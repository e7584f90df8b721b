"""LEARN_OBJECT: segment a placed object by image differencing with an automatic threshold.

The robot captures the background ``B``, the person places the object and the robot captures
``I`` (paper, Sec. V-A). Both are RGB uint8 arrays of the same shape (H, W, 3).

Difference image
    ``d(p) = max_c |I_c(p) - B_c(p)|`` over the three colour channels, in 0..255. The maximum
    (not the grey-level difference) keeps objects whose colour differs from the background in
    one channel only.

Automatic threshold (the paper's "automatic adjustment of theta")
    For each ``theta`` in 1..150 the remaining pixels are ``R(theta) = {p : d(p) > theta}``,
    with ``n = |R|``, ``N = H * W`` and coordinates normalised to the image, ``u = x / W``,
    ``v = y / H`` (so the score does not depend on the resolution)::

        score(theta) = var(u | R) + var(v | R) + penalty * (1 - n / N)

    and the ``theta`` with the lowest score wins. Thresholds leaving no pixel, or more than
    ``max_fraction`` (default 0.5) of the image, score ``inf``.

    The first term is the paper's "detection variance": when differencing works, the remaining
    pixels sit in one compact area (the object); when it fails (theta too low), camera noise and
    the illumination change leave pixels scattered over the whole image (a uniform scatter
    gives 1/12 + 1/12 = 1/6). Variance alone is minimised by a very high theta that keeps a
    few pixels close together, which "are not sufficient for the object representation". The
    paper adds "a penalty that is linearly proportional to the number of pixels" for exactly
    that case, so the penalty must *fall* as the count grows: we read it as linear in the
    number of pixels that are *not* remaining, ``N - n`` (a penalty growing with ``n`` would
    favour the few-pixel case it is meant to exclude).

    Why ``max_fraction`` (our addition, not in the paper): with this score a compact region of
    area fraction ``a`` has variance about ``a / (2 pi)`` .. ``a / 6``, so its score is close to
    *linear* in ``a``. A penalty weight above 1/6 is needed to beat a tight few-pixel cluster,
    but then the all-pixels-changed frame at theta = 1 (variance 1/6, no penalty) beats the
    object; below 1/6 the cluster wins. Excluding thetas where more than half the frame
    changed (the person places one object, it does not fill the view) removes the second case;
    the weight must then stay below about 0.3, where a half-noise frame (variance ~0.15,
    penalty ``0.5 * w``) would start to win. ``DEFAULT_PENALTY = 0.25`` is the middle of the
    window that worked on the tuning scenes (objects cut from ``skimage.data.chelsea`` and
    ``coffee``, 60x50 to 170x140 px, pasted on ``stereo_motorcycle``'s left image and on
    ``immunohistochemistry``): 0.2 .. 0.3 all gave IoU >= 0.85, 0.17 and 0.4 failed on some.
    The tests use other photographs (``astronaut`` and ``hubble_deep_field`` objects on
    ``rocket`` and ``retina`` backgrounds).

    The search is vectorised: the count and coordinate sums of pixels at each difference level
    come from one ``np.bincount`` each, and reversed cumulative sums give them for every
    ``d > theta`` at once (O(N + 256) instead of O(150 N)). ``threshold_scores_reference`` is
    the naive per-theta loop, kept for tests and the benchmark.

Morphology (erode - dilate - erode)
    With disc-shaped structuring elements of radii ``r1, r2, r3`` (defaults 1, 4, 3): the
    first erosion removes isolated noise pixels, the dilation grows the object back and covers
    holes, the last erosion returns the outline to its place (``r2 = r1 + r3``), so the chain
    is an opening of radius r1 followed by a closing of radius r3. Only the *mask* is grown:
    the segmented object image takes every masked pixel from the original image ``I``, so
    covered holes get the object's own pixels, not black.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import cv2
import numpy as np

from repertoire.errors import ParameterError

__all__ = [
    "DEFAULT_MAX_FRACTION",
    "DEFAULT_PENALTY",
    "THETAS",
    "Segmentation",
    "check_rgb",
    "choose_threshold",
    "clean_mask",
    "difference_image",
    "segment_object",
    "threshold_scores",
    "threshold_scores_reference",
]

log = logging.getLogger(__name__)

DEFAULT_PENALTY = 0.25
DEFAULT_MAX_FRACTION = 0.5
THETAS = np.arange(1, 151)  # the paper's search range for theta


@dataclass(frozen=True)
class Segmentation:
    """Result of LEARN_OBJECT.

    ``mask`` (H, W) bool after morphology; ``theta`` the chosen threshold; ``thetas`` and
    ``scores`` the score curve (150 entries each); ``object_image`` (H, W, 3) uint8, the
    original image where ``mask`` is set and black elsewhere; ``bbox`` = (x0, y0, x1, y1),
    half-open, so ``image[y0:y1, x0:x1]`` is the object's box.
    """

    mask: np.ndarray
    theta: int
    thetas: np.ndarray
    scores: np.ndarray
    object_image: np.ndarray
    bbox: tuple[int, int, int, int]

    @property
    def curve(self) -> dict[int, float]:
        """The score curve as {theta: score}, for a report."""
        return {int(t): float(s) for t, s in zip(self.thetas, self.scores)}

    @property
    def crop(self) -> np.ndarray:
        """The object image cut to its bounding box."""
        x0, y0, x1, y1 = self.bbox
        return self.object_image[y0:y1, x0:x1]


def check_rgb(image: object, name: str = "image") -> np.ndarray:
    """Return ``image`` as an ndarray after checking it is RGB uint8 (H, W, 3), else raise."""
    if not isinstance(image, np.ndarray):
        raise ParameterError(f"{name} must be a numpy array, got {type(image).__name__}")
    if image.ndim != 3 or image.shape[2] != 3 or image.shape[0] < 2 or image.shape[1] < 2:
        raise ParameterError(f"{name} must have shape (H, W, 3), got {image.shape}")
    if image.dtype != np.uint8:
        raise ParameterError(f"{name} must be uint8 RGB, got dtype {image.dtype}")
    return image


def difference_image(background: np.ndarray, image: np.ndarray) -> np.ndarray:
    """Per-pixel maximum absolute channel difference (H, W) uint8 of two RGB images."""
    check_rgb(background, "background")
    check_rgb(image, "image")
    if background.shape != image.shape:
        raise ParameterError(
            f"background {background.shape} and image {image.shape} must have the same size"
        )
    return cv2.absdiff(background, image).max(axis=2)


def _check_params(penalty: float, max_fraction: float) -> None:
    if not np.isfinite(penalty) or penalty < 0:
        raise ParameterError(
            f"penalty must be a finite number >= 0, got {penalty}", param="penalty"
        )
    if not 0 < max_fraction <= 1:
        raise ParameterError(
            f"max_fraction must be in (0, 1], got {max_fraction}", param="max_fraction"
        )


def threshold_scores(
    diff: np.ndarray,
    thetas: np.ndarray = THETAS,
    *,
    penalty: float = DEFAULT_PENALTY,
    max_fraction: float = DEFAULT_MAX_FRACTION,
) -> np.ndarray:
    """Score of every threshold in ``thetas`` for the difference image ``diff`` (vectorised)."""
    _check_params(penalty, max_fraction)
    h, w = diff.shape
    levels = diff.ravel().astype(np.intp)
    ys, xs = np.indices((h, w), dtype=np.float64)
    u, v = xs.ravel() / w, ys.ravel() / h

    def above(weights: np.ndarray | None) -> np.ndarray:
        # sums over pixels with d > t for t = 0..255: reversed cumulative sum of level sums
        per_level = np.bincount(levels, weights=weights, minlength=257)
        return np.cumsum(per_level[::-1])[::-1][1:]

    n = above(None)
    su, sv, suu, svv = above(u), above(v), above(u * u), above(v * v)
    t = np.asarray(thetas, dtype=np.intp)
    n, su, sv, suu, svv = n[t], su[t], sv[t], suu[t], svv[t]
    with np.errstate(divide="ignore", invalid="ignore"):
        var = (suu - su * su / n + svv - sv * sv / n) / n
    score = np.maximum(var, 0.0) + penalty * (1.0 - n / (h * w))
    return np.where((n > 0) & (n <= max_fraction * h * w), score, np.inf)


def threshold_scores_reference(
    diff: np.ndarray,
    thetas: np.ndarray = THETAS,
    *,
    penalty: float = DEFAULT_PENALTY,
    max_fraction: float = DEFAULT_MAX_FRACTION,
) -> np.ndarray:
    """The same scores by a naive loop over theta (reference for tests and the benchmark)."""
    _check_params(penalty, max_fraction)
    h, w = diff.shape
    ys, xs = np.indices((h, w), dtype=np.float64)
    scores = []
    for theta in thetas:
        keep = diff > theta
        n = int(keep.sum())
        if n == 0 or n > max_fraction * h * w:
            scores.append(np.inf)
            continue
        var = np.var(xs[keep] / w) + np.var(ys[keep] / h)
        scores.append(var + penalty * (1.0 - n / (h * w)))
    return np.array(scores)


def choose_threshold(
    diff: np.ndarray,
    thetas: np.ndarray = THETAS,
    *,
    penalty: float = DEFAULT_PENALTY,
    max_fraction: float = DEFAULT_MAX_FRACTION,
) -> tuple[int, np.ndarray]:
    """The lowest-scoring theta (the first on ties) and the score curve."""
    scores = threshold_scores(diff, thetas, penalty=penalty, max_fraction=max_fraction)
    if not np.isfinite(scores).any():
        raise ParameterError(
            "empty segmentation: no threshold in 1..150 leaves between one pixel and "
            f"{max_fraction:.0%} of the image changed"
        )
    return int(thetas[int(np.argmin(scores))]), scores


def _disc(radius: int) -> np.ndarray:
    return cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * radius + 1, 2 * radius + 1))


def clean_mask(mask: np.ndarray, radii: tuple[int, int, int] = (1, 4, 3)) -> np.ndarray:
    """Erode (r1), dilate (r2), erode (r3) a boolean mask with disc structuring elements."""
    if len(radii) != 3 or any(int(r) < 0 for r in radii):
        raise ParameterError(f"radii must be three integers >= 0, got {radii}", param="radii")
    out: np.ndarray = mask.astype(np.uint8)
    for op, r in zip((cv2.erode, cv2.dilate, cv2.erode), radii):
        if r > 0:
            out = op(out, _disc(int(r)), borderType=cv2.BORDER_CONSTANT, borderValue=0)
    return out.astype(bool)


def _bbox(mask: np.ndarray) -> tuple[int, int, int, int]:
    rows, cols = np.flatnonzero(mask.any(axis=1)), np.flatnonzero(mask.any(axis=0))
    return int(cols[0]), int(rows[0]), int(cols[-1]) + 1, int(rows[-1]) + 1


def segment_object(
    background: np.ndarray,
    image: np.ndarray,
    *,
    penalty: float = DEFAULT_PENALTY,
    max_fraction: float = DEFAULT_MAX_FRACTION,
    thetas: np.ndarray = THETAS,
    radii: tuple[int, int, int] = (1, 4, 3),
) -> Segmentation:
    """LEARN_OBJECT: segment what was placed in ``image`` compared with ``background``."""
    diff = difference_image(background, image)
    theta, scores = choose_threshold(diff, thetas, penalty=penalty, max_fraction=max_fraction)
    mask = clean_mask(diff > theta, radii)
    if not mask.any():
        raise ParameterError(f"empty segmentation: nothing is left after morphology at {theta=}")
    log.debug("segmented %d pixels at theta=%d (score %.4f)", mask.sum(), theta, scores.min())
    object_image = np.where(mask[..., None], image, 0).astype(np.uint8)
    return Segmentation(mask, theta, np.asarray(thetas).copy(), scores, object_image, _bbox(mask))


def refine_mask(
    image: np.ndarray, mask: np.ndarray, *, margin: int = 25, iterations: int = 3
) -> np.ndarray:
    """A rough object mask snapped to the object's edges in ``image`` (OpenCV's GrabCut).

    LOCATE_OBJECT carries the learnt mask into a new view by the match's homography, which is
    exact for the textured top face and off for the sides of a turned box. GrabCut, started
    from that mask (its eroded core as sure object, a dilated ring as maybe, the rest of a box
    ``margin`` pixels around it as background), fits colour models of object and table and
    cuts along the edges between them. It works on that box only (about 35 ms at 960x720).
    """
    image = check_rgb(image)
    mask = np.asarray(mask, dtype=bool)
    if mask.shape != image.shape[:2]:
        raise ParameterError(f"mask {mask.shape} must have the image's size {image.shape[:2]}")
    ys, xs = np.nonzero(mask)
    if len(xs) < 16:
        return mask.copy()  # too small to model its colours: keep it as it is
    h, w = mask.shape
    x0, x1 = max(0, int(xs.min()) - margin), min(w, int(xs.max()) + margin + 1)
    y0, y1 = max(0, int(ys.min()) - margin), min(h, int(ys.max()) + margin + 1)
    crop = np.ascontiguousarray(image[y0:y1, x0:x1, ::-1])  # GrabCut takes BGR
    rough = mask[y0:y1, x0:x1].astype(np.uint8)
    kernel = np.ones((7, 7), np.uint8)
    labels = np.full(rough.shape, cv2.GC_BGD, np.uint8)
    labels[cv2.dilate(rough, kernel, iterations=2) > 0] = cv2.GC_PR_BGD
    labels[rough > 0] = cv2.GC_PR_FGD
    labels[cv2.erode(rough, kernel) > 0] = cv2.GC_FGD
    bgd, fgd = np.zeros((1, 65)), np.zeros((1, 65))
    try:
        cv2.grabCut(crop, labels, None, bgd, fgd, iterations, cv2.GC_INIT_WITH_MASK)  # type: ignore[call-overload]
    except cv2.error:  # a colour model with too few samples (a tiny or uniform crop)
        return mask.copy()
    out = np.zeros_like(mask)
    out[y0:y1, x0:x1] = (labels == cv2.GC_FGD) | (labels == cv2.GC_PR_FGD)
    return out
