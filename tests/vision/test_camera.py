"""LOCATE_OBJECT: the pinhole camera model, its exact round trips and a MuJoCo render.

The tilted camera is the manipulator's head camera (scene.py: pos -0.2 0 1.45, xyaxes
0 -1 0 0.5 0 0.866, fovy 70) looking at a table at z = 0.75.
"""

import math

import cv2
import numpy as np
import pytest

import repertoire.world.manipulator  # noqa: F401  (sets MUJOCO_GL before MuJoCo is imported)
from repertoire.errors import ParameterError, UnknownNameError
from repertoire.vision.camera import PinholeCamera, locate

TABLE_Z = 0.75


def camera_from_xyaxes(pos, xyaxes, fovy=70.0, width=320, height=240):
    x, y = np.array(xyaxes[:3], float), np.array(xyaxes[3:], float)
    x /= np.linalg.norm(x)
    y -= x * (x @ y)
    y /= np.linalg.norm(y)
    return PinholeCamera(
        width, height, fovy, np.array(pos, float), np.column_stack([x, y, np.cross(x, y)])
    )


@pytest.fixture
def head():
    return camera_from_xyaxes([-0.2, 0, 1.45], [0, -1, 0, 0.5, 0, 0.866])


def test_intrinsics_follow_the_vertical_field_of_view():
    cam = PinholeCamera(320, 240, 70.0, np.zeros(3), np.eye(3))
    fx = 120 / math.tan(math.radians(35))
    np.testing.assert_allclose(cam.intrinsics(), [[fx, 0, 159.5], [0, fx, 119.5], [0, 0, 1]])
    assert cam.fx == pytest.approx(fx)
    assert cam.principal_point == (159.5, 119.5)


def test_a_camera_looking_down_maps_world_axes_to_the_image():
    # identity rotation: the camera looks along world -z, image right = +x, image up = +y
    cam = PinholeCamera(320, 240, 70.0, np.array([0.0, 0.0, 2.0]), np.eye(3))
    uv = cam.project([[0, 0, 0], [0.1, 0, 0], [0, 0.1, 0]])
    np.testing.assert_allclose(uv[0], [159.5, 119.5])
    np.testing.assert_allclose(uv[1], [159.5 + cam.fx * 0.05, 119.5])  # right
    np.testing.assert_allclose(uv[2], [159.5, 119.5 - cam.fx * 0.05])  # up in the image
    np.testing.assert_allclose(cam.rays([159.5, 119.5]), [[0, 0, -1]], atol=1e-15)


def test_pixels_to_the_table_and_back_are_exact(head):
    rng = np.random.default_rng(0)
    pixels = rng.uniform([0, 60], [319, 239], (200, 2))  # rows above ~30 see the sky
    points = head.on_plane(pixels, TABLE_Z)
    assert np.isfinite(points).all()
    np.testing.assert_array_equal(points[:, 2], TABLE_Z)
    np.testing.assert_allclose(head.project(points), pixels, atol=1e-9)
    table = np.column_stack([rng.uniform(0.3, 1.2, 100), rng.uniform(-0.4, 0.4, 100)])
    table = np.column_stack([table, np.full(100, TABLE_Z)])
    np.testing.assert_allclose(head.on_plane(head.project(table), TABLE_Z), table, atol=1e-12)


def test_rays_are_unit_vectors_through_the_camera_axes(head):
    rays = head.rays(np.random.default_rng(1).uniform(0, 239, (50, 2)))
    np.testing.assert_allclose(np.linalg.norm(rays, axis=1), 1.0)
    centre = head.rays(head.principal_point)[0]
    np.testing.assert_allclose(centre, -head.rotation[:, 2])  # the camera looks along its -z


def test_rays_that_miss_the_plane_give_nan(head):
    up = PinholeCamera(320, 240, 70.0, np.array([0, 0, 1.0]), np.diag([1.0, -1.0, -1.0]))
    assert np.isnan(up.on_plane([[159.5, 119.5]], 0.0)).all()  # looking at the ceiling
    assert np.isnan(head.on_plane([[159.5, 119.5]], 2.0)).all()  # plane above a downward view
    behind = head.project([[-1.0, 0.0, 1.45]])  # behind the camera
    assert np.isnan(behind).all()


def disc_mask(camera, centre, radius, z):
    """The image mask of a flat disc on the plane z, drawn from its projected outline."""
    angles = np.linspace(0, 2 * np.pi, 400, endpoint=False)
    outline = np.column_stack(
        [centre[0] + radius * np.cos(angles), centre[1] + radius * np.sin(angles), np.full(400, z)]
    )
    mask = np.zeros((camera.height, camera.width), np.uint8)
    cv2.fillPoly(mask, [np.round(camera.project(outline)).astype(np.int32)], 1)
    return mask.astype(bool)


@pytest.mark.parametrize("where", [(0.6, 0.0), (0.8, 0.25), (0.5, -0.2)])
def test_locate_finds_a_disc_on_the_table(head, where):
    mask = disc_mask(head, where, 0.04, TABLE_Z)
    x, y = locate(mask, head, TABLE_Z)
    assert math.hypot(x - where[0], y - where[1]) < 0.005  # perspective shifts the centroid
    assert locate(mask.astype(np.uint8) * 255, head, TABLE_Z) == (x, y)
    pixel = head.project([[*where, TABLE_Z]])[0]
    np.testing.assert_allclose(locate(pixel, head, TABLE_Z), where, atol=1e-12)


