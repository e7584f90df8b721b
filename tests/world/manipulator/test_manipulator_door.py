"""Door opening by a scripted sequence of twists: approach, grasp, turn the lever, pull the arc.

``open_door`` is the reference script the teachers follow; it uses only the robot's API
(``handle_grasp_pose``, ``handle_axis``, ``door_hinge``, ``step``).
"""

import numpy as np
import pytest

from repertoire.world.manipulator import ManipAction, MobileManipulator
from repertoire.world.manipulator.control import pose_twist


def act(twist: np.ndarray, gripper: float | None = None) -> ManipAction:
    """Track ``twist`` (world frame), with an optional gripper command."""
    return ManipAction(np.asarray(twist, dtype=float), gripper=gripper)


def approach(robot, obs, pos, rot, tol, steps, max_lin=0.25):
    """Drive the tool to a pose with the gripper open."""
    for _ in range(steps):
        obs = robot.step(
            act(pose_twist(pos, rot, obs.ee_pos, obs.ee_rot, gain=3.0, max_lin=max_lin), 1.0)
        )
        if np.linalg.norm(obs.ee_pos - pos) < tol:
            break
    return obs


def open_door(robot: MobileManipulator, target: float = 1.2, turn_to: float = 0.55):
    """Open the door to ``target`` rad; returns (final obs, max |force| seen [N], observations)."""
    seen = [robot.reset()]
    obs = seen[0]
    pos, rot = robot.handle_grasp_pose()
    obs = approach(robot, obs, pos - 0.08 * rot[:, 2], rot, 0.005, 250)  # in front of the lever
    for _ in range(150):  # onto it, slowly
        pos, rot = robot.handle_grasp_pose()
        obs = robot.step(act(pose_twist(pos, rot, obs.ee_pos, obs.ee_rot, 3.0, max_lin=0.1), 1.0))
        seen.append(obs)
        if np.linalg.norm(obs.ee_pos - pos) < 0.003:
            break
    for _ in range(25):  # close the gripper
        seen.append(obs := robot.step(act(np.zeros(6), 0.0)))
    for _ in range(150):  # turn the lever down
        pivot, axis = robot.handle_axis()
        w = 0.8 * axis
        seen.append(obs := robot.step(act(np.r_[np.cross(w, obs.ee_pos - pivot), w])))
        if obs.task["handle.angle"] > turn_to:
            break
    for _ in range(600):  # pull along the arc
        hinge, axis = robot.door_hinge()
        pivot, lever = robot.handle_axis()
        w = 0.3 * axis
        hold = 2.0 * (turn_to - obs.task["handle.angle"]) * lever  # keep the lever down
        v = np.cross(w, obs.ee_pos - hinge) + np.cross(hold, obs.ee_pos - pivot)
        seen.append(obs := robot.step(act(np.r_[v, w + hold])))
        if obs.task["door.angle"] > target:
            break
    max_force = max(float(np.linalg.norm(o.wrench[:3])) for o in seen)
    return obs, max_force, seen


@pytest.mark.parametrize("seed", [0, 3, 11])
def test_scripted_sequence_opens_the_door_beyond_one_radian(seed):
    robot = MobileManipulator("door", seed=seed)
    obs, max_force, seen = open_door(robot)
    assert obs.grasped == "handle"
    assert obs.task["door.angle"] > 1.0
    assert all(np.all(np.isfinite(o.wrench)) for o in seen)
    assert max_force < 500.0
    # pulling showed up at the wrist: the door's damping resists along the arc
    assert max(np.linalg.norm(o.wrench[:3]) for o in seen[-50:]) > 1.0


def test_forces_stay_bounded_over_ten_seeds():
    robot = MobileManipulator("door", seed=20)
    for seed in range(20, 30):
        robot.reset(seed=seed)
        obs, max_force, _ = open_door(robot, target=0.6)
        assert obs.task["door.angle"] > 0.6 and max_force < 500.0, (seed, max_force)


def test_the_latch_holds_until_the_lever_turns_and_the_spring_returns_it():
    robot = MobileManipulator("door", seed=1)
    obs = robot.reset()
    pos, rot = robot.handle_grasp_pose()
    obs = approach(robot, obs, pos - 0.08 * rot[:, 2], rot, 0.005, 250)
    obs = approach(robot, obs, pos, rot, 0.003, 150, max_lin=0.1)
    for _ in range(25):
        obs = robot.step(act(np.zeros(6), 0.0))
    assert obs.grasped == "handle" and obs.task["door.latched"] == 1.0
    hinge, axis = robot.door_hinge()
    for _ in range(40):  # pull without turning: latched
        obs = robot.step(act(np.r_[np.cross(0.3 * axis, obs.ee_pos - hinge), 0.3 * axis]))
    assert obs.task["door.angle"] < 0.05
    robot.reset()
    obs, _, _ = open_door(robot, target=0.3)
    assert obs.task["door.latched"] == 0.0 and obs.task["handle.angle"] > 0.4
    for _ in range(50):  # let go: the spring lifts the lever
        obs = robot.step(act(np.zeros(6), 1.0))
    assert obs.grasped is None and obs.task["handle.angle"] < 0.05
    assert obs.task["door.angle"] > 0.25  # a damped door stays roughly open
