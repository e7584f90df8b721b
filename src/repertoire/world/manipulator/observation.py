"""The mobile manipulator's sensor snapshot: tool pose and twist, wrist wrench, joints, task state.

    >>> obs = robot.step(np.zeros(6))
    >>> obs.wrench[:3]            # force the environment exerts on the tool, tool frame [N]
    >>> obs.task["door.angle"]    # how far the door is open [rad]

Frames: world is z up; the tool frame has z along the approach direction (out of the flange,
between the fingers), y along the finger opening, x = y cross z. Twists are
``(vx, vy, vz, wx, wy, wz)`` of the tool site in the world frame; wrenches are
``(fx, fy, fz, tx, ty, tz)`` in the tool frame about the tool site.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True, eq=False)
class ManipObservation:
    """One synchronous reading of the manipulator's sensors at time ``t``."""

    t: float                         # simulation time [s]
    ee_pos: np.ndarray               # (3,) tool-site position, world frame [m]
    ee_quat: np.ndarray              # (4,) w, x, y, z of world <- tool
    ee_rot: np.ndarray               # (3, 3) world <- tool
    ee_twist: np.ndarray             # (6,) measured tool-site twist, world frame [m/s, rad/s]
    wrench: np.ndarray               # (6,) external wrench ON the tool, tool frame [N, N m];
                                     # tool gravity and inertia removed, zero when untouched
    joints: np.ndarray               # (6,) arm joint angles [rad]
    base: np.ndarray                 # (3,) base x, y [m], yaw [rad]
    gripper: float                   # finger opening in [0, 1], 1 = open
    grasped: str | None              # what is held ("handle", an object name) or None
    task: dict[str, float] = field(default_factory=dict)  # door.angle, handle.angle [rad],
                                                           # window.wiped [0, 1], door.latched

    def wrench_world(self) -> np.ndarray:
        """The wrench rotated into the world frame (still about the tool site)."""
        return np.concatenate((self.ee_rot @ self.wrench[:3], self.ee_rot @ self.wrench[3:]))

    def twist_tool(self) -> np.ndarray:
        """The measured twist rotated into the tool frame."""
        return np.concatenate((self.ee_rot.T @ self.ee_twist[:3], self.ee_rot.T @ self.ee_twist[3:]))
