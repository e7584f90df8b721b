"""Window wiping: press the sponge on the pane and raster; the wipe grid counts the coverage."""

import numpy as np
import pytest

from repertoire.world.manipulator import ManipAction, MobileManipulator
from repertoire.world.manipulator.control import pose_twist, rotation_error
from repertoire.world.manipulator.scene import SPONGE_REACH


def wipe(robot: MobileManipulator, rows: int = 6, press: float = 10.0, touch: bool = True):
    """Raster the wipe region with the sponge pressed at ``press`` N; returns (obs, max force)."""
    obs = robot.reset()
    centre, normal, half, tangents = robot.window_region()
    z = -normal
    rot = np.column_stack((np.cross(tangents[1], z), tangents[1], z))
    stand_off = SPONGE_REACH + (0.05 if touch else 0.12)
    start = centre + (-half[0] + 0.03) * tangents[0] + (-half[1] + 0.03) * tangents[1]
    for _ in range(400):
        goal = start + normal * stand_off
        obs = robot.step(ManipAction(pose_twist(goal, rot, obs.ee_pos, obs.ee_rot, gain=3.0)))
        if np.linalg.norm(obs.ee_pos - goal) < 0.005:
            break
    max_force = 0.0
    for k, v in enumerate(np.linspace(-half[1] + 0.03, half[1] - 0.03, rows)):
        ends = (-half[0] + 0.03, half[0] - 0.03)[:: (1 if k % 2 == 0 else -1)]
        for goal_u in ends:
            for _ in range(400):
                f_n = float(obs.wrench_world()[:3] @ normal)  # the pane pushes back
                u, w = tangents @ (obs.ee_pos - centre)
                vt = 1.5 * (goal_u - u) * tangents[0] + 1.5 * (v - w) * tangents[1]
                vt *= min(1.0, 0.15 / max(np.linalg.norm(vt), 1e-9))
                vn = -0.004 * (press - f_n) * normal if touch else np.zeros(3)
                obs = robot.step(ManipAction(np.r_[vt + vn, 2.0 * rotation_error(rot, obs.ee_rot)]))
                max_force = max(max_force, float(np.linalg.norm(obs.wrench[:3])))
                if abs(goal_u - u) < 0.01 and abs(v - w) < 0.01 and (f_n > press / 2 or not touch):
                    break
    return obs, max_force


@pytest.mark.parametrize("seed", [0, 5])
def test_pressed_raster_covers_most_of_the_pane(seed):
    obs, max_force = wipe(MobileManipulator("window", seed=seed))
    assert obs.task["window.wiped"] > 0.6
    assert max_force < 500.0


def test_moving_in_the_air_wipes_nothing():
    obs, max_force = wipe(MobileManipulator("window", seed=2), rows=2, touch=False)
    assert obs.task["window.wiped"] == 0.0 and max_force < 1e-6
