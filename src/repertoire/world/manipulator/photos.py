"""Real photographs as object textures: the photos bundled with scikit-image, or the user's own.

    >>> spec = parse_object("rice=coffee")            # CLI ``--object NAME=IMAGE``
    >>> spec.image.shape                               # (400, 600, 3) uint8, RGB
    >>> png = texture_png(spec.image)                  # <= 256 px PNG bytes for an MJCF asset

The room task (``room.py``) sorts photo-textured boxes: each object is a photograph scaled onto
a box of a given size, so the perception pipeline meets real image statistics. The bundled
photos ship inside the scikit-image wheel (no download, no network); a user photo is any RGB or
grey PNG or JPEG. ``DEFAULT_OBJECTS`` are the two tuning images of the paper's experiments.
"""

from __future__ import annotations

import logging
import math
import re
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from repertoire.errors import ParameterError, UnknownNameError

log = logging.getLogger(__name__)

#: photographs that ship inside the scikit-image wheel (``skimage.data``), none downloaded
BUNDLED: tuple[str, ...] = (
    "astronaut",
    "brick",
    "camera",
    "cell",
    "chelsea",
    "clock",
    "coffee",
    "coins",
    "grass",
    "gravel",
    "hubble_deep_field",
    "immunohistochemistry",
    "moon",
    "page",
    "retina",
    "rocket",
    "text",
)
#: object name -> bundled photo: the tuning images, the room task's objects by default
DEFAULT_OBJECTS: dict[str, str] = {"rice": "coffee", "raisins": "chelsea"}
DEFAULT_SIZE = (0.10, 0.07, 0.06)  # full box size: length, width on the table, height [m]
MAX_PIXELS = 40_000_000  # a user photo beyond this is refused (a texture needs 256 px)
TEXTURE_SIDE = 256  # a texture's long side at most [px]
SIZE_RANGE = (0.01, 0.5)  # each box side within this [m]
_NAME = re.compile(r"[a-z][a-z0-9_]{0,31}")


@dataclass(frozen=True, eq=False)
class ObjectSpec:
    """One photo-textured box: its name, its RGB photo (H, W, 3) uint8 and full size [m].

    ``size`` is (length, width, height): length and width on the table, the photo stretched
    over the length x width top face (its columns along the length) and over the sides.
    """

    name: str
    image: np.ndarray
    size: tuple[float, float, float] = DEFAULT_SIZE
    source: str = ""  # where the photo came from: a file, or "skimage:NAME" (for reports)

    def __post_init__(self) -> None:
        check_name(self.name)
        image = np.asarray(self.image)
        if image.ndim != 3 or image.shape[2] != 3 or image.dtype != np.uint8 or image.size == 0:
            raise ParameterError(
                f"the photo of object {self.name!r} must be an (H, W, 3) uint8 RGB array, got "
                f"{image.shape} {image.dtype}; load it with load_photo or bundled_photo"
            )
        size = tuple(float(v) for v in self.size)
        lo, hi = SIZE_RANGE
        if len(size) != 3 or not all(math.isfinite(v) and lo <= v <= hi for v in size):
            raise ParameterError(
                f"object {self.name!r} has size {self.size!r}; give (length, width, height) "
                f"in metres, each in [{lo}, {hi}]"
            )
        object.__setattr__(self, "image", np.ascontiguousarray(image))
        object.__setattr__(self, "size", size)


def check_name(name: str) -> str:
    """``name`` if it is a valid object name ([a-z][a-z0-9_]{0,31}), else ParameterError."""
    if not isinstance(name, str) or not _NAME.fullmatch(name):
        raise ParameterError(
            f"object name {name!r} is invalid; use a lower-case letter then up to 31 "
            "lower-case letters, digits or underscores (e.g. rice)"
        )
    return name


def bundled_photo(name: str) -> np.ndarray:
    """The bundled scikit-image photo ``name`` as (H, W, 3) uint8 RGB (grey ones expanded)."""
    if name not in BUNDLED:
        raise UnknownNameError(
            f"no bundled photo is called {name!r}; choose one of {', '.join(BUNDLED)}"
        )
    import skimage.data  # a second to import; only when a photo is asked for

    return _rgb(np.asarray(getattr(skimage.data, name)()))


