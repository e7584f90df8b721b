"""The room task: photo boxes, parking and placing, door and lamp, pan-tilt head, base driving,
laser, and the vision ground truth (masks, camera pose), plus the old tasks left unchanged."""

import hashlib
import math

import cv2
import numpy as np
import pytest

from repertoire.errors import ParameterError, RenderingError, UnknownNameError
from repertoire.world.manipulator import ManipAction, MobileManipulator, fixture
from repertoire.world.manipulator.photos import ObjectSpec, bundled_photo, parse_object
from repertoire.world.manipulator.room import HEAD_HOME, ROOM_X, ROOM_Y
from repertoire.world.manipulator.scene import build_scene, draw_layout, scene_xml

STILL = ManipAction(np.zeros(6))

#: sha256 prefixes of the MJCF the other tasks wrote before the room task existed (seeds 0..3)
OLD_MJCF = {
    "door": ("f1a876f3021542e0", "100f83f3c4e68e65", "b663d5a8719782ab", "43569ca61d3db6be"),
    "window": ("3b7d36d5db00dbcb", "193c819fdc5bf91a", "8d5c3644e426b557", "578cf18646f35b79"),
    "household": ("483e4e969a6f7e64", "5564e9bf1d5ab54f", "db01bc9db5600ad7", "5b8894b52ab01a5f"),
    "table": ("3f04a6aa1cd5cd02", "5da619d7e1229494", "b40956189b90d4dd", "590f06ce43aa6568"),
}


def one_line(info: pytest.ExceptionInfo) -> str:
    """The error's message, checked to be one line."""
    message = str(info.value)
    assert message and "\n" not in message
    return message


@pytest.fixture(scope="module")
def robot() -> MobileManipulator:
    """One room robot with the default objects, shared by the module (tests reset it)."""
    return MobileManipulator("room", seed=0)


@pytest.fixture(scope="module")
def camera_robot(robot: MobileManipulator) -> MobileManipulator:
    """The room robot when camera images work here; skips the test otherwise."""
    try:
        robot.render("head", 64, 48)
    except RenderingError as exc:
        pytest.skip(f"no OpenGL backend for MuJoCo: {exc}")
    return robot


# -- scene -----------------------------------------------------------------------------------
@pytest.mark.parametrize("task", sorted(OLD_MJCF))
def test_the_other_tasks_write_the_same_mjcf_as_before(task):
    for seed, digest in enumerate(OLD_MJCF[task]):
        xml = scene_xml(task, draw_layout(task, seed))
        assert hashlib.sha256(xml.encode()).hexdigest()[:16] == digest, (task, seed)


def test_the_room_compiles_for_several_seeds_with_seeded_layouts():
    scenes = [build_scene("room", seed) for seed in range(4)]
    for scene in scenes:
        assert scene.model.ncam == 2 and "door_hinge" in scene.ids and "lamp" in scene.ids
        assert {"rice_body", "raisins_body"} <= set(scene.ids)
        assert scene.model.ntex == 2 and scene.model.cam_fovy[scene.ids["head"]] < 40
    layouts = [s.layout for s in scenes]
    assert len({(lay.door, lay.table, lay.table2) for lay in layouts}) == 4
    assert draw_layout("room", 2) == layouts[2]


def test_objects_belong_to_the_room_only():
    spec = parse_object("rice=coffee")
    with pytest.raises(ParameterError, match="room") as info:
        MobileManipulator("table", objects=[spec])
    one_line(info)
    with pytest.raises(ParameterError, match="room"):
        build_scene("door", 0, objects=[spec])
    with pytest.raises(ParameterError, match="twice") as info:
        build_scene("room", 0, objects=[spec, spec])
    one_line(info)
    with pytest.raises(ParameterError, match="handle"):
        build_scene("room", 0, objects=[ObjectSpec("handle", spec.image)])
    with pytest.raises(ParameterError, match="ObjectSpec"):
        build_scene("room", 0, objects=["rice=coffee"])  # type: ignore[list-item]


def test_a_user_photo_becomes_an_object(tmp_path):
    path = tmp_path / "label.jpg"
    cv2.imwrite(str(path), np.full((64, 96, 3), (30, 160, 40), np.uint8))
    robot = MobileManipulator("room", seed=1, objects=[parse_object(f"label={path}")])
    assert list(robot.fixtures()["objects"]) == ["label"]
    with pytest.raises(UnknownNameError, match="label") as info:
        robot.object_pose("rice")
    one_line(info)


