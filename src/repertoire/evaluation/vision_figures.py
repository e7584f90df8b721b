"""Figures of the vision primitives for reports: the threshold curve, masks, matches, roadmaps.

    >>> plot_threshold_curve(segmentation.thetas, segmentation.scores, segmentation.theta, out)
    >>> write_png(out, overlay_mask(image, segmentation.mask))
    >>> write_png(out, draw_match(model, image, match.homography))

Images are RGB uint8 arrays and are written as PNG with OpenCV (atomically); plots are
matplotlib figures saved as PNG.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import cv2
import numpy as np

GREEN = (40, 200, 60)
RED = (220, 40, 40)


def overlay_mask(
    image: np.ndarray, mask: np.ndarray, colour: tuple[int, int, int] = GREEN
) -> np.ndarray:
    """The image with the mask tinted and outlined: what the segmentation kept."""
    out = image.copy()
    m = mask.astype(bool)
    out[m] = (0.55 * out[m] + 0.45 * np.asarray(colour)).astype(np.uint8)
    contours, _ = cv2.findContours(m.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    cv2.drawContours(out, contours, -1, colour, 1)
    return out


def draw_match(
    crop: np.ndarray,
    bbox: Sequence[int],
    image: np.ndarray,
    homography: np.ndarray | None,
    found: bool,
) -> np.ndarray:
    """The learnt object (its crop, cut at ``bbox`` of the learning image) beside the image,
    with its outline carried over by the homography (green when recognised, red when not)."""
    h = max(crop.shape[0], image.shape[0])
    pad = np.zeros((h, crop.shape[1] + image.shape[1], 3), np.uint8)
    pad[: crop.shape[0], : crop.shape[1]] = crop
    pad[: image.shape[0], crop.shape[1] :] = image
    colour = GREEN if found else RED
    cv2.rectangle(pad, (0, 0), (crop.shape[1] - 1, crop.shape[0] - 1), colour, 1)
    if homography is not None:
        x0, y0, x1, y1 = (float(v) for v in bbox)
        corners = np.array([[[x0, y0]], [[x1, y0]], [[x1, y1]], [[x0, y1]]], np.float32)
        outline = cv2.perspectiveTransform(corners, homography.astype(np.float64))
        outline[:, 0, 0] += crop.shape[1]
        cv2.polylines(pad, [outline.astype(np.int32)], True, colour, 2)
    return pad


def plot_threshold_curve(
    thetas: np.ndarray,
    scores: np.ndarray,
    chosen: int,
    out: str | os.PathLike[str],
    title: str = "",
) -> Path:
    """The automatic threshold's score over theta (finite part), the chosen theta marked."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.5, 3.2))
    finite = np.isfinite(scores)
    ax.plot(thetas[finite], scores[finite], color="#333")
    ax.axvline(chosen, color="tab:green", linestyle="--", label=f"chosen theta = {chosen}")
    ax.set_xlabel("difference threshold theta")
    ax.set_ylabel("score (variance + penalty)")
    ax.set_title(title or "automatic threshold")
    ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    path = Path(out)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_roadmap(
    nodes: np.ndarray,
    drive: np.ndarray | None,
    runs: Sequence[np.ndarray],
    out: str | os.PathLike[str],
    *,
    walls: Any = None,
    title: str = "",
) -> Path:
    """The taught roadmap (nodes and links), the teaching drive and the base paths of runs."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.5, 5.0))
    for segment in walls or ():
        ax.plot(*np.asarray(segment).T, color="#999", linewidth=3)
    if drive is not None:
        ax.plot(drive[:, 0], drive[:, 1], color="#bbb", linewidth=1, label="teaching drive")
    for i, path in enumerate(runs):
        ax.plot(path[:, 0], path[:, 1], linewidth=1, alpha=0.8, label="runs" if i == 0 else None)
    ax.plot(nodes[:, 0], nodes[:, 1], "o-", color="tab:blue", markersize=4, label="roadmap")
    ax.plot(*nodes[-1], "*", color="tab:red", markersize=12, label="taught place")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(title or "MOVE_TO roadmap")
    ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    path_out = Path(out)
    fig.savefig(path_out, dpi=110)
    plt.close(fig)
    return path_out
