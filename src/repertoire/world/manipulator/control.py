"""Low-level Cartesian control: damped least squares, admittance, and twist/wrench frame changes.

    >>> qdot = dls_velocities(jacobian, twist, damping=0.05, weights=np.ones(9))
    >>> twist = admittance_twist(wrench_world, dead_band_force=2.0, dead_band_torque=0.2,
    ...                          gain_lin=0.01, gain_ang=0.1)

Conventions: a twist is ``(vx, vy, vz, wx, wy, wz)`` and a wrench ``(fx, fy, fz, tx, ty, tz)``,
linear part first; ``rot`` is the rotation matrix ``world <- tool`` (the frame changes are
``world.geometry.to_frame`` / ``from_frame`` under the names a controller reads). Pure NumPy, no
MuJoCo, so behaviors and learners can use these without a simulator.
"""

from __future__ import annotations

import numpy as np

from repertoire.errors import ParameterError
from repertoire.world.geometry import from_frame, to_frame


def dls_velocities(
    jacobian: np.ndarray, twist: np.ndarray, damping: float, weights: np.ndarray | None = None
) -> np.ndarray:
    """Joint velocities that track ``twist`` by weighted damped least squares.

    ``weights`` (n,) are the mobilities of the joints: ``qdot = W J^T (J W J^T + damping^2 I)^-1 v``
    with ``W = diag(weights)``, so a joint of weight 0 never moves and a joint of weight 0.1 takes
    a tenth of the share it would take at weight 1 (how the base is made to yield to the arm).
    """
    jac = np.asarray(jacobian, dtype=float)
    v = np.asarray(twist, dtype=float)
    if jac.ndim != 2 or v.shape != (jac.shape[0],):
        raise ParameterError(
            f"twist of shape {v.shape} does not match a Jacobian of shape "
            f"{jac.shape}; pass one value per Jacobian row"
        )
    w = np.ones(jac.shape[1]) if weights is None else np.asarray(weights, dtype=float)
    if w.shape != (jac.shape[1],) or np.any(w < 0):
        raise ParameterError("weights must be one non-negative number per joint")
    jw = jac * w  # J W
    gram = jw @ jac.T + (damping**2) * np.eye(jac.shape[0])
    return jw.T @ np.linalg.solve(gram, v)


def radial_dead_band(values: np.ndarray, width: float) -> np.ndarray:
    """Shrink a vector's length by ``width`` (zero inside the band), keeping its direction.

    Radial: the vector is treated as one quantity (a force, a posture error), so its direction
    never changes; ``behaviors.constraints.axis_dead_band`` is the per-axis kind.
    """
    values = np.asarray(values, dtype=float)
    norm = float(np.linalg.norm(values))
    if norm <= width or norm == 0.0:
        return np.zeros_like(values)
    return values * (1.0 - width / norm)


def admittance_twist(
    wrench_world: np.ndarray,
    dead_band_force: float,
    dead_band_torque: float,
    gain_lin: float,
    gain_ang: float,
) -> np.ndarray:
    """The twist that makes the tool yield to a measured wrench (arm dragging, force following).

    The force and the torque each pass a radial dead band (sensor noise and small contact forces
    move nothing), then scale by ``gain_lin`` [m/s per N] and ``gain_ang`` [rad/s per N m]: the
    end effector moves along the push it feels, as when a person drags the gripper.
    """
    wrench = np.asarray(wrench_world, dtype=float)
    if wrench.shape != (6,):
        raise ParameterError(f"a wrench has 6 values (fx, fy, fz, tx, ty, tz), got {wrench.shape}")
    return np.concatenate(
        (
            gain_lin * radial_dead_band(wrench[:3], dead_band_force),
            gain_ang * radial_dead_band(wrench[3:], dead_band_torque),
        )
    )


def twist_tool_to_world(twist_tool: np.ndarray, rot: np.ndarray) -> np.ndarray:
    """Express a twist given in the tool frame in the world frame (same reference point)."""
    return from_frame(np.asarray(twist_tool, dtype=float), rot)


def twist_world_to_tool(twist_world: np.ndarray, rot: np.ndarray) -> np.ndarray:
    """Express a world-frame twist in the tool frame (same reference point)."""
    return to_frame(np.asarray(twist_world, dtype=float), rot)


def wrench_tool_to_world(wrench_tool: np.ndarray, rot: np.ndarray) -> np.ndarray:
    """Express a wrench given in the tool frame in the world frame (same reference point)."""
    return from_frame(np.asarray(wrench_tool, dtype=float), rot)


def wrench_world_to_tool(wrench_world: np.ndarray, rot: np.ndarray) -> np.ndarray:
    """Express a world-frame wrench in the tool frame (same reference point)."""
    return to_frame(np.asarray(wrench_world, dtype=float), rot)


def shift_wrench(wrench: np.ndarray, from_point: np.ndarray, to_point: np.ndarray) -> np.ndarray:
    """Move a wrench's reference point: same force, torque about ``to_point`` (one frame)."""
    w = np.asarray(wrench, dtype=float)
    r = np.asarray(from_point, dtype=float) - np.asarray(to_point, dtype=float)
    return np.concatenate((w[:3], w[3:] + np.cross(r, w[:3])))


def shift_twist(twist: np.ndarray, from_point: np.ndarray, to_point: np.ndarray) -> np.ndarray:
    """Move a twist's reference point: same angular velocity, linear velocity at ``to_point``."""
    t = np.asarray(twist, dtype=float)
    r = np.asarray(to_point, dtype=float) - np.asarray(from_point, dtype=float)
    return np.concatenate((t[:3] + np.cross(t[3:], r), t[3:]))


def rotation_error(target: np.ndarray, current: np.ndarray) -> np.ndarray:
    """Rotation vector (world frame) that turns ``current`` into ``target`` (both world <- tool)."""
    err = np.asarray(target) @ np.asarray(current).T
    angle = float(np.arccos(np.clip((np.trace(err) - 1.0) / 2.0, -1.0, 1.0)))
    axis = np.array([err[2, 1] - err[1, 2], err[0, 2] - err[2, 0], err[1, 0] - err[0, 1]])
    s = np.linalg.norm(axis)
    if s < 1e-9:
        if angle < 1e-6:
            return np.zeros(3)
        # 180 degrees: the axis is the eigenvector of eigenvalue 1
        vals, vecs = np.linalg.eigh((err + err.T) / 2.0)
        return angle * vecs[:, int(np.argmax(vals))]
    return angle * axis / s


def pose_twist(
    target_pos: np.ndarray,
    target_rot: np.ndarray,
    pos: np.ndarray,
    rot: np.ndarray,
    gain: float = 2.0,
    max_lin: float = 0.25,
    max_ang: float = 0.8,
) -> np.ndarray:
    """A world twist that drives the tool toward a target pose (proportional, speed-limited)."""
    v = gain * (np.asarray(target_pos, dtype=float) - np.asarray(pos, dtype=float))
    w = gain * rotation_error(target_rot, rot)
    nv, nw = np.linalg.norm(v), np.linalg.norm(w)
    if nv > max_lin:
        v *= max_lin / nv
    if nw > max_ang:
        w *= max_ang / nw
    return np.concatenate((v, w))