# -- fixtures, objects, switches ---------------------------------------------------------------
def test_fixtures_name_the_places_button_and_bins(robot):
    f = robot.reset()
    fx = f.fixtures
    assert set(fx["places"]) == {"table", "door", "table2"}
    np.testing.assert_allclose(fixture(fx, "places.table"), [0, 0, 0])
    door_x, door_y, door_yaw = fixture(fx, "places.door")
    hinge = fixture(fx, "door.hinge")
    assert door_y - ROOM_Y[0] == pytest.approx(1.6) and door_yaw == pytest.approx(-math.pi / 2)
    assert abs(door_x - hinge[0]) < 0.8
    lamp = fixture(fx, "button.pos")
    assert lamp[2] > 1.0 and abs(lamp[1] - ROOM_Y[0]) < 0.1
    bins = fx["bins"]
    assert bins["bin_left"][1] > bins["bin_right"][1]
    assert f.head.shape == (2,) and f.head == pytest.approx(HEAD_HOME, abs=1e-6)
    assert f.task["button.lit"] == 0.0


def test_objects_start_parked_and_move_when_placed(robot):
    robot.reset()
    spot = robot.work_spot()
    parked, _ = robot.object_pose("rice")
    assert parked[1] > 1.4 and parked[2] == pytest.approx(0.72 + 0.03, abs=2e-3)
    robot.place_object("rice", spot[:2], yaw=0.4)
    for _ in range(25):
        robot.step(STILL)
    pos, yaw = robot.object_pose("rice")
    np.testing.assert_allclose(pos, [spot[0], spot[1], spot[2] + 0.03], atol=3e-3)
    assert yaw == pytest.approx(0.4, abs=0.02) and robot.in_bin("rice") is None
    robot.place_object("rice", robot.fixtures()["bins"]["bin_right"][:2])
    assert robot.in_bin("rice") == "bin_right"
    robot.park_object("rice")
    np.testing.assert_allclose(robot.object_pose("rice")[0], parked, atol=2e-3)
    with pytest.raises(ParameterError, match="off the work table") as info:
        robot.place_object("rice", (3.0, 0.0))
    one_line(info)
    with pytest.raises(UnknownNameError, match="rice, raisins"):
        robot.place_object("sugar", spot[:2])


def test_door_and_button_switch_at_once(robot):
    robot.reset()
    robot.set_door(1.2)
    obs = robot.observation()
    assert obs.task["door.angle"] == pytest.approx(1.2) and obs.task["door.latched"] == 0.0
    for _ in range(10):
        obs = robot.step(STILL)
    assert obs.task["door.angle"] == pytest.approx(1.2, abs=0.01)  # it stays open
    robot.set_door(0.0)
    assert robot.observation().task["door.latched"] == 1.0
    robot.set_button(True)
    assert robot.observation().task["button.lit"] == 1.0
    with pytest.raises(ParameterError, match="door angle") as info:
        robot.set_door(float("nan"))
    one_line(info)
    with pytest.raises(ParameterError, match="0, 1.6"):
        robot.set_door(2.5)


def test_bad_lighting_and_fixture_calls_are_one_line_errors(robot):
    with pytest.raises(ParameterError, match="lighting scale") as info:
        robot.set_lighting(float("nan"))
    one_line(info)
    with pytest.raises(ParameterError, match="lighting scale"):
        robot.set_lighting(0.0)
    door = MobileManipulator("door", seed=0)
    with pytest.raises(ParameterError, match="room") as info:
        door.set_button(True)
    one_line(info)
    with pytest.raises(ParameterError, match="room") as info:
        door.step(ManipAction(np.zeros(6), head=(0.1, 0.2)))
    one_line(info)
    assert np.all(door.observation().head == 0.0)


# -- motion: head, base ----------------------------------------------------------------------
def test_head_commands_move_the_head_within_its_range(robot):
    robot.reset()
    for _ in range(25):
        obs = robot.step(ManipAction(np.zeros(6), head=(0.5, 0.2)))
    np.testing.assert_allclose(obs.head, [0.5, 0.2], atol=0.01)
    for _ in range(25):
        obs = robot.step(ManipAction(np.zeros(6), head=(9.0, -9.0)))
    np.testing.assert_allclose(obs.head, [1.0, -0.4], atol=0.01)  # clipped to the joint ranges
    with pytest.raises(ParameterError, match="pan, tilt") as info:
        ManipAction(np.zeros(6), head=(0.1, float("nan")))
    one_line(info)


def test_base_commands_drive_the_base_and_hold_the_arm(robot):
    obs = robot.reset()
    joints = obs.joints.copy()
    robot.set_base(0.0, 0.0, math.pi / 2)  # facing +y: base-frame vx is world +y
    for _ in range(50):
        obs = robot.step(ManipAction(np.zeros(6), base=np.array([0.4, 0.0, 0.0])))
    assert obs.base[1] > 0.3 and abs(obs.base[0]) < 0.02
    np.testing.assert_allclose(obs.joints, joints, atol=2e-3)
    for _ in range(25):
        obs = robot.step(ManipAction(np.zeros(6), base=np.array([5.0, 0.0, 0.0])))
    before = obs.base[:2].copy()
    obs = robot.step(ManipAction(np.zeros(6), base=np.array([5.0, 0.0, 0.0])))
    speed = np.linalg.norm(obs.base[:2] - before) / robot.dt
    assert 0.4 < speed <= 0.5 * 1.05  # clipped to BASE_SPEED
    with pytest.raises(ParameterError, match="vx, vy, wz") as info:
        ManipAction(np.zeros(6), base=np.array([0.1, np.nan, 0.0]))
    one_line(info)


