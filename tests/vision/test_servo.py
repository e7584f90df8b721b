"""VISUAL_SERVO: the object's centre, angle and scale in a hand image, and the correcting move.

The object (astronaut) is learned where the scene fixture puts it by default, then pasted
shifted, rotated and scaled with a known transform onto both backgrounds; ``find_object`` must
recover the centre within a pixel and the rotation within a degree. The signs of
``servo_step`` are checked against the pinhole camera model: moving the camera by the step
brings a point on a plane to its target pixel.
"""

import math

import cv2
import numpy as np
import pytest

from repertoire.errors import ParameterError
from repertoire.vision.camera import PinholeCamera
from repertoire.vision.model_file import model_from_segmentation
from repertoire.vision.servo import ObjectView, find_object, servo_step, teach_view

SIZE = (150, 120)
LEARN_AT = (150, 110)


@pytest.fixture
def model(scene):
    back, shot, _ = scene("rocket", "astronaut", size=SIZE)
    return model_from_segmentation(back, shot)


def placement(at, angle, scale):
    m = cv2.getRotationMatrix2D((SIZE[0] / 2, SIZE[1] / 2), angle, scale)
    m[:, 2] += np.array(at) - np.array(SIZE) / 2
    return np.vstack([m, [0, 0, 1]])


CASES = [((150, 110), 0.0, 1.0), ((180, 120), 10.0, 1.0), ((100, 90), -20.0, 0.9)]
CASES += [((200, 130), 30.0, 1.1), ((130, 125), 0.0, 1.0)]


@pytest.mark.parametrize("bg", ["rocket", "retina"])
@pytest.mark.parametrize("at, angle, scale", CASES)
def test_find_object_recovers_shift_rotation_and_scale(bg, at, angle, scale, model, scene):
    _, shot, _ = scene(bg, "astronaut", size=SIZE, at=at, angle=angle, scale=scale, seed=3)
    view = find_object(model, shot)
    assert view is not None and view.inliers >= 12  # measured 49..74
    truth = placement(at, angle, scale) @ np.linalg.inv(placement(LEARN_AT, 0.0, 1.0))
    expected = (truth @ [*model.centre, 1.0])[:2]
    assert np.linalg.norm(view.centre_px - expected) < 1.0  # measured below 0.25 px
    # getRotationMatrix2D turns counter-clockwise on screen: -angle in our u -> v convention
    assert abs(math.degrees(view.angle_rad) + angle) < 1.0  # measured below 0.05 degrees
    assert view.scale == pytest.approx(scale, abs=0.02)


@pytest.mark.parametrize("bg", ["rocket", "retina"])
def test_no_object_gives_none(bg, model, scene):
    _, other, _ = scene(bg, "hubble_deep_field", size=SIZE, seed=5)
    assert find_object(model, other) is None
    assert find_object(model, np.full((240, 320, 3), 128, np.uint8)) is None


def test_teach_view_is_the_learning_image(model):
    view = teach_view(model)
    np.testing.assert_allclose(view.centre_px, model.centre)
    assert (view.angle_rad, view.scale) == (0.0, 1.0)


def test_servo_step_is_zero_at_the_target(model, scene):
    _, shot, _ = scene("rocket", "astronaut", size=SIZE, seed=3)
    view = find_object(model, shot)
    taught = teach_view(model)
    dx, dy, dyaw = servo_step(view, taught.centre_px, 0.0, camera_fx=300.0, depth=0.3, gain=1.0)
    assert abs(dx) < 1e-3 and abs(dy) < 1e-3 and abs(dyaw) < math.radians(0.2)


def _camera_over(position, yaw=0.0):
    """A hand camera looking straight down (its -z = world -z), turned by yaw about z."""
    c, s = math.cos(yaw), math.sin(yaw)
    return PinholeCamera(
        320, 240, 60.0, np.array(position, float), np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])
    )


def _seen(camera, a, b):
    """The view of a two-point object (a -> b gives its angle) seen by ``camera``."""
    uv = camera.project([a, b])
    d = uv[1] - uv[0]
    return ObjectView(uv[0], math.atan2(d[1], d[0]), 1.0, 50, np.eye(3))


def test_a_full_step_brings_the_object_to_its_target_pixel():
    depth = 0.4
    cam = _camera_over([0.0, 0.0, depth])
    a, b = np.array([0.03, -0.02, 0.0]), np.array([0.08, -0.02, 0.0])
    target = np.array([159.5, 119.5])  # taught: the object under the camera's centre
    view = _seen(cam, a, b)
    dx, dy, dyaw = servo_step(view, target, view.angle_rad, cam.fx, depth, gain=1.0)
    assert dyaw == 0.0
    moved = _camera_over(cam.position + cam.rotation @ [dx, dy, 0.0])
    np.testing.assert_allclose(_seen(moved, a, b).centre_px, target, atol=1e-9)
    half = servo_step(view, target, view.angle_rad, cam.fx, depth, gain=0.5)
    assert half == pytest.approx((dx / 2, dy / 2, 0.0))


def test_the_yaw_step_turns_the_object_to_its_target_angle():
    depth = 0.4
    cam = _camera_over([0.0, 0.0, depth])
    a, b = np.array([0.0, 0.0, 0.0]), np.array([0.05, 0.02, 0.0])  # under the centre
    view = _seen(cam, a, b)
    target_angle = view.angle_rad + math.radians(25)
    _, _, dyaw = servo_step(view, cam.principal_point, target_angle, cam.fx, depth, gain=1.0)
    turned = _camera_over(cam.position, yaw=dyaw)
    assert _seen(turned, a, b).angle_rad == pytest.approx(target_angle, abs=1e-9)
    # errors wrap: a target 350 degrees ahead is 10 degrees behind, so the turn is -10
    wrapped = servo_step(view, cam.principal_point, view.angle_rad + math.radians(350), 1, 1, 1)
    assert wrapped[2] == pytest.approx(math.radians(-10))


def test_bad_servo_parameters_are_refused():
    view = ObjectView(np.array([10.0, 20.0]), 0.0, 1.0, 30, np.eye(3))
    for name, kwargs in [
        ("camera_fx", {"camera_fx": 0.0}),
        ("depth", {"depth": -1.0}),
        ("gain", {"gain": math.nan}),
    ]:
        args = {"camera_fx": 300.0, "depth": 0.3, "gain": 0.5, **kwargs}
        with pytest.raises(ParameterError, match=name) as err:
            servo_step(view, (0.0, 0.0), 0.0, **args)
        assert err.value.param == name
    with pytest.raises(ParameterError, match="target_centre_px"):
        servo_step(view, (0.0, 0.0, 1.0), 0.0, 300.0, 0.3)
