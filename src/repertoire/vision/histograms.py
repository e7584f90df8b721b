"""IMAGE_SIMILARITY and OBJECT_SIMILARITY with colour co-occurrence histograms.

The paper uses Receptive Field Cooccurrence Histograms (its ref. [24]). Our reading, simpler
and deterministic: a *colour* co-occurrence histogram of uniformly quantised pixels.

Brightness
    The whole image is first scaled to a mean intensity of 128 (``normalise_brightness``), so a
    brighter or dimmer light on the same scene (the status check's door under another lamp)
    keeps its codes; hue and the relative brightness of regions are kept. Without it a 20 %
    dimmer light moves most pixels into other bins and the similarity of a scene to itself
    falls from 1 to about 0.2.

Quantisation
    Each channel is cut into ``levels`` equal bins (default 4), so a pixel gets one of
    ``K = levels**3`` colour codes ``q = (r * levels // 256) * levels**2 + ... ``.

Histogram
    ``H[a, b]`` counts the unordered pixel pairs (p, p') with ``0 < |p - p'| <= radius``
    (Euclidean, default radius 2) and codes (a, b); the matrix is made symmetric
    (``H + H^T``) and normalised to sum 1. With a mask, only pairs whose two pixels are both
    inside it count (OBJECT_SIMILARITY on a segmented object). The work is vectorised: one
    shifted slice and one ``np.bincount`` per offset in the half-disc (6 offsets for radius 2),
    none per pixel.

Similarity
    Histogram intersection ``s(H1, H2) = sum_ab min(H1[a, b], H2[a, b])`` in [0, 1]; 1 for
    identical histograms.
"""

from __future__ import annotations

import numpy as np

from repertoire.errors import ParameterError
from repertoire.vision.segmentation import check_rgb

__all__ = [
    "cooccurrence_histogram",
    "image_similarity",
    "intersection",
    "object_similarity",
    "offsets",
]


def offsets(radius: int) -> list[tuple[int, int]]:
    """Half-disc offsets (dy, dx), dy > 0 or (dy == 0 and dx > 0), with dy² + dx² <= radius²."""
    r = int(radius)
    return [
        (dy, dx)
        for dy in range(0, r + 1)
        for dx in range(-r, r + 1)
        if (dy > 0 or dx > 0) and dy * dy + dx * dx <= r * r
    ]


def normalise_brightness(image: np.ndarray, mean: float = 128.0) -> np.ndarray:
    """The image scaled so its mean intensity is ``mean``: a brighter or dimmer light on the
    same scene gives (nearly) the same pixels, hence the same codes (colours keep their hue)."""
    level = float(image.mean())
    if level < 1.0:  # black: nothing to scale
        return image
    return np.clip(image.astype(np.float32) * (mean / level), 0, 255).astype(np.uint8)


def _quantise(image: np.ndarray, levels: int) -> np.ndarray:
    q = (image.astype(np.intp) * levels) >> 8
    return (q[..., 0] * levels + q[..., 1]) * levels + q[..., 2]


def _shifted(a: np.ndarray, dy: int, dx: int) -> tuple[np.ndarray, np.ndarray]:
    h, w = a.shape[:2]
    left, right = (slice(0, w - dx), slice(dx, w)) if dx >= 0 else (slice(-dx, w), slice(0, w + dx))
    return a[0 : h - dy, left], a[dy:h, right]


def cooccurrence_histogram(
    image: np.ndarray,
    mask: np.ndarray | None = None,
    *,
    radius: int = 2,
    levels: int = 4,
    normalise: bool = True,
) -> np.ndarray:
    """Normalised symmetric (K, K) colour co-occurrence histogram, K = levels**3; with
    ``normalise`` the whole image's brightness is normalised first (``normalise_brightness``)."""
    check_rgb(image)
    if not 1 <= int(radius) < min(image.shape[:2]):
        raise ParameterError(f"radius must be >= 1 and below the image size, got {radius}")
    if not 2 <= int(levels) <= 16:
        raise ParameterError(f"levels must be in 2..16, got {levels}", param="levels")
    if mask is not None:
        mask = np.asarray(mask, dtype=bool)
        if mask.shape != image.shape[:2]:
            raise ParameterError(f"mask {mask.shape} must have the image's size {image.shape[:2]}")
    k = int(levels) ** 3
    q = _quantise(normalise_brightness(image) if normalise else image, int(levels))
    counts = np.zeros(k * k, dtype=np.float64)
    for dy, dx in offsets(radius):
        a, b = _shifted(q, dy, dx)
        codes = a * k + b
        if mask is not None:
            ma, mb = _shifted(mask, dy, dx)
            codes = codes[ma & mb]
        counts += np.bincount(codes.ravel(), minlength=k * k)
    hist = counts.reshape(k, k)
    hist = hist + hist.T
    total = hist.sum()
    if total == 0:
        raise ParameterError("empty segmentation: the mask holds no pixel pair within the radius")
    return hist / total


def intersection(h1: np.ndarray, h2: np.ndarray) -> float:
    """Histogram intersection sum(min(h1, h2)) of two normalised histograms of one shape."""
    if h1.shape != h2.shape:
        raise ParameterError(f"histograms must have the same shape, got {h1.shape}, {h2.shape}")
    return float(np.minimum(h1, h2).sum())


def image_similarity(a: np.ndarray, b: np.ndarray, *, radius: int = 2, levels: int = 4) -> float:
    """IMAGE_SIMILARITY: intersection of the co-occurrence histograms of two whole images."""
    ha = cooccurrence_histogram(a, radius=radius, levels=levels)
    return intersection(ha, cooccurrence_histogram(b, radius=radius, levels=levels))


def object_similarity(
    image_a: np.ndarray,
    mask_a: np.ndarray,
    image_b: np.ndarray,
    mask_b: np.ndarray,
    *,
    radius: int = 2,
    levels: int = 4,
) -> float:
    """OBJECT_SIMILARITY: intersection of the histograms of two masked (segmented) objects."""
    ha = cooccurrence_histogram(image_a, mask_a, radius=radius, levels=levels)
    hb = cooccurrence_histogram(image_b, mask_b, radius=radius, levels=levels)
    return intersection(ha, hb)
