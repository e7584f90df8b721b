"""Hand-made observations: walls as line segments, raycast analytically onto a Pioneer 3DX rig.

    def test_something(scenes):
        obs = scenes.observe(scenes.corridor(left=1.0, right=1.0), blobs=[Blob("green", 0.3, 4.0)])

The robot sits at the origin of its own frame (x forward, y left); every scene is drawn in that
frame, so a wall "ahead at x = 2" is the segment from (2, -50) to (2, 50).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence

import numpy as np
import pytest

from repertoire.world.observation import Blob, Observation

Segment = tuple[tuple[float, float], tuple[float, float]]

FAR = 50.0  # [m] half length of "infinite" walls, far beyond every sensor's range

LASER_ANGLES = -np.pi / 2 + np.arange(181) * np.pi / 180
LASER_ORIGIN = np.array([0.17, 0.0])
LASER_MAX_RANGE = 8.0

SONAR_ANGLES = np.radians(  # front ring left to right, then rear ring right to left
    [90, 50, 30, 10, -10, -30, -50, -90, -90, -130, -150, -170, 170, 150, 130, 90]
)
SONAR_ORIGINS = np.array(
    [
        (0.069, 0.136),
        (0.114, 0.119),
        (0.148, 0.078),
        (0.166, 0.027),
        (0.166, -0.027),
        (0.148, -0.078),
        (0.114, -0.119),
        (0.069, -0.136),
        (-0.157, -0.136),
        (-0.203, -0.119),
        (-0.237, -0.078),
        (-0.255, -0.027),
        (-0.255, 0.027),
        (-0.237, 0.078),
        (-0.203, 0.119),
        (-0.157, 0.136),
    ]
)
SONAR_MAX_RANGE = 5.0


def raycast(
    origins: np.ndarray, angles: np.ndarray, segments: Sequence[Segment], max_range: float
) -> np.ndarray:
    """Range along each ray (origin, angle) to the nearest segment, max_range when none is hit."""
    origins = np.broadcast_to(np.asarray(origins, dtype=float), (len(angles), 2))
    if not segments:
        return np.full(len(angles), max_range)
    seg = np.asarray(segments, dtype=float)  # (m, 2, 2)
    start, edge = seg[:, 0], seg[:, 1] - seg[:, 0]  # (m, 2)
    ray = np.column_stack((np.cos(angles), np.sin(angles)))  # (n, 2)
    offset = start[None, :, :] - origins[:, None, :]  # (n, m, 2)

    def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]

    denom = cross(ray[:, None, :], edge[None, :, :])  # (n, m)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = cross(offset, edge[None, :, :]) / denom
        s = cross(offset, ray[:, None, :]) / denom
    valid = (np.abs(denom) > 1e-12) & (t >= 0) & (s >= 0) & (s <= 1)
    return np.minimum(np.where(valid, t, np.inf).min(axis=1), max_range)


class Scenes:
    """Builders of hand-made worlds (lists of wall segments) and of observations inside them."""

    @staticmethod
    def corridor(left: float = 1.0, right: float = 1.0) -> list[Segment]:
        """A straight corridor along x with walls at y = +left and y = -right."""
        return [((-FAR, left), (FAR, left)), ((-FAR, -right), (FAR, -right))]

    @staticmethod
    def wall_ahead(x: float) -> list[Segment]:
        """An endless wall across the robot's path at x."""
        return [((x, -FAR), (x, FAR))]

    @staticmethod
    def t_junction(ahead: float = 1.0, width: float = 2.0, stem: float = 1.0) -> list[Segment]:
        """The robot in the crossing of a T: wall ahead at x = ahead, open to the left and right.

        The crossing corridor spans x in [ahead - width, ahead]; the stem the robot came up has
        walls at y = +-stem for x < ahead - width.
        """
        back = ahead - width
        return [
            ((ahead, -FAR), (ahead, FAR)),
            ((back, stem), (back, FAR)),
            ((back, -stem), (back, -FAR)),
            ((-FAR, stem), (back, stem)),
            ((-FAR, -stem), (back, -stem)),
        ]

    @staticmethod
    def box(cx: float, cy: float, half_x: float, half_y: float) -> list[Segment]:
        """The four sides of an axis-aligned box obstacle centred at (cx, cy)."""
        x0, x1, y0, y1 = cx - half_x, cx + half_x, cy - half_y, cy + half_y
        return [
            ((x0, y0), (x1, y0)),
            ((x1, y0), (x1, y1)),
            ((x1, y1), (x0, y1)),
            ((x0, y1), (x0, y0)),
        ]

    @staticmethod
    def observe(
        segments: Iterable[Segment] = (),
        *,
        blobs: Iterable[Blob] = (),
        laser: Callable[[np.ndarray], np.ndarray] | np.ndarray | None = None,
        sonar: Mapping[int, float] | None = None,
        laser_angles: np.ndarray = LASER_ANGLES,
    ) -> Observation:
        """An observation of ``segments`` from the origin; ``laser`` (ranges, or a function of
        the beam angles) and ``sonar`` ({index: range}) override the raycast readings."""
        walls = list(segments)
        angles = np.asarray(laser_angles, dtype=float)
        if laser is None:
            ranges = raycast(LASER_ORIGIN, angles, walls, LASER_MAX_RANGE)
        elif callable(laser):
            ranges = np.minimum(np.asarray(laser(angles), dtype=float), LASER_MAX_RANGE)
        else:
            ranges = np.asarray(laser, dtype=float)
        sonar_ranges = raycast(SONAR_ORIGINS, SONAR_ANGLES, walls, SONAR_MAX_RANGE)
        for index, value in (sonar or {}).items():
            sonar_ranges[index] = value
        return Observation(
            t=0.0,
            laser=ranges,
            laser_angles=angles,
            laser_origin=LASER_ORIGIN.copy(),
            laser_max_range=LASER_MAX_RANGE,
            sonar=sonar_ranges,
            sonar_angles=SONAR_ANGLES.copy(),
            sonar_origins=SONAR_ORIGINS.copy(),
            sonar_max_range=SONAR_MAX_RANGE,
            blobs=tuple(blobs),
        )


@pytest.fixture
def scenes() -> type[Scenes]:
    """The scene builders, so tests need not import this conftest."""
    return Scenes
