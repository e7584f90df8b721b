"""Scenes for the vision tests: a real photograph pasted as an object onto another, with camera
noise and a small lighting change (images bundled in scikit-image's wheel, no download)."""

import cv2
import numpy as np
import pytest
from skimage import data

OBJECTS = {"astronaut": (0, 260, 110, 370), "hubble_deep_field": (200, 700, 200, 700)}


def make_scene(bg, obj, size=(110, 90), at=(150, 110), angle=0.0, scale=1.0, seed=0, W=320, H=240):
    """(background frame, frame with the object, true mask): noise σ=3, gain 1.04, offset +3."""
    rng = np.random.default_rng(seed)
    back = cv2.resize(getattr(data, bg)(), (W, H), interpolation=cv2.INTER_AREA).astype(float)
    y0, y1, x0, x1 = OBJECTS[obj]
    patch = cv2.resize(getattr(data, obj)()[y0:y1, x0:x1], size, interpolation=cv2.INTER_AREA)
    ellipse = np.zeros(size[::-1], np.uint8)
    c = (size[0] // 2, size[1] // 2)
    cv2.ellipse(ellipse, c, (c[0] - 1, c[1] - 1), 0, 0, 360, 1, -1)
    M = cv2.getRotationMatrix2D((size[0] / 2, size[1] / 2), angle, scale)
    M[:, 2] += np.array(at) - np.array(size) / 2
    patch = cv2.warpAffine(patch, M, (W, H))
    mask = cv2.warpAffine(ellipse, M, (W, H), flags=cv2.INTER_NEAREST).astype(bool)
    shot = back * 1.04 + 3.0
    shot[mask] = patch[mask] * 1.04 + 3.0

    def camera(x):
        return np.clip(x + rng.normal(0, 3.0, x.shape), 0, 255).astype(np.uint8)

    return camera(back), camera(shot), mask


@pytest.fixture
def scene():
    """The scene builder: ``scene(background, object, ...) -> (background, shot, true mask)``."""
    return make_scene
