"""Offscreen camera images of a manipulator scene (EGL or OSMesa, shadows off).

    >>> camera = SceneCamera(model)
    >>> rgb = camera.render(data, "head", width=320, height=240)     # (240, 320, 3) uint8
    >>> geoms = camera.segment(data, "head", 320, 240)   # (240, 320) geom id per pixel, -1 none

The OpenGL backend is chosen before MuJoCo is first imported (``repertoire.world.manipulator``
sets ``MUJOCO_GL`` to ``egl`` when libEGL is present, else ``osmesa`` when libOSMesa is, unless
the user set it). Without either, physics and every other channel still work and only
``render`` raises a ``RenderingError`` naming the Debian packages to install.
"""

from __future__ import annotations

import logging
import os

import mujoco
import numpy as np

from repertoire.errors import ParameterError, RenderingError, UnknownNameError

log = logging.getLogger(__name__)

DEBIAN_GL_PACKAGES = (
    "libegl1 libgl1 libgles2 libegl-mesa0 libgl1-mesa-dri (EGL) or libosmesa6 (OSMesa)"
)


class SceneCamera:
    """Renders the scene's named cameras; one MuJoCo renderer per image size, made on first use."""

    def __init__(self, model: mujoco.MjModel) -> None:
        """Keep the model; no OpenGL context is made until an image is asked for."""
        self._model = model
        self._renderers: dict[tuple[int, int], mujoco.Renderer] = {}

    def render(
        self, data: mujoco.MjData, camera: str, width: int = 320, height: int = 240
    ) -> np.ndarray:
        """An (height, width, 3) uint8 image from ``camera`` at the state in ``data``."""
        renderer, cam = self._renderer(camera, width, height)
        renderer.update_scene(data, camera=cam)
        return renderer.render().copy()

    def segment(
        self, data: mujoco.MjData, camera: str, width: int = 320, height: int = 240
    ) -> np.ndarray:
        """An (height, width) int array: the id of the geom seen at each pixel, -1 for none
        (MuJoCo's segmentation rendering, the ground truth for image segmentation)."""
        renderer, cam = self._renderer(camera, width, height)
        renderer.enable_segmentation_rendering()
        try:
            renderer.update_scene(data, camera=cam)
            ids = renderer.render()
        finally:
            renderer.disable_segmentation_rendering()
        geom = int(mujoco.mjtObj.mjOBJ_GEOM)  # an int: comparing with the enum goes per pixel
        return np.where(ids[:, :, 1] == geom, ids[:, :, 0], -1)

    def _renderer(self, camera: str, width: int, height: int) -> tuple[mujoco.Renderer, int]:
        """The renderer of one image size and the camera's id, after checking both."""
        cam = camera_id(self._model, camera)
        max_w, max_h = int(self._model.vis.global_.offwidth), int(self._model.vis.global_.offheight)
        if not (0 < width <= max_w and 0 < height <= max_h):
            raise ParameterError(
                f"image size {width}x{height} is outside 1x1..{max_w}x{max_h}; "
                "ask for a smaller image"
            )
        renderer = self._renderers.get((width, height))
        if renderer is None:
            renderer = self._make(width, height)
            self._renderers[(width, height)] = renderer
        return renderer, cam

    def _make(self, width: int, height: int) -> mujoco.Renderer:
        """A MuJoCo renderer, or RenderingError naming what to install."""
        try:
            return mujoco.Renderer(self._model, height=height, width=width)
        except Exception as exc:  # every backend fails differently (ImportError, GLError, ...)
            backend = os.environ.get("MUJOCO_GL", "unset")
            raise RenderingError(
                f"no OpenGL backend for camera images (MUJOCO_GL={backend}: "
                f"{str(exc).splitlines()[0] if str(exc) else type(exc).__name__}); install the "
                f"Debian packages {DEBIAN_GL_PACKAGES} and set MUJOCO_GL=egl or osmesa"
            ) from exc

    def close(self) -> None:
        """Free the OpenGL contexts."""
        for renderer in self._renderers.values():
            renderer.close()
        self._renderers.clear()


def camera_id(model: mujoco.MjModel, camera: str) -> int:
    """The id of the named camera, or UnknownNameError listing the cameras."""
    cam = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, camera)
    if cam < 0:
        names = [model.camera(i).name for i in range(model.ncam)]
        raise UnknownNameError(f"unknown camera {camera!r}; choose one of {', '.join(names)}")
    return cam