# -- laser -------------------------------------------------------------------------------------
def test_the_laser_reads_the_wall_distance_and_never_the_robot(robot):
    robot.reset()
    robot.set_base(-2.0, 0.0, math.pi)  # facing the back wall from 1 m
    ranges = robot.laser(181)
    assert ranges.shape == (181,)
    assert ranges[90] == pytest.approx(-2.0 - 0.34 - ROOM_X[0], abs=1e-6)  # laser 0.34 m ahead
    robot.set_base(0.0, 0.0, 0.0)
    around = robot.laser(beams=5, fov=2 * math.pi)  # the back beams cross the base itself
    assert around[0] == pytest.approx(0.34 - ROOM_X[0], abs=1e-6)
    assert around[1] == pytest.approx(-ROOM_Y[0], abs=1e-6)  # right wall
    assert robot.laser(max_range=0.2).max() == pytest.approx(0.2)
    with pytest.raises(ParameterError, match="beams"):
        robot.laser(beams=0)


# -- images --------------------------------------------------------------------------------------
def test_a_placed_object_shows_its_photo_in_the_head_image(camera_robot):
    robot = camera_robot
    robot.reset()
    assert not robot.render_mask("rice", "head", 640, 480).any()  # parked out of view
    robot.place_object("rice", robot.work_spot()[:2])
    image = robot.render("head", 640, 480)
    mask = robot.render_mask("rice", "head", 640, 480)
    columns = np.flatnonzero(mask.any(axis=0))
    assert 60 <= columns[-1] - columns[0] + 1 <= 90  # a 10 cm object at the home tilt
    photo = bundled_photo("coffee").reshape(-1, 3).mean(axis=0)
    assert np.abs(image[mask].mean(axis=0) - photo).max() < 25
    assert image[mask].std() > 10  # textured, not one flat colour
    robot.park_object("rice")
    robot.place_object("raisins", robot.work_spot()[:2])
    cat = robot.render("head", 640, 480)[robot.render_mask("raisins", "head", 640, 480)]
    assert (
        np.abs(cat.mean(axis=0) - bundled_photo("chelsea").reshape(-1, 3).mean(axis=0)).max() < 25
    )


def test_camera_pose_and_fovy_project_the_object_into_its_mask(camera_robot):
    robot = camera_robot
    robot.reset()
    robot.place_object("rice", robot.work_spot()[:2])
    pos, rot = robot.camera_pose("head")
    np.testing.assert_allclose(rot.T @ rot, np.eye(3), atol=1e-9)
    centre = rot.T @ (robot.object_pose("rice")[0] - pos)  # camera frame: looks along -z
    focal = 240 / math.tan(math.radians(robot.camera_fovy("head")) / 2)
    u = 320 + focal * centre[0] / -centre[2]
    v = 240 - focal * centre[1] / -centre[2]
    assert robot.render_mask("rice", "head", 640, 480)[round(v), round(u)]


def test_the_head_pans_the_view(camera_robot):
    robot = camera_robot
    robot.reset()
    before = robot.render("head", 160, 120)
    for _ in range(25):
        robot.step(ManipAction(np.zeros(6), head=(HEAD_HOME[0] + 0.5, HEAD_HOME[1])))
    after = robot.render("head", 160, 120)
    assert np.abs(before.astype(int) - after).mean() > 10


def test_door_and_lamp_change_the_image_seen_from_the_door_place(camera_robot):
    robot = camera_robot
    fx = robot.reset().fixtures
    robot.set_base(*fx["places"]["door"])
    lamp = np.array(fx["button"]["pos"])
    target = (lamp + np.array(fx["door"]["hinge"])) / 2
    target[2] = 1.1
    for _ in range(25):
        robot.step(ManipAction(np.zeros(6), head=robot.look_at(target)))
    closed = robot.render("head", 320, 240).astype(int)
    robot.set_door(1.2)
    opened = robot.render("head", 320, 240).astype(int)
    robot.set_door(0.0)
    robot.set_button(True)
    lit = robot.render("head", 320, 240).astype(int)
    assert np.abs(opened - closed).mean() > 10
    changed = np.abs(lit - closed).max(axis=2) > 60
    assert 50 < changed.sum() < 2000  # the lamp only, brighter
    assert lit[changed].mean() > closed[changed].mean() + 60


def test_lighting_scales_the_image_brightness(camera_robot):
    robot = camera_robot
    robot.reset()
    normal = robot.render("head", 160, 120).mean()
    robot.set_lighting(0.7)
    dim = robot.render("head", 160, 120).mean()
    robot.reset()
    assert dim < normal - 20 and robot.render("head", 160, 120).mean() == pytest.approx(normal)
