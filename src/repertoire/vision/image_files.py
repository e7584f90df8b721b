"""Image files: read any picture as RGB, write masks and pictures as PNG, atomically.

    >>> image = read_image(Path("scene.jpg"))          # (H, W, 3) uint8 RGB
    >>> write_mask(Path("mask.png"), mask)             # 8-bit PNG, 0 and 255
    >>> write_png(Path("view.png"), image)

Reading goes through OpenCV (PNG, JPEG, TIFF, ...; grey and 16-bit files become 8-bit colour).
What the C libraries print on stderr about a damaged file (libpng, libjpeg) is caught and put
into the one-line error instead, so a bad file never breaks the CLI's one-line promise.
"""

from __future__ import annotations

import contextlib
import logging
import os
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path

import cv2
import numpy as np

from repertoire.errors import ParameterError
from repertoire.files import atomic_path, write_bytes

log = logging.getLogger(__name__)


@contextlib.contextmanager
def _native_stderr() -> Iterator[list[str]]:
    """Collect what C libraries (libpng, libjpeg) print on file descriptor 2 meanwhile.

    A damaged PNG makes libpng print "libpng error: ..." straight to the process's stderr,
    which would break the one-line error; the lines are kept for the message instead.
    """
    lines: list[str] = []
    sys.stderr.flush()
    with tempfile.TemporaryFile() as sink:
        saved = os.dup(2)
        os.dup2(sink.fileno(), 2)
        try:
            yield lines
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            sink.seek(0)
            lines.extend(sink.read().decode("utf-8", "replace").splitlines())


def read_image(path: Path) -> np.ndarray:
    """An image file as RGB uint8 (H, W, 3), or a ParameterError naming the file."""
    from repertoire.validation import check_input

    # a folder, FIFO or device is named as such and never opened; at most MAX_INPUT_BYTES
    check_input(path, what="image", error=ParameterError, hint="pass a PNG, JPEG or TIFF file")
    with _native_stderr() as said:
        bgr = cv2.imread(str(path), cv2.IMREAD_COLOR)  # checked to exist: imread warns otherwise
    for line in said:
        log.debug("%s: %s", path, line)
    if bgr is None or bgr.ndim != 3 or min(bgr.shape[:2]) < 2:
        why = f" ({said[0].strip()})" if said else ""
        raise ParameterError(
            f"{path} is not an image OpenCV can read{why}; pass a PNG, JPEG or TIFF picture"
        )
    return cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)


def write_mask(path: Path, mask: np.ndarray) -> Path:
    """Write a boolean mask atomically as an 8-bit PNG, 0 and 255."""
    with atomic_path(path) as tmp:
        if not cv2.imwrite(str(tmp), np.where(mask, 255, 0).astype(np.uint8)):
            raise ParameterError(f"OpenCV could not write {path} as PNG; check the path")
    return path


def write_png(path: str | os.PathLike[str], image: np.ndarray) -> Path:
    """Write an RGB (or single-channel) uint8 image as PNG, atomically."""
    pixels = image if image.ndim == 2 else cv2.cvtColor(image, cv2.COLOR_RGB2BGR)
    ok, data = cv2.imencode(".png", pixels)
    if not ok:
        raise ParameterError(f"could not encode a {image.shape} image as PNG; pass uint8 pixels")
    return write_bytes(path, data.tobytes())
