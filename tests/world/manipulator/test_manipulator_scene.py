"""The MJCF scene: every task compiles, seeds draw layouts, UR5 kinematics, light contacts."""

import math

import mujoco
import numpy as np
import pytest

from repertoire.errors import SceneError, UnknownNameError
from repertoire.world.manipulator import scene as scene_module
from repertoire.world.manipulator.scene import TASKS, UR5_DH, build_scene, draw_layout


def dh_forward(q: np.ndarray) -> np.ndarray:
    """UR5 flange pose in the arm base frame from the Denavit-Hartenberg table."""
    t = np.eye(4)
    for (a, d, alpha), th in zip(UR5_DH, q):
        ct, st, ca, sa = math.cos(th), math.sin(th), math.cos(alpha), math.sin(alpha)
        t = t @ np.array(
            [
                [ct, -st * ca, st * sa, a * ct],
                [st, ct * ca, -ct * sa, a * st],
                [0, sa, ca, d],
                [0, 0, 0, 1],
            ]
        )
    return t


@pytest.mark.parametrize("task", sorted(TASKS))
def test_every_task_compiles_with_its_fixtures(task):
    scene = build_scene(task, seed=4)
    assert scene.model.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    assert scene.model.ncam == 2
    assert ("door_hinge" in scene.ids) == ("door" in scene.tasks)
    assert ("pane" in scene.ids) == ("window" in scene.tasks)
    assert ("red_box_body" in scene.ids) == ("table" in scene.tasks)


def test_unknown_task_lists_the_choices():
    with pytest.raises(UnknownNameError, match="household"):
        build_scene("kitchen", 0)


def test_layout_is_seeded_and_varies():
    assert draw_layout("household", 3) == draw_layout("household", 3)
    a, b = draw_layout("door", 1), draw_layout("door", 2)
    assert a.door != b.door and a.handle_height != b.handle_height
    t = draw_layout("table", 5)
    assert set(t.objects) == {"red_box", "green_cylinder", "blue_box"}


def test_arm_follows_the_ur5_dh_table():
    scene = build_scene("door", 0)
    model, data = scene.model, mujoco.MjData(scene.model)
    base = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "arm_base")
    rng = np.random.default_rng(0)
    for _ in range(5):
        q = rng.uniform(-3, 3, 6)
        data.qpos[scene.arm_qpos] = q
        mujoco.mj_kinematics(model, data)
        tb, tf = np.eye(4), np.eye(4)
        tb[:3, :3], tb[:3, 3] = data.xmat[base].reshape(3, 3), data.xpos[base]
        tf[:3, :3] = data.site_xmat[scene.ids["ft_site"]].reshape(3, 3)
        tf[:3, 3] = data.site_xpos[scene.ids["ft_site"]]
        np.testing.assert_allclose(np.linalg.inv(tb) @ tf, dh_forward(q), atol=1e-9)


def test_only_the_tool_and_objects_collide():
    scene = build_scene("household", 0)
    model = scene.model
    colliding = {
        model.geom(i).name
        for i in range(model.ngeom)
        if model.geom_contype[i] or model.geom_conaffinity[i]
    }
    assert colliding == {"floor", "pane", "finger_left_g", "finger_right_g", "sponge"}


def test_a_scene_that_fails_to_compile_says_so_in_one_line(monkeypatch):
    monkeypatch.setattr(scene_module, "scene_xml", lambda task, layout: "<mujoco><bad/></mujoco>")
    with pytest.raises(SceneError, match="failed to compile") as info:
        build_scene("door", 0)
    assert "\n" not in str(info.value)