def load_photo(path: str | Path) -> np.ndarray:
    """A PNG or JPEG file as (H, W, 3) uint8 RGB, or ParameterError naming what is wrong."""
    path = Path(path)
    if not path.exists():
        raise ParameterError(f"photo {str(path)!r} does not exist; give a PNG or JPEG file")
    if not path.is_file():
        raise ParameterError(f"photo {str(path)!r} is not a file; give a PNG or JPEG file")
    try:
        bgr = cv2.imread(str(path), cv2.IMREAD_COLOR)
    except cv2.error as exc:  # beyond OpenCV's own pixel limit, among others
        first = str(exc).strip().splitlines()[-1] if str(exc).strip() else "cv2.error"
        raise ParameterError(
            f"photo {str(path)!r} could not be decoded ({first}); give a PNG or JPEG under "
            f"{MAX_PIXELS // 1_000_000} megapixels"
        ) from exc
    if bgr is None or bgr.size == 0:
        raise ParameterError(
            f"{str(path)!r} is not a readable image (empty, corrupt or not PNG/JPEG); give a "
            "PNG or JPEG photo"
        )
    if bgr.shape[0] * bgr.shape[1] > MAX_PIXELS:
        raise ParameterError(
            f"photo {str(path)!r} has {bgr.shape[1]}x{bgr.shape[0]} pixels, more than "
            f"{MAX_PIXELS // 1_000_000} megapixels; shrink it (256 px is enough for a texture)"
        )
    return _rgb(bgr[:, :, ::-1])


def parse_object(text: str) -> ObjectSpec:
    """An object from the CLI form ``NAME=IMAGE``: IMAGE is a PNG/JPEG path, or else the name
    of a bundled photo (``rice=coffee``)."""
    name, sep, image = str(text).partition("=")
    if not sep or not image:
        raise ParameterError(
            f"--object {text!r} is not NAME=IMAGE; write e.g. rice=coffee or rice=photo.png"
        )
    check_name(name)
    if Path(image).exists():
        return ObjectSpec(name, load_photo(image), source=str(image))
    if image not in BUNDLED:
        raise UnknownNameError(
            f"--object {text!r}: no file {image!r} and no bundled photo of that name; give a "
            f"PNG/JPEG path or one of {', '.join(BUNDLED)}"
        )
    return ObjectSpec(name, bundled_photo(image), source=f"skimage:{image}")


def default_objects() -> list[ObjectSpec]:
    """The room task's objects when none are given: ``DEFAULT_OBJECTS`` at the default size."""
    return [
        ObjectSpec(name, bundled_photo(photo), source=f"skimage:{photo}")
        for name, photo in DEFAULT_OBJECTS.items()
    ]


def texture_png(image: np.ndarray, side: int = TEXTURE_SIDE) -> bytes:
    """``image`` shrunk to at most ``side`` px on its long side, as PNG bytes (RGB order in)."""
    image = np.ascontiguousarray(image)
    h, w = image.shape[:2]
    scale = min(1.0, side / max(h, w))
    if scale < 1.0:
        size = (max(1, round(w * scale)), max(1, round(h * scale)))
        image = cv2.resize(image, size, interpolation=cv2.INTER_AREA)
    ok, png = cv2.imencode(".png", np.ascontiguousarray(image[:, :, ::-1]))
    if not ok:  # cannot happen for a uint8 RGB array; kept for a clear message
        raise ParameterError("the photo could not be encoded as PNG; pass a uint8 RGB image")
    return png.tobytes()


def _rgb(image: np.ndarray) -> np.ndarray:
    """Grey, RGB or RGBA of any integer or float dtype as contiguous (H, W, 3) uint8 RGB."""
    if image.dtype == bool:
        image = image.astype(np.uint8) * 255
    elif image.dtype != np.uint8:
        image = np.clip(image * (255.0 if image.max() <= 1.0 else 1.0), 0, 255).astype(np.uint8)
    if image.ndim == 2:
        image = np.stack((image,) * 3, axis=-1)
    return np.ascontiguousarray(image[:, :, :3])
