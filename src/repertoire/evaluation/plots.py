"""Pictures of runs in the style of the fusion paper's figures.

    >>> plot_run(Demonstration.read("run.parquet"), world.grid, "run.png")

Map in grey, the robot's path in red, laser readings in blue (every few steps), goal
detections in green, the start as a triangle.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from repertoire.demonstration.dataset import Demonstration
from repertoire.files import atomic_path
from repertoire.world.grid import OccupancyGrid


def draw_map(ax: plt.Axes, grid: OccupancyGrid) -> None:
    """Draw the occupancy grid: obstacles dark, unknown light grey, free white."""
    image = np.where(grid.occupied, 0.15, np.where(grid.unknown, 0.8, 1.0))
    xmin, ymin, xmax, ymax = grid.bounds
    ax.imshow(
        image,
        cmap="gray",
        vmin=0.0,
        vmax=1.0,
        origin="lower",
        extent=(xmin, xmax, ymin, ymax),
        interpolation="nearest",
    )


def laser_world_points(demo: Demonstration, rows: np.ndarray) -> np.ndarray:
    """Laser hits of the chosen rows in world coordinates, shape (n, 2), max-range beams dropped."""
    sensors = demo.meta.get("sensors", {}).get("laser", {})
    laser = demo.laser()[rows]
    angles = np.asarray(sensors.get("angles", np.linspace(-np.pi / 2, np.pi / 2, laser.shape[1])))
    origin = np.asarray(sensors.get("origin", (0.0, 0.0)), dtype=float)
    max_range = float(sensors.get("max_range", np.inf))
    poses = demo.poses()[rows]
    lx = origin[0] + laser * np.cos(angles)
    ly = origin[1] + laser * np.sin(angles)
    c, s = np.cos(poses[:, 2:3]), np.sin(poses[:, 2:3])
    wx, wy = poses[:, 0:1] + c * lx - s * ly, poses[:, 1:2] + s * lx + c * ly
    keep = laser < max_range - 1e-6
    return np.column_stack((wx[keep], wy[keep]))


def blob_world_points(demo: Demonstration) -> np.ndarray:
    """Where the camera's blob detections place the targets, in world coordinates (n, 2)."""
    poses = demo.poses()
    camera = demo.meta.get("sensors", {}).get("camera", {})
    cx, cy = camera.get("origin", (0.0, 0.0))
    points = []
    for pose, detections in zip(poses, demo.blobs(), strict=True):
        for blob in detections or ():
            x, y, th = pose
            ox = x + cx * np.cos(th) - cy * np.sin(th)
            oy = y + cx * np.sin(th) + cy * np.cos(th)
            a = th + blob["bearing"]
            points.append((ox + blob["range"] * np.cos(a), oy + blob["range"] * np.sin(a)))
    return np.asarray(points, dtype=float).reshape(-1, 2)


def plot_run(
    demo: Demonstration,
    grid: OccupancyGrid | None,
    out: str | os.PathLike[str],
    *,
    title: str | None = None,
    laser_every: int | None = None,
    targets: Sequence[tuple[float, float]] = (),
) -> Path:
    """Draw one demonstration or run over its map and write a PNG atomically."""
    poses = demo.poses()
    fig, ax = plt.subplots(figsize=(8, 6), dpi=110)
    if grid is not None:
        draw_map(ax, grid)
    if len(poses):
        every = laser_every or max(1, len(poses) // 60)
        if demo.has("obs.laser"):
            hits = laser_world_points(demo, np.arange(0, len(poses), every))
            ax.scatter(hits[:, 0], hits[:, 1], s=0.6, c="tab:blue", alpha=0.5, lw=0, label="laser")
        if demo.has("obs.blobs"):
            seen = blob_world_points(demo)
            if len(seen):
                ax.scatter(
                    seen[:, 0], seen[:, 1], s=6, c="limegreen", lw=0, label="goal detections"
                )
        ax.plot(poses[:, 0], poses[:, 1], color="red", lw=1.4, label="path")
        ax.plot(*poses[0, :2], marker=(3, 0, np.degrees(poses[0, 2]) - 90), color="red", ms=9)
        if demo.has("collision"):
            hit = demo.column("collision")
            if hit.any():
                ax.scatter(
                    poses[hit, 0], poses[hit, 1], marker="x", c="black", s=25, label="collision"
                )
    for x, y in targets:
        ax.plot(x, y, marker="*", color="green", ms=12, mec="black", mew=0.5)
    if grid is not None:
        xmin, ymin, xmax, ymax = grid.bounds
        ax.set_xlim(xmin, xmax)
        ax.set_ylim(ymin, ymax)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    meta = demo.meta
    ax.set_title(
        title or f"{meta.get('teacher', '')} in {meta.get('world', '?')}  ({len(poses)} steps)",
        fontsize=10,
    )
    ax.legend(loc="upper right", fontsize=7, markerscale=3)
    fig.tight_layout()
    out = Path(out)
    with atomic_path(out) as tmp:
        fig.savefig(tmp, format="png")
    plt.close(fig)
    return out
