"""Low-level Cartesian control: damped least squares, admittance, and twist/wrench frame changes.

    >>> qdot = dls_velocities(jacobian, twist, damping=0.05, weights=np.ones(9))
    >>> twist = admittance_twist(wrench_world, dead_band_force=2.0, dead_band_torque=0.2,
    ...                          gain_lin=0.01, gain_ang=0.1)

    >>> external = gravity_compensate(robot.raw_ft(), rot_ft, mass=1.0, com_in_sensor=com)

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


def saturate(values: np.ndarray, limit: float) -> np.ndarray:
    """Shorten a vector to at most ``limit`` long, keeping its direction (a hand's force cap).

    The radial counterpart of clipping: the direction of a push never changes, only its size.
    """
    values = np.asarray(values, dtype=float)
    if not (np.isfinite(limit) and limit >= 0):
        raise ParameterError(f"a saturation limit must be a finite number >= 0, got {limit}")
    norm = float(np.linalg.norm(values))
    return values if norm <= limit else values * (limit / norm)


#: the sign of a raw F/T reading: the wrench the wrist exerts on the tool (MuJoCo's ``force``
#: and ``torque`` sensors), or the wrench the tool exerts on the wrist (its load)
FT_CONVENTIONS = ("reaction", "load")


def gravity_wrench(
    rot_world_from_sensor: np.ndarray, mass: float, com_in_sensor: np.ndarray, g: float = 9.81
) -> np.ndarray:
    """The tool's weight as a wrench about the sensor origin, in the sensor frame (fx..tz).

    World z is up, so the weight is ``mass * (0, 0, -g)`` rotated into the sensor frame, acting
    at the tool's centre of mass ``com_in_sensor`` [m] (the torque is ``com x weight``).
    """
    rot = np.asarray(rot_world_from_sensor, dtype=float)
    com = np.asarray(com_in_sensor, dtype=float)
    if rot.shape != (3, 3) or com.shape != (3,):
        raise ParameterError(
            f"gravity needs a (3, 3) rotation world <- sensor and a (3,) centre of mass, got "
            f"{rot.shape} and {com.shape}"
        )
    if not (np.isfinite(mass) and mass >= 0 and np.isfinite(g)):
        raise ParameterError(f"the tool's mass must be a finite number >= 0 kg, got {mass}")
    weight = mass * (rot.T @ np.array([0.0, 0.0, -g]))
    return np.concatenate((weight, np.cross(com, weight)))


def gravity_compensate(
    raw_ft: np.ndarray,
    rot_world_from_sensor: np.ndarray,
    mass: float,
    com_in_sensor: np.ndarray,
    g: float = 9.81,
    *,
    convention: str = "reaction",
) -> np.ndarray:
    """The external wrench on the tool from a raw F/T reading: the tool's weight taken out.

    The paper's step (section V-B): "the current arm configuration is then used to subtract
    the influence of gravity on the end-effector". The arm configuration enters as
    ``rot_world_from_sensor``, the sensor's orientation; ``mass`` [kg] and ``com_in_sensor``
    [m] are the tool's (everything behind the sensor). The result is the wrench the world (a
    hand, a contact) exerts on the tool, about the sensor origin, in the sensor frame: zero for
    a tool held still and untouched, ``+F`` for a hand pushing with ``F`` (the sign of
    ``ManipObservation.wrench``; ``shift_wrench`` moves it to the tool site).

    ``convention`` is the sign of ``raw_ft``: ``"reaction"``, the wrench the wrist exerts on
    the tool (MuJoCo's force/torque sensors: a tool hanging still reads ``-weight``, force up);
    ``"load"``, the wrench the tool exerts on the wrist (reads ``+weight``). Inertial forces
    of an accelerating tool stay in the result (the paper removes gravity only).
    """
    raw = np.asarray(raw_ft, dtype=float)
    if raw.shape != (6,):
        raise ParameterError(
            f"a raw F/T reading has 6 values (fx, fy, fz, tx, ty, tz), got {raw.shape}"
        )
    if convention not in FT_CONVENTIONS:
        raise ParameterError(
            f"unknown F/T sign convention {convention!r}; use one of {', '.join(FT_CONVENTIONS)}"
        )
    weight = gravity_wrench(rot_world_from_sensor, mass, com_in_sensor, g)
    # at rest the wrist balances weight and external wrench: reaction = -(weight + external)
    return (-raw if convention == "reaction" else raw) - weight
