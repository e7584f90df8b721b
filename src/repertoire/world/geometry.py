"""Plane and space geometry shared by the robots, their primitives, teachers and learners.

Each helper exists once here; every layer above ``world`` imports it from this module.

    >>> wrap_angle(3 * math.pi / 2)                       # -pi/2
    >>> unicycle_arc(np.zeros(3), 0.5, 0.2, np.array([1.0, 2.0]))   # poses after 1 s and 2 s
    >>> free_path(points, np.radians([-30.0, 0.0, 30.0]), half_width=0.3)  # metres per heading
    >>> quaternion_matrix(q)                              # (T, 3, 3) world <- tool, w first

Conventions: SI units, right-handed frames, angles in radians wrapped to (-pi, pi], quaternions
``(w, x, y, z)`` with the scalar first (MuJoCo's order).
"""

from __future__ import annotations

import math
from typing import overload

import numpy as np

_STRAIGHT = 1e-9  # [rad/s] turn rates below this are driven as straight lines


@overload
def wrap_angle(angle: float) -> float: ...
@overload
def wrap_angle(angle: np.ndarray) -> np.ndarray: ...
def wrap_angle(angle: float | np.ndarray) -> float | np.ndarray:
    """``angle`` wrapped to (-pi, pi]; a Python float for a scalar, an array for an array."""
    if isinstance(angle, (float, int)) and not isinstance(angle, bool):
        wrapped = math.remainder(angle, 2 * math.pi)
        return math.pi if wrapped == -math.pi else wrapped
    return np.pi - np.mod(np.pi - np.asarray(angle, dtype=float), 2 * np.pi)


def unicycle_arc(pose: np.ndarray, v: float, omega: float, times: np.ndarray) -> np.ndarray:
    """Poses (len(times), 3) reached from ``pose`` (x, y, theta) at constant (v, omega).

    Exact unicycle arcs, not Euler steps; ``theta`` is not wrapped (callers that compare
    headings wrap them). Pass ``np.zeros(3)`` for poses in the robot's own frame.
    """
    x, y, th = (float(c) for c in pose)
    times = np.asarray(times, dtype=float)
    heading = th + omega * times
    if abs(omega) < _STRAIGHT:
        xs = x + v * times * math.cos(th)
        ys = y + v * times * math.sin(th)
    else:
        xs = x + v / omega * (np.sin(heading) - math.sin(th))
        ys = y - v / omega * (np.cos(heading) - math.cos(th))
    return np.column_stack((xs, ys, heading))


def footprint_clearance(
    points: np.ndarray, poses: np.ndarray, length: float, width: float
) -> np.ndarray:
    """Per pose (S,), the smallest signed distance from a rectangular footprint to any point.

    ``points`` (P, 2) and ``poses`` (S, 3) share one frame; the footprint is ``length`` along
    the pose's heading by ``width`` across, centred on the pose. Negative inside the footprint.
    """
    dx = points[None, :, 0] - poses[:, 0:1]
    dy = points[None, :, 1] - poses[:, 1:2]
    c, s = np.cos(poses[:, 2:3]), np.sin(poses[:, 2:3])
    qx = np.abs(c * dx + s * dy) - length / 2
    qy = np.abs(c * dy - s * dx) - width / 2
    outside = np.hypot(np.maximum(qx, 0.0), np.maximum(qy, 0.0))
    inside = np.minimum(np.maximum(qx, qy), 0.0)
    return (outside + inside).min(axis=1, initial=np.inf)


def free_path(
    points: np.ndarray,
    headings: np.ndarray,
    half_width: float,
    reach: float | np.ndarray = np.inf,
    *,
    inclusive: bool = False,
) -> np.ndarray:
    """How far the frame's origin can travel along each heading before a band hits a point.

    The band is ``half_width`` either side of the straight path along each heading; ``points``
    (P, 2) are obstacles in the same frame. Returns (H,) distances, ``reach`` where the band is
    clear (``reach`` may be one value or one per heading). ``inclusive`` counts a point exactly
    on the band's edge as inside.
    """
    headings = np.asarray(headings, dtype=float)
    c, s = np.cos(headings), np.sin(headings)
    along = points[:, :1] * c + points[:, 1:] * s
    across = np.abs(points[:, 1:] * c - points[:, :1] * s)
    in_band = across <= half_width if inclusive else across < half_width
    hit = (along > 0.0) & in_band
    reach_row = np.broadcast_to(np.asarray(reach, dtype=float), headings.shape)
    blocked = np.where(hit, along, reach_row[None, :])
    return np.minimum(blocked.min(axis=0, initial=np.inf), reach_row)


def quaternion_matrix(quaternions: np.ndarray) -> np.ndarray:
    """Rotation matrices (..., 3, 3) of unit quaternions (..., 4) given scalar first
    (w, x, y, z)."""
    from scipy.spatial.transform import Rotation  # scipy's import is heavy; only these need it

    q = np.asarray(quaternions, dtype=float)
    flat = q.reshape(-1, 4)
    matrices = Rotation.from_quat(flat, scalar_first=True).as_matrix()
    return matrices.reshape(*q.shape[:-1], 3, 3)


def rotate(quaternions: np.ndarray, vectors: np.ndarray, *, inverse: bool = False) -> np.ndarray:
    """``vectors`` (T, 3) rotated by the quaternions (T, 4), w first; ``inverse`` applies R^T.

    With world <- tool quaternions, ``rotate(q, v)`` takes tool vectors to the world and
    ``rotate(q, v, inverse=True)`` takes world vectors to the tool frame. Quaternions need not be
    normalised.
    """
    from scipy.spatial.transform import Rotation

    rotation = Rotation.from_quat(np.asarray(quaternions, dtype=float), scalar_first=True)
    return rotation.apply(np.asarray(vectors, dtype=float), inverse=inverse)


def to_frame(vector6: np.ndarray, rot: np.ndarray) -> np.ndarray:
    """A world-frame 6-vector (twist or wrench at one point) expressed in the frame ``rot``.

    ``rot`` is the (3, 3) world <- frame rotation; both halves rotate alike.
    """
    return np.concatenate((rot.T @ vector6[:3], rot.T @ vector6[3:]))


def from_frame(vector6: np.ndarray, rot: np.ndarray) -> np.ndarray:
    """A 6-vector given in the frame ``rot`` (world <- frame) expressed in the world frame."""
    return np.concatenate((rot @ vector6[:3], rot @ vector6[3:]))


def unit(vector: np.ndarray, eps: float = 1e-12) -> np.ndarray:
    """``vector`` scaled to length one; the zero vector stays zero."""
    vector = np.asarray(vector, dtype=float)
    norm = float(np.linalg.norm(vector))
    return vector / norm if norm > eps else np.zeros_like(vector)


def unit_rows(vectors: np.ndarray, eps: float = 1e-12) -> np.ndarray:
    """Each row of planar ``vectors`` (..., 2) scaled to length one; rows shorter than ``eps``
    have no direction and become zero. One vector (2,) is one row.

    The length is ``hypot(x, y)``, computed per row, so the primitives' votes, the learners'
    targets and fused directions all normalise alike, to the last bit.
    """
    vectors = np.asarray(vectors, dtype=float)
    norm = np.hypot(vectors[..., 0], vectors[..., 1])[..., None]
    return np.divide(vectors, norm, out=np.zeros_like(vectors), where=norm > eps)
