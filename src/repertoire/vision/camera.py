"""LOCATE_OBJECT: a pinhole camera model and the position on the table of what a mask shows.

The head camera sees the object; the table is the horizontal plane ``z = plane_z`` (the
object's top face, for a mask of the object seen from above), so the pixel of the mask's
centroid, cast as a ray, meets that plane at the object's (x, y).

Conventions (MuJoCo's, so ``from_mujoco`` needs no conversion)
    ``rotation`` (3, 3) maps camera axes to world axes (its columns are the camera's x, y, z in
    the world); the camera looks along its **-z** axis, its +x is right and +y is up in the
    image. Pixels ``(u, v)`` have u to the right and v **down**, row 0 at the top, and are
    array indices: pixel (u, v) is ``image[v, u]``, pixel centres sit at integers (as for
    ``np.nonzero``, OpenCV and SIFT keypoints), so the principal point, the image centre, is
    ``((width - 1) / 2, (height - 1) / 2)``. ``fovy_deg`` is the vertical field of view and
    ``fx = fy = (height / 2) / tan(fovy / 2)``.

    A camera point ``(x, y, z)`` (z < 0 in front) projects to
    ``u = cx + fx * x / -z`` and ``v = cy - fy * y / -z``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from repertoire.errors import ParameterError, UnknownNameError

__all__ = ["PinholeCamera", "locate"]


def _points(values: Any, width: int, name: str) -> np.ndarray:
    """``values`` as a finite (N, width) float64 array (one row accepted as (width,))."""
    a = np.asarray(values, dtype=np.float64)
    if a.ndim == 1 and a.shape[0] == width:
        a = a[None]
    if a.ndim != 2 or a.shape[1] != width:
        raise ParameterError(f"{name} must have shape (N, {width}), got {a.shape}")
    if not np.isfinite(a).all():
        raise ParameterError(f"{name} must be finite numbers; remove the NaN or inf values")
    return a


@dataclass(frozen=True)
class PinholeCamera:
    """An ideal pinhole camera of ``width`` x ``height`` pixels at a pose in the world."""

    width: int
    height: int
    fovy_deg: float
    position: np.ndarray
    rotation: np.ndarray

    def __post_init__(self) -> None:
        """Check the size, field of view and pose; store the pose as float64 arrays."""
        if int(self.width) < 1 or int(self.height) < 1:
            raise ParameterError(
                f"camera size must be at least 1x1 pixels, got {self.width}x{self.height}"
            )
        if not 0.0 < float(self.fovy_deg) < 180.0:
            raise ParameterError(
                f"fovy_deg must be in (0, 180) degrees, got {self.fovy_deg}", param="fovy_deg"
            )
        position = _points(self.position, 3, "position")[0]
        rotation = np.asarray(self.rotation, dtype=np.float64)
        if rotation.shape != (3, 3) or not np.isfinite(rotation).all():
            raise ParameterError(f"rotation must be a finite (3, 3) matrix, got {rotation.shape}")
        if (
            not np.allclose(rotation.T @ rotation, np.eye(3), atol=1e-6)
            or np.linalg.det(rotation) < 0
        ):
            raise ParameterError(
                "rotation must be a rotation matrix (orthonormal, determinant +1); "
                "pass the camera's x, y, z axes in the world as its columns"
            )
        object.__setattr__(self, "width", int(self.width))
        object.__setattr__(self, "height", int(self.height))
        object.__setattr__(self, "fovy_deg", float(self.fovy_deg))
        object.__setattr__(self, "position", position)
        object.__setattr__(self, "rotation", rotation)

    @classmethod
    def from_mujoco(
        cls, model: Any, data: Any, camera: str, width: int = 320, height: int = 240
    ) -> PinholeCamera:
        """The named camera of a MuJoCo model at the state in ``data`` (after ``mj_forward``)."""
        import mujoco

        cam = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, camera)
        if cam < 0:
            names = [model.camera(i).name for i in range(model.ncam)]
            raise UnknownNameError(f"unknown camera {camera!r}; choose one of {', '.join(names)}")
        return cls(
            width,
            height,
            float(model.cam_fovy[cam]),
            np.array(data.cam_xpos[cam]),
            np.array(data.cam_xmat[cam]).reshape(3, 3),
        )

    @property
    def fx(self) -> float:
        """Focal length in pixels, ``(height / 2) / tan(fovy / 2)`` (fy is the same)."""
        return (self.height / 2.0) / math.tan(math.radians(self.fovy_deg) / 2.0)

    @property
    def principal_point(self) -> tuple[float, float]:
        """``(cx, cy)``, the image centre in pixel-index coordinates."""
        return (self.width - 1) / 2.0, (self.height - 1) / 2.0

    def intrinsics(self) -> np.ndarray:
        """(3, 3) matrix K = [[fx, 0, cx], [0, fy, cy], [0, 0, 1]].

        K applies to OpenCV's optical frame (x right, y down, z forward), which is this
        camera's frame turned by diag(1, -1, -1).
        """
        cx, cy = self.principal_point
        return np.array([[self.fx, 0.0, cx], [0.0, self.fx, cy], [0.0, 0.0, 1.0]])

    def check_size(self, image: np.ndarray, name: str = "image") -> None:
        """Refuse an image or mask whose size is not this camera's."""
        shape = np.shape(image)
        if len(shape) < 2 or shape[:2] != (self.height, self.width):
            got = f"{shape[1]}x{shape[0]}" if len(shape) >= 2 else f"shape {shape}"
            raise ParameterError(
                f"{name} is {got} pixels but the camera model is {self.width}x{self.height}; "
                "pass an image of the camera's size or a camera model of the image's size"
            )

    def to_camera(self, points: Any) -> np.ndarray:
        """World points (N, 3) in the camera frame (N, 3)."""
        return (_points(points, 3, "points") - self.position) @ self.rotation

    def project(self, points: Any) -> np.ndarray:
        """Pixels (N, 2) (u right, v down) of world points (N, 3); NaN for points not in front."""
        c = self.to_camera(points)
        depth = -c[:, 2]
        cx, cy = self.principal_point
        with np.errstate(divide="ignore", invalid="ignore"):
            uv = np.stack([cx + self.fx * c[:, 0] / depth, cy - self.fx * c[:, 1] / depth], axis=1)
        uv[depth <= 0] = np.nan
        return uv

    def rays(self, pixels: Any) -> np.ndarray:
        """Unit world directions (N, 3) of the rays through pixels (N, 2)."""
        uv = _points(pixels, 2, "pixels")
        cx, cy = self.principal_point
        d = np.stack(
            [(uv[:, 0] - cx) / self.fx, -(uv[:, 1] - cy) / self.fx, -np.ones(len(uv))], axis=1
        )
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        return d @ self.rotation.T

    def on_plane(self, pixels: Any, z: float) -> np.ndarray:
        """World points (N, 3) where the rays through pixels meet the plane ``z``.

        NaN rows for rays parallel to the plane or pointing away from it.
        """
        d = self.rays(pixels)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (float(z) - self.position[2]) / d[:, 2]
        hit = np.isfinite(t) & (t > 0)
        out = self.position + np.where(hit, t, np.nan)[:, None] * d
        out[:, 2] = np.where(hit, float(z), np.nan)
        return out


def locate(target: Any, camera: PinholeCamera, plane_z: float) -> tuple[float, float]:
    """LOCATE_OBJECT: the world (x, y) on the plane ``z = plane_z`` of what ``target`` shows.

    ``target`` is a mask (H, W) of the camera's size, bool or uint8 (nonzero = object), whose
    centroid is used; or pixels (N, 2) or (2,) of another dtype, whose mean is used.
    """
    a = np.asarray(target)
    if a.ndim == 2 and a.dtype in (np.bool_, np.uint8):
        camera.check_size(a, "mask")
        ys, xs = np.nonzero(a)
        if len(xs) == 0:
            raise ParameterError("empty mask: it shows no object pixel; segment the object first")
        pixel = np.array([xs.mean(), ys.mean()])
    else:
        pixel = _points(a, 2, "pixels").mean(axis=0)
    point = camera.on_plane(pixel, plane_z)[0]
    if not np.isfinite(point).all():
        raise ParameterError(
            f"the ray through pixel ({pixel[0]:.1f}, {pixel[1]:.1f}) never meets the plane "
            f"z = {plane_z}; check the camera pose and the plane height"
        )
    return float(point[0]), float(point[1])