def test_locate_refuses_bad_masks(head):
    with pytest.raises(ParameterError, match="camera model is 320x240") as err:
        locate(np.ones((480, 640), bool), head, TABLE_Z)
    assert "640x480" in str(err.value)
    with pytest.raises(ParameterError, match="empty mask"):
        locate(np.zeros((240, 320), bool), head, TABLE_Z)
    with pytest.raises(ParameterError, match="never meets the plane"):
        locate(np.array([159.5, 239.0]), head, 3.0)  # looking down at a plane above
    with pytest.raises(ParameterError, match="shape"):
        locate(np.zeros((4, 3)), head, TABLE_Z)
    with pytest.raises(ParameterError, match="640x480"):
        head.check_size(np.zeros((480, 640, 3), np.uint8))


def test_bad_camera_parameters_are_refused():
    with pytest.raises(ParameterError, match="rotation matrix"):
        PinholeCamera(320, 240, 70, np.zeros(3), np.diag([1.0, 1.0, 2.0]))
    with pytest.raises(ParameterError, match="rotation matrix"):
        PinholeCamera(320, 240, 70, np.zeros(3), np.diag([1.0, 1.0, -1.0]))  # a mirror
    with pytest.raises(ParameterError, match="fovy_deg"):
        PinholeCamera(320, 240, 180, np.zeros(3), np.eye(3))
    with pytest.raises(ParameterError, match="1x1"):
        PinholeCamera(0, 240, 70, np.zeros(3), np.eye(3))
    with pytest.raises(ParameterError, match="position"):
        PinholeCamera(320, 240, 70, np.zeros(2), np.eye(3))


SCENE = """
<mujoco>
  <visual><global offwidth="320" offheight="240"/></visual>
  <worldbody>
    <light pos="0 0 3" dir="0 0 -1"/>
    <geom type="plane" size="2 2 0.1" rgba="0.6 0.6 0.6 1"/>
    <geom type="box" pos="{x} {y} 0.001" size="0.04 0.04 0.001" rgba="1 0 0 1"/>
    <camera name="head" pos="-0.2 0 0.7" xyaxes="0 -1 0 0.5 0 0.866" fovy="70"/>
  </worldbody>
</mujoco>
"""


def test_from_mujoco_reads_the_camera_pose(head):
    import mujoco

    model = mujoco.MjModel.from_xml_string(SCENE.format(x=0.4, y=0.1))
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    cam = PinholeCamera.from_mujoco(model, data, "head")
    np.testing.assert_allclose(cam.position, [-0.2, 0, 0.7])
    np.testing.assert_allclose(cam.rotation, head.rotation, atol=1e-6)
    assert (cam.width, cam.height, cam.fovy_deg) == (320, 240, pytest.approx(70.0))
    with pytest.raises(UnknownNameError, match="head"):
        PinholeCamera.from_mujoco(model, data, "tail")


@pytest.mark.parametrize("where", [(0.4, 0.1), (0.55, -0.15)])
def test_locate_agrees_with_a_mujoco_render(where):
    import mujoco

    model = mujoco.MjModel.from_xml_string(SCENE.format(x=where[0], y=where[1]))
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    try:
        renderer = mujoco.Renderer(model, height=240, width=320)
    except Exception as exc:  # no EGL / OSMesa here
        pytest.skip(f"no OpenGL backend for MuJoCo: {exc}")
    renderer.update_scene(data, camera="head")
    rgb = renderer.render().astype(int)
    renderer.close()
    mask = (rgb[..., 0] > 60) & (rgb[..., 0] > 2 * rgb[..., 1]) & (rgb[..., 0] > 2 * rgb[..., 2])
    assert mask.sum() > 80
    cam = PinholeCamera.from_mujoco(model, data, "head")
    x, y = locate(mask, cam, 0.002)  # the box top face
    # about a pixel at ~1 m (measured 1 and 6 mm): the square's near half looks bigger and
    # the pixels at its edge are all or nothing
    assert math.hypot(x - where[0], y - where[1]) < 0.01
    ys, xs = np.nonzero(mask)
    top_centre = cam.project([[*where, 0.002]])[0]
    np.testing.assert_allclose([xs.mean(), ys.mean()], top_centre, atol=1.5)


def test_locate_finds_a_boxs_centre_on_the_table_at_half_its_height():
    """LOCATE_OBJECT's geometry in the room: the visible faces' centroid, on the plane at half
    the box's height, is the box's centre (the top face's plane would put it 4 cm nearer)."""
    from repertoire.errors import RenderingError
    from repertoire.vision.camera import PinholeCamera, locate
    from repertoire.world.manipulator.robot import MobileManipulator

    robot = MobileManipulator("room", seed=4)
    spot = robot.work_spot()
    position, rotation = robot.camera_pose("head")
    camera = PinholeCamera(640, 480, robot.camera_fovy("head"), position, rotation)
    middle, top = [], []
    for dx, dy, yaw in [(0, 0, 0), (0.04, -0.03, 0.3), (-0.04, 0.02, -0.25), (0.02, 0.04, 1.2)]:
        robot.place_object("rice", spot[:2] + np.array([dx, dy]), yaw)
        try:
            mask = robot.render_mask("rice", "head", 640, 480)
        except RenderingError as exc:
            pytest.skip(f"no OpenGL backend for MuJoCo: {exc}")
        truth = robot.object_pose("rice")[0][:2]
        middle.append(np.hypot(*(np.array(locate(mask, camera, 0.75)) - truth)))
        top.append(np.hypot(*(np.array(locate(mask, camera, 0.78)) - truth)))
    assert max(middle) < 0.005  # [m]
    assert min(top) > 0.02
