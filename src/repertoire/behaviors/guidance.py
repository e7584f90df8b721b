"""Guidance: how a hand or an operator drives the tool on the axes a behavior leaves free.

The scripted teachers (``demonstration.teachers.manipulation``) and the diagram executor
(``programs.sequencer``) drive the same motions: a hand dragging the tool toward a goal, an
operator giving way to the strain felt at the wrist, the sponge squared to the pane and walked
over it in lanes, the gripper following a door's arc about its hinge. They are written once
here, in the world frame, from a few arrays of the observation and its fixtures::

    >>> force = guide_force(obs.ee_pos, target)               # (3,) hand drag toward target [N]
    >>> give = yield_twist(obs.wrench_world())                # (6,) move along the strain felt
    >>> plan = wipe_lanes(centre, normal, half, tangents, obs.ee_pos, sponge_half=0.035)
    >>> walk = LaneWalk(plan)
    >>> offset = walk.step(obs.ee_pos, obs.ee_rot)            # toward the next lane point
    >>> arc = DoorArc(hinge, axis, last=0.0)
    >>> arc.track(obs.task["door.angle"], obs.dt)
    >>> twist = arc.twist(give, obs.ee_pos, obs.ee_rot, obs.task["door.angle"])

The teacher scales the hand's spring by its style's speed; the executor uses the defaults
(the same spring a scripted person pulls with). Pure NumPy, no simulator.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from repertoire.world.geometry import unit

#: The dragging hand: spring stiffness [N/m], force cap [N] and the lead [N] it always gives
#: beyond the admittance dead band (reached within LEAD_RAMP of the goal).
HAND_STIFFNESS, HAND_CAP, HAND_LEAD = 400.0, 40.0, 2.5
LEAD_RAMP = 0.004  # [m]
#: How readily an operator gives way on free axes: [m/s per N], [rad/s per N m]
#: (higher rotational gains oscillate against a weld).
YIELD_GAIN, YIELD_GAIN_ROT = 0.002, 0.05
PRE_GRASP = 0.09  # [m] the pre-grasp point lies this far back along the handle's approach axis
PRE_CONTACT = 0.07  # [m] in front of the pane before pressing
PRESS_SPRING = 150.0  # [N/m] keeps the pressed sponge over the first lane's start
LANE_OVERLAP = 0.3  # fraction of the sponge width that wipe lanes overlap
LANE_MARGIN = 0.35  # lanes stay this fraction of the sponge width inside the wipe region
LANE_REACHED = 0.02  # [m] a lane point this close (in the pane's plane) is reached
LANE_CAP = 25.0  # [N] the hand guiding the sponge pushes at most this (times the speed)
SQUARE_GAIN = 1.5  # [rad/s per rad] turning the sponge's face onto the pane
SQUARED = 0.02  # sin of the tilt below which the sponge counts as square to the pane
LATCH_CLEAR = 0.08  # [rad] a door open this far is clear of the latch
LEVEL_GAIN = 1.5  # [rad/s per unit tilt] levelling the tool (tool x horizontal) while pulling
#: The door-rate filter: this share of the previous estimate plus RATE_NEW of this step's rate.
RATE_KEEP, RATE_NEW = 0.8, 0.2


def guide_force(
    pos: np.ndarray,
    target: np.ndarray,
    *,
    stiffness: float = HAND_STIFFNESS,
    cap: float = HAND_CAP,
    lead: float = HAND_LEAD,
) -> np.ndarray:
    """A capped spring with a lead from ``pos`` toward ``target``: a hand dragging the tool [N].

    The lead (a constant push that fades in over the last LEAD_RAMP) gets the tool through the
    admittance dead band near the goal; zero within 0.1 mm.
    """
    error = np.asarray(target, dtype=float) - np.asarray(pos, dtype=float)
    distance = float(np.linalg.norm(error))
    if distance < 1e-4:
        return np.zeros(3)
    push = lead * min(1.0, distance / LEAD_RAMP)
    return unit(error) * min(push + stiffness * distance, cap)


def yield_twist(
    wrench_world: np.ndarray, gain: float = YIELD_GAIN, gain_rot: float = YIELD_GAIN_ROT
) -> np.ndarray:
    """Move along the strain felt in the wrist (world frame), so nothing winds up on free axes.

    This is the semi-haptic display of the paper: an operator who feels the door's arc or the
    lever's spring gives way to it. NaN readings move nothing.
    """
    w = np.nan_to_num(np.asarray(wrench_world, dtype=float))
    return np.concatenate((gain * w[:3], gain_rot * w[3:]))


def grasp_points(
    pos: np.ndarray, rot: np.ndarray, offset: ArrayLike, pre_grasp: float = PRE_GRASP
) -> tuple[np.ndarray, np.ndarray]:
    """The grasp point (the handle's grasp pose plus ``offset`` in its frame) and the pre-grasp
    point ``pre_grasp`` back along its approach axis (z)."""
    rot = np.asarray(rot, dtype=float)
    grasp = np.asarray(pos, dtype=float) + rot @ np.asarray(offset, dtype=float)
    return grasp, grasp - pre_grasp * rot[:, 2]


def press_force(pos: np.ndarray, start: np.ndarray, normal: np.ndarray, press: float) -> np.ndarray:
    """Push the sponge into the pane with ``press`` [N] while a light spring keeps it over
    ``start`` in the pane's plane (``normal`` points toward the robot)."""
    in_plane = start - pos
    in_plane -= np.dot(in_plane, normal) * normal
    return -press * normal + PRESS_SPRING * in_plane


def square_to(ee_rot: np.ndarray, normal: np.ndarray) -> np.ndarray:
    """The (6,) twist that turns the tool's z axis into the surface of ``normal`` (rotations)."""
    z = np.asarray(ee_rot)[:, 2]
    return np.concatenate((np.zeros(3), SQUARE_GAIN * np.cross(z, -normal)))


@dataclass(frozen=True, eq=False)
class WipePlan:
    """Boustrophedon lane points over a wipe region, and the region's frame."""

    lanes: tuple[np.ndarray, ...]  # (3,) points in order: both ends of each lane, alternating
    normal: np.ndarray  # (3,) unit normal of the pane, toward the robot
    centre: np.ndarray  # (3,) centre of the wipe region


def wipe_lanes(
    centre: np.ndarray,
    normal: np.ndarray,
    half: np.ndarray,
    tangents: np.ndarray,
    ee_pos: np.ndarray,
    *,
    sponge_half: float,
    overlap: float = LANE_OVERLAP,
) -> WipePlan:
    """Lanes that cover the wipe region (half extents ``half`` along ``tangents``) with a sponge
    of half side ``sponge_half``, each overlapping the last by ``overlap`` of its width.

    The normal is turned toward ``ee_pos`` (the tool's side of the pane).
    """
    centre = np.asarray(centre, dtype=float)
    normal = unit(np.asarray(normal, dtype=float))
    half = np.asarray(half, dtype=float)
    tangents = np.asarray(tangents, dtype=float)
    if np.dot(normal, ee_pos - centre) < 0:
        normal = -normal
    u, v = unit(tangents[0]), unit(tangents[1])
    width = 2.0 * sponge_half
    spacing = max(0.02, width * (1.0 - overlap))
    margin = LANE_MARGIN * width
    hu, hv = max(float(half[0]) - margin, 0.0), max(float(half[1]) - margin, 0.0)
    n_lanes = max(2, int(np.ceil(2 * hv / spacing)) + 1)
    points = []
    for k, off in enumerate(np.linspace(hv, -hv, n_lanes)):
        for end in (-hu, hu) if k % 2 == 0 else (hu, -hu):
            points.append(centre + end * u + off * v)
    return WipePlan(tuple(points), normal, centre)


@dataclass(eq=False)
class LaneWalk:
    """Walking the sponge over a wipe plan: square it to the pane first, then point to point.

    Starts at the second lane point (the sponge was pressed on at the first).
    """

    plan: WipePlan
    k: int = 1  # index of the lane point being walked to
    squared: bool = False  # whether the sponge has been square to the pane once

    @property
    def finished(self) -> bool:
        """Every lane point has been reached."""
        return self.k >= len(self.plan.lanes)

    def step(self, ee_pos: np.ndarray, ee_rot: np.ndarray) -> np.ndarray | None:
        """The in-plane offset from the tool to the current lane point (the next one once this
        is reached), or None when finished or while the sponge is still being squared."""
        if self.finished:
            return None
        normal = self.plan.normal
        if (
            not self.squared
            and float(np.linalg.norm(np.cross(np.asarray(ee_rot)[:, 2], -normal))) > SQUARED
        ):
            return None
        self.squared = True
        error = self.plan.lanes[self.k] - ee_pos
        error = error - np.dot(error, normal) * normal
        if float(np.linalg.norm(error)) < LANE_REACHED:
            self.k += 1
        return error


@dataclass(eq=False)
class DoorArc:
    """Following a door's arc about its hinge at the door's own (filtered) rate while pulling.

    ``track`` once per step with the door angle, then ``twist``: the operator's twist plus the
    rotation about the hinge (when steering), and the tool kept level once the door is clear of
    the latch (the pulling behavior holds omega_x,ee = 0, so a rolled tool could not turn with
    the door), or kept from turning about tool z while still at the frame (the lever stays down).
    """

    hinge: np.ndarray  # (3,) a point on the hinge axis
    axis: np.ndarray  # (3,) unit hinge axis, opening positive
    last: float  # door angle at the previous step [rad]
    rate: float = 0.0  # filtered opening rate [rad/s]

    def track(self, angle: float, dt: float) -> None:
        """Update the opening-rate estimate with this step's door ``angle``."""
        self.rate = RATE_KEEP * self.rate + RATE_NEW * (angle - self.last) / dt
        self.last = angle

    def twist(
        self,
        base: np.ndarray,
        ee_pos: np.ndarray,
        ee_rot: np.ndarray,
        angle: float,
        *,
        steer: bool = True,
    ) -> np.ndarray:
        """``base`` plus the arc about the hinge (if ``steer``), levelled or held about tool z."""
        twist = np.array(base, dtype=float)
        if steer:
            omega = max(self.rate, 0.0) * self.axis
            twist = twist + np.concatenate((np.cross(omega, ee_pos - self.hinge), omega))
        z = np.asarray(ee_rot)[:, 2]
        if angle > LATCH_CLEAR:
            tilt = float(ee_rot[2, 0])  # tool x . world z
            twist = twist - np.concatenate((np.zeros(3), LEVEL_GAIN * tilt * z))
        else:
            twist[3:] -= np.dot(twist[3:], z) * z
        return twist
