"""VISUAL_SERVO: where a learned object is in the hand camera's image, and the move that fixes it.

At teach time the hand camera saw the object at some pixel and orientation (the object model's
own learning image, or a view ``find_object`` measured then); before grasping, the robot moves
the camera until the object is seen there again, so the taught grasp fits.

View
    ``find_object`` matches the model's SIFT keypoints in the image (``features.match``: ratio
    test, RANSAC homography model -> image). The model's centre (its mask's centroid) mapped
    by the homography is ``centre_px``; the homography's Jacobian ``J`` (2x2) at the centre
    gives the in-plane rotation ``angle_rad = atan2(J10 - J01, J00 + J11)`` and the scale
    ``sqrt(|det J|)``. The angle is measured in pixel coordinates, from +u (right) towards +v
    (down): a positive angle turns the object **clockwise** on screen. No object found gives
    None, not an exception.

Step (first-order image-based servoing, pinhole: metres = pixels * depth / fx)
    In the camera frame of ``repertoire.vision.camera`` (x right, y up in the image, looking
    along -z), a camera move ``dx`` shifts a static object by ``-fx * dx / depth`` pixels in u
    and ``dy`` by ``+fx * dy / depth`` in v; a turn ``dyaw`` about the camera's z axis turns
    the object by ``+dyaw`` in the angle above. So the move that takes the object towards its
    target is ``dx = gain * eu * depth / fx``, ``dy = -gain * ev * depth / fx`` and
    ``dyaw = -gain * e_angle``, with ``e = view - target`` (angle error wrapped to (-pi, pi]).
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np

from repertoire.errors import ParameterError
from repertoire.vision.features import DEFAULT_MIN_INLIERS, ObjectModel, match

__all__ = ["ObjectView", "find_object", "servo_step", "teach_view", "view_from_homography"]

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class ObjectView:
    """Where the object is in one image: centre (2,) pixels, in-plane angle, scale, inliers.

    ``homography`` (3, 3) maps the model's learning-image pixels to this image (identity for
    ``teach_view``).
    """

    centre_px: np.ndarray
    angle_rad: float
    scale: float
    inliers: int
    homography: np.ndarray


def _jacobian(h: np.ndarray, x: float, y: float) -> np.ndarray:
    """The 2x2 derivative of the homography's pixel map at (x, y)."""
    p = h @ np.array([x, y, 1.0])
    return (h[:2, :2] * p[2] - np.outer(p[:2], h[2, :2])) / (p[2] * p[2])


def view_from_homography(model: ObjectModel, homography: np.ndarray, inliers: int) -> ObjectView:
    """The ``ObjectView`` of ``model`` under a model -> image ``homography``."""
    h = np.asarray(homography, dtype=np.float64)
    cx, cy = model.centre
    p = h @ np.array([cx, cy, 1.0])
    j = _jacobian(h, cx, cy)
    angle = math.atan2(j[1, 0] - j[0, 1], j[0, 0] + j[1, 1])
    scale = math.sqrt(abs(float(np.linalg.det(j))))
    return ObjectView(p[:2] / p[2], angle, scale, int(inliers), h)


def teach_view(model: ObjectModel) -> ObjectView:
    """The object as the model's own learning image saw it: its centre, angle 0, scale 1."""
    return ObjectView(np.asarray(model.centre, dtype=np.float64), 0.0, 1.0, len(model), np.eye(3))


def find_object(
    model: ObjectModel,
    image: np.ndarray,
    *,
    ratio: float = 0.75,
    min_inliers: int = DEFAULT_MIN_INLIERS,
) -> ObjectView | None:
    """Where ``model``'s object is in the RGB ``image``; None when it is not found."""
    found = match(model, image, ratio=ratio, min_inliers=min_inliers)
    if not found.found or found.homography is None:
        log.debug("object not found (%d inliers < %d)", found.inliers, min_inliers)
        return None
    view = view_from_homography(model, found.homography, found.inliers)
    if not (np.isfinite(view.centre_px).all() and np.isfinite(view.scale) and view.scale > 0):
        log.debug("degenerate homography: no view")
        return None
    return view


def servo_step(
    view: ObjectView,
    target_centre_px: np.ndarray | tuple[float, float],
    target_angle: float,
    camera_fx: float,
    depth: float,
    gain: float = 0.5,
) -> tuple[float, float, float]:
    """One VISUAL_SERVO correction ``(dx, dy, dyaw)`` [m, m, rad] in the camera frame."""
    target = np.asarray(target_centre_px, dtype=np.float64).reshape(-1)
    if target.shape != (2,) or not np.isfinite(target).all():
        raise ParameterError(
            f"target_centre_px must be 2 finite pixel coordinates (u, v), got {target_centre_px}",
            param="target_centre_px",
        )
    for name, value in (("camera_fx", camera_fx), ("depth", depth), ("gain", gain)):
        if not (math.isfinite(value) and value > 0):
            raise ParameterError(f"{name} must be a finite number > 0, got {value}", param=name)
    if not math.isfinite(target_angle):
        raise ParameterError(f"target_angle must be finite, got {target_angle}")
    eu, ev = np.asarray(view.centre_px, dtype=np.float64) - target
    e_angle = math.remainder(view.angle_rad - target_angle, 2 * math.pi)
    metres = depth / camera_fx
    return float(gain * eu * metres), float(-gain * ev * metres), float(-gain * e_angle)
