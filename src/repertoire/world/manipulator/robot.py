"""The force-controlled mobile manipulator: whole-body tool-twist control, grasping, door, window.

    >>> robot = MobileManipulator("door")                 # physics 500 Hz, control 50 Hz
    >>> obs = robot.reset(seed=2)                         # the layout of seed 2
    >>> pos, rot = robot.handle_grasp_pose()              # or fixture(obs.fixtures, ...)
    >>> obs = robot.step(ManipAction(pose_twist(pos, rot, obs.ee_pos, obs.ee_rot), gripper=1.0))
    >>> lift = np.array([0, 0, 15.0, 0, 0, 0])            # a person lifts the gripper by hand
    >>> obs = robot.step(ManipAction(admittance_twist(obs.wrench_world(), 2.0, 0.2, 0.01, 0.1),
    ...                              hand_force=lift))

It satisfies ``repertoire.world.base.Robot``: ``reset(seed)`` lays out the scene and returns the
first ``ManipObservation``; ``step(ManipAction)`` tracks a tool twist (world frame) for one
control period, with the action's gripper command and hand wrench, and returns the next one.

Seeding (base.py's rule): an integer seed draws the layout (door, window, table and objects,
``scene.draw_layout``) and the scene is rebuilt when the seed changes; ``reset()`` without a
seed goes on with the layout of the previous reset. The constructor's ``seed`` is that previous
reset: a fresh robot is at home in the layout of ``seed`` (0 by default), so ``reset()`` on it
is ``reset(seed)``. The robot draws no noise. Data flow of one ``step``::

    action.twist (world) --DLS on the tool-site Jacobian (base x, y, yaw + 6 arm joints)--> qdot
    qdot --limits--> integrated-velocity servos      action.hand_force --> xfrc on the tool
        --MuJoCo, n substeps--> state
    state --> grasp / latch / wipe bookkeeping --> ManipObservation (wrench at the tool site,
        fixtures: what a person sees of the room)

The room task (``room.py``) adds what the graphical-programming experiment needs: photo boxes
(``objects``, parked on a second table until ``place_object`` puts one on the work table), a
pan-tilt head (``ManipAction.head``), driving the base alone (``ManipAction.base``), a planar
laser (``laser``), run-time switches for the door, the status lamp and the lighting, and ground
truth for vision (``render_mask``, ``camera_pose``, ``camera_fovy``)::

    >>> robot = MobileManipulator("room", seed=0, objects=[parse_object("rice=coffee")])
    >>> robot.place_object("rice", robot.work_spot()[:2], yaw=0.0)
    >>> obs = robot.step(ManipAction(np.zeros(6), head=robot.look_at(robot.work_spot())))
    >>> mask = robot.render_mask("rice", "head", 640, 480)

The wrench is the external wrench on the tool subtree (everything behind the wrist F/T sensor:
contacts, grasp constraints, a hand's push), summed from MuJoCo's ``cfrc_ext`` and moved to the
tool site: it is the F/T sensor reading with the tool's gravity and inertia removed (the raw
sensor is ``raw_ft()``), and exactly zero when nothing touches the tool.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from typing import Any

import mujoco
import numpy as np

from repertoire.errors import ParameterError, UnknownNameError
from repertoire.world.base import DEFAULT_SEED
from repertoire.world.manipulator import room
from repertoire.world.manipulator.control import radial_dead_band
from repertoire.world.manipulator.laser import LASER_MOUNT, laser_angles, laser_scan
from repertoire.world.manipulator.observation import ManipAction, ManipObservation
from repertoire.world.manipulator.photos import ObjectSpec
from repertoire.world.manipulator.rendering import SceneCamera, camera_id
from repertoire.world.manipulator.scene import (
    ARM_HOME,
    FINGER_TRAVEL,
    SPONGE_HALF,
    Scene,
    build_scene,
)

log = logging.getLogger(__name__)

MIN_PHYSICS_RATE = 200.0  # [Hz] below this the servos and contacts are not stable
GRASP_RADIUS = 0.03  # tool site within this of a grasp point when closing [m]
GRASP_WINDOW = 0.4  # a grasp can catch only this long after the close command [s]
LATCH_ANGLE = 0.4  # handle angle that frees the door [rad]
LATCH_CLOSED = 0.02  # door angle below which the latch re-engages [rad]
WIPE_CELL = 0.02  # wipe grid resolution on the pane [m]
BASE_SPEED = 0.5  # [m/s]
BASE_TURN = 0.8  # [rad/s]
ARM_SPEED = 2.0  # [rad/s] per joint
# mobility weights of (base x, base y, base yaw, 6 arm joints): the arm does most of the work
BODY_WEIGHTS = np.array([0.04, 0.04, 0.03, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0])
DLS_DAMPING = 0.04
POSTURE_GAIN = 0.6  # [1/s] null-space pull of the arm toward its home posture
POSTURE_BAND = 0.3  # [rad] posture errors below this norm are left alone
LIMIT_MARGIN = 0.05  # [rad] joints stop this far from their limits
DOOR_MAX = 1.6  # [rad] the door hinge's upper limit
LIGHTING_RANGE = (0.1, 3.0)  # allowed factors on the scene's light intensities
LAMP_GLOW = 0.8  # emission of the lit lamp
# the tasks whose scene has a fixture, for the error message
_FIXTURE_TASKS = {
    "door": "door, household, room",
    "window": "window, household",
    "table": "table, room",
}


class MobileManipulator:
    """A planar mobile base with a UR5-like arm, parallel gripper and wrist F/T sensor."""

    def __init__(
        self,
        task: str = "door",
        seed: int = DEFAULT_SEED,
        physics_rate: float = 500.0,
        control_rate: float = 50.0,
        *,
        objects: Sequence[ObjectSpec] | None = None,
        whole_body: bool | None = None,
    ) -> None:
        """Check the rates, build the scene of ``seed`` and reset to the home pose.

        ``seed`` is the layout a later ``reset()`` without a seed keeps (see the module
        docstring); ``reset(seed)`` with another seed rebuilds the scene. ``objects`` are the
        room task's photo boxes (None: ``photos.DEFAULT_OBJECTS``); other tasks reject them.
        ``whole_body``: whether a tool twist may move the base too (None: yes, except in the
        room task, where the arm moves alone as on the programs paper's robot, and the base
        moves only on ``ManipAction.base`` commands, as MOVE_TO gives them).
        """
        if not math.isfinite(physics_rate) or physics_rate < MIN_PHYSICS_RATE:
            raise ParameterError(
                f"physics rate {physics_rate} Hz is too low to be stable; use "
                f"{MIN_PHYSICS_RATE:.0f} Hz or more (500 Hz is the default)"
            )
        if not math.isfinite(control_rate) or control_rate <= 0 or control_rate > physics_rate:
            raise ParameterError(
                f"control rate {control_rate} Hz must be positive and at most "
                f"the physics rate {physics_rate} Hz; lower it"
            )
        substeps = physics_rate / control_rate
        if abs(substeps - round(substeps)) > 1e-6:
            raise ParameterError(
                f"control rate {control_rate} Hz does not divide the physics "
                f"rate {physics_rate} Hz; pick one that does (e.g. "
                f"{physics_rate / max(1, round(substeps)):g} Hz)"
            )
        self._task = task
        self._seed = int(seed)
        self._physics_rate = float(physics_rate)
        self._substeps = round(substeps)
        self._dt = self._substeps / self._physics_rate
        self._objects = None if objects is None else tuple(objects)
        self._whole_body = task != "room" if whole_body is None else bool(whole_body)
        self._build(build_scene(task, self._seed, self._objects))
        self.reset()

    # -- properties -----------------------------------------------------------------------
    @property
    def objects(self) -> tuple[ObjectSpec, ...]:
        """The room task's photo boxes, in the order given (empty in the other tasks)."""
        return tuple(self._scene.objects)

    @property
    def scene(self) -> Scene:
        """The compiled scene (model, layout, ids)."""
        return self._scene

    @property
    def model(self) -> mujoco.MjModel:
        """The MuJoCo model."""
        return self._model

    @property
    def data(self) -> mujoco.MjData:
        """The MuJoCo state."""
        return self._data

    @property
    def dt(self) -> float:
        """The control period [s]."""
        return self._dt

    @property
    def rate(self) -> float:
        """Control steps per second [Hz] (``world.base.Robot``)."""
        return self._physics_rate / self._substeps

    @property
    def task(self) -> str:
        """The scene's task name."""
        return self._task

    @property
    def seed(self) -> int:
        """The seed of the current layout."""
        return self._seed

    # -- episode --------------------------------------------------------------------------
    def reset(self, seed: int | None = None) -> ManipObservation:
        """Back to the home pose in the layout of ``seed``; None keeps the previous layout.

        A seed other than the current one rebuilds the scene (a new MuJoCo model). The room
        task's switches reset too: door closed and latched, lamp unlit, the scene's own
        lighting, objects parked on the second table, head at ``room.HEAD_HOME``.
        """
        if seed is not None and int(seed) != self._seed:
            self._seed = int(seed)
            self._build(build_scene(self._task, self._seed, self._objects))
        m, d = self._model, self._data
        mujoco.mj_resetData(m, d)
        s = self._scene
        d.qpos[s.arm_qpos] = self._home
        d.qpos[s.base_qpos] = 0.0
        for j in ("finger_left", "finger_right"):
            d.qpos[m.jnt_qposadr[s.ids[j]]] = FINGER_TRAVEL
        d.act[self._act_adr] = d.qpos[self._servo_qpos]
        d.ctrl[:] = 0.0
        d.ctrl[[s.ids["finger_left_act"], s.ids["finger_right_act"]]] = FINGER_TRAVEL
        d.eq_active[:] = 0
        if "door_latch" in s.ids:
            d.eq_active[s.ids["door_latch"]] = 1
        if self._head_qpos is not None:
            d.qpos[self._head_qpos] = room.HEAD_HOME
            d.ctrl[self._head_act] = room.HEAD_HOME
        self._scale_lights(1.0)
        self._lit = False
        self._paint_lamp()
        self._gripper_cmd = 1.0
        self._close_t: float | None = None
        self._held: str | None = None
        self._hand = np.zeros(6)
        self._wiped = np.zeros(self._wipe_shape, dtype=bool) if self._wipe_shape else None
        mujoco.mj_forward(m, d)
        return self.observation()

    def step(self, action: ManipAction) -> ManipObservation:
        """Apply ``action`` for one control period: track its world-frame tool twist, move the
        fingers to its gripper command (1 open, 0 closed, None unchanged) and let its hand
        wrench push the tool (None: no hand) until the next step.

        A ``base`` velocity (base frame) drives the base alone instead of the twist, the arm
        holding still; a ``head`` command (room task) moves the pan-tilt head's targets.
        """
        if not isinstance(action, ManipAction):
            raise ParameterError(
                f"step() takes a ManipAction, got {type(action).__name__}; wrap "
                "a tool twist as ManipAction(twist, gripper=..., hand_force=...)"
            )
        if action.head is not None:
            self._point_head(action.head)
        twist = action.twist
        m, d, s = self._model, self._data, self._scene
        self._hand = np.zeros(6) if action.hand_force is None else action.hand_force.copy()
        if action.gripper is not None:
            g = min(1.0, max(0.0, float(action.gripper)))
            if g < 0.5 <= self._gripper_cmd:
                self._close_t = float(d.time)
            self._gripper_cmd = g
        fingers = [s.ids["finger_left_act"], s.ids["finger_right_act"]]
        d.ctrl[fingers] = self._gripper_cmd * FINGER_TRAVEL
        qdot = self.body_velocities(twist) if action.base is None else self._drive(action.base)
        d.ctrl[self._pos_act] = qdot
        d.ctrl[self._vel_act] = qdot
        self._apply_hand()
        mujoco.mj_step(m, d, nstep=self._substeps)
        mujoco.mj_forward(m, d)
        self._update_grasp()
        self._update_latch()
        self._update_wipe()
        return self.observation()

    # -- control --------------------------------------------------------------------------
    def tool_jacobian(self) -> np.ndarray:
        """(6, 9) tool-site Jacobian (linear rows first, world frame) over base x, y, yaw + arm."""
        jacp, jacr = self._jacp, self._jacr
        mujoco.mj_jacSite(self._model, self._data, jacp, jacr, self._scene.ids["tool_site"])
        dof = self._body_dof
        return np.vstack((jacp[:, dof], jacr[:, dof]))

    def body_velocities(self, twist: np.ndarray) -> np.ndarray:
        """Base (vx, vy, yaw rate) and arm joint velocities for a world tool twist, within limits.

        Weighted damped least squares (``control.dls_velocities``) with the arm 25-30 times more
        mobile than the base, plus a null-space pull of the arm toward its home posture (beyond a
        radial dead band of POSTURE_BAND) in which the base takes the slack (so the base follows
        when the arm stretches). Joints about to cross a limit are locked and the solve
        repeated; then all speeds scale down together until every base and joint speed limit
        holds.
        """
        jac = self.tool_jacobian()
        weights = BODY_WEIGHTS.copy()
        if not self._whole_body:
            weights[:3] = 0.0  # the base holds still; the arm does all the work
        q = self._data.qpos[self._scene.arm_qpos]
        posture = np.zeros(9)
        posture[3:] = POSTURE_GAIN * radial_dead_band(self._home - q, POSTURE_BAND)
        for _ in range(3):
            qdot = _weighted_dls(jac, twist, DLS_DAMPING**2, weights)
            mobility = np.where(weights > 0, 1.0 / np.maximum(weights, 1e-9), 0.0)
            qdot += posture - _weighted_dls(jac, jac @ posture, 1e-6, mobility)
            nxt = q + qdot[3:] * self._dt
            bad = ((nxt < self._arm_lo) & (qdot[3:] < 0)) | ((nxt > self._arm_hi) & (qdot[3:] > 0))
            if not bad.any():
                break
            weights[3:][bad] = 0.0
            posture[3:][bad] = 0.0
            qdot[3:][bad] = 0.0
        scale = max(
            1.0,
            math.hypot(qdot[0], qdot[1]) / BASE_SPEED,
            abs(qdot[2]) / BASE_TURN,
            float(np.max(np.abs(qdot[3:]))) / ARM_SPEED,
        )
        return qdot / scale

    def _drive(self, base: np.ndarray) -> np.ndarray:
        """The 9 body velocities of a base-frame base velocity, within BASE_SPEED / BASE_TURN
        (scaled together, so the path keeps its curvature); the arm joints hold still."""
        yaw = float(self._data.qpos[self._scene.base_qpos[2]])
        c, s = math.cos(yaw), math.sin(yaw)
        vx, vy, wz = (float(v) for v in base)
        qdot = np.zeros(9)
        qdot[:3] = (c * vx - s * vy, s * vx + c * vy, wz)
        scale = max(1.0, math.hypot(vx, vy) / BASE_SPEED, abs(wz) / BASE_TURN)
        return qdot / scale

    def _point_head(self, head: tuple[float, float]) -> None:
        """Set the pan-tilt servos' targets, clipped to the joint ranges."""
        if self._head_qpos is None:
            raise ParameterError(
                f"the {self._task!r} scene has a fixed head camera; send head commands "
                "only in the room task (or leave ManipAction.head None)"
            )
        lo, hi = self._head_range[:, 0], self._head_range[:, 1]
        self._data.ctrl[self._head_act] = np.clip(np.asarray(head, dtype=float), lo, hi)

    def _apply_hand(self) -> None:
        """Write the hand wrench as xfrc_applied on the tool body (at its COM: shift the torque)."""
        d, tool = self._data, self._scene.ids["tool_body"]
        f, t = self._hand[:3], self._hand[3:]
        r = d.site_xpos[self._scene.ids["tool_site"]] - d.xipos[tool]
        moment = np.empty(3)
        mujoco.mju_cross(moment, r, f)
        d.xfrc_applied[tool, :3] = f
        d.xfrc_applied[tool, 3:] = t + moment

    # -- bookkeeping ----------------------------------------------------------------------
    def _update_grasp(self) -> None:
        """Close near a grasp point: weld it to the tool; open: let go."""
        d, s = self._data, self._scene
        if self._gripper_cmd >= 0.5:
            if self._held is not None:
                d.eq_active[s.grasp_eq[self._held]] = 0
                log.debug("released %s at t=%.2f", self._held, d.time)
                self._held = None
            return
        if self._held is not None or self._close_t is None or d.time - self._close_t > GRASP_WINDOW:
            return
        tool = d.site_xpos[s.ids["tool_site"]]
        best, best_dist = None, GRASP_RADIUS
        for name in s.grasp_eq:
            dist = float(np.linalg.norm(self._grasp_point(name) - tool))
            if dist <= best_dist:
                best, best_dist = name, dist
        if best is None:
            return
        eq = s.grasp_eq[best]
        body1, body2 = s.ids["tool_body"], int(self._model.eq_obj2id[eq])
        # weld relpose: pose of body2 in the frame of body1, at the moment of grasping
        r1 = d.xmat[body1].reshape(3, 3)
        rel_pos = r1.T @ (d.xpos[body2] - d.xpos[body1])
        q1_inv = np.zeros(4)
        mujoco.mju_negQuat(q1_inv, d.xquat[body1])
        rel_quat = np.zeros(4)
        mujoco.mju_mulQuat(rel_quat, q1_inv, d.xquat[body2])
        data = self._model.eq_data[eq]
        data[0:3] = 0.0
        data[3:6] = rel_pos
        data[6:10] = rel_quat
        data[10] = 1.0
        d.eq_active[eq] = 1
        self._held = best
        log.debug("grasped %s at t=%.2f (%.1f mm)", best, d.time, best_dist * 1e3)

    def _grasp_point(self, name: str) -> np.ndarray:
        """World position where the tool site must be to grasp ``name``."""
        s, d = self._scene, self._data
        if name == "handle":
            return d.site_xpos[s.ids["handle_grasp"]]
        return d.xpos[s.ids[f"{name}_body"]]

    def _update_latch(self) -> None:
        """The lever frees the door past the latch angle; a closed door with the lever up locks."""
        s, d = self._scene, self._data
        if "door_latch" not in s.ids:
            return
        eq = s.ids["door_latch"]
        handle, door = self._joint_angle("handle_hinge"), self._joint_angle("door_hinge")
        if d.eq_active[eq] and handle >= LATCH_ANGLE:
            d.eq_active[eq] = 0
            log.debug("door unlatched at t=%.2f", d.time)
        elif not d.eq_active[eq] and handle < LATCH_ANGLE and door < LATCH_CLOSED:
            d.eq_active[eq] = 1

    def _update_wipe(self) -> None:
        """Mark the pane cells under the sponge while the sponge touches the pane."""
        if self._wiped is None:
            return
        d, s = self._data, self._scene
        n = d.ncon
        if n == 0:
            return
        geoms = d.contact.geom[:n]
        sponge, pane = s.ids["sponge"], s.ids["pane"]
        touching = ((geoms[:, 0] == sponge) & (geoms[:, 1] == pane)) | (
            (geoms[:, 0] == pane) & (geoms[:, 1] == sponge)
        )
        if not touching.any():
            return
        centre, _, _, tangents = self.window_region()
        rel = d.geom_xpos[sponge] - centre
        u, v = tangents @ rel
        hit = (
            (self._wipe_u[:, None] - u) ** 2 + (self._wipe_v[None, :] - v) ** 2
        ) <= SPONGE_HALF**2
        self._wiped |= hit

    def _joint_angle(self, name: str) -> float:
        """Angle of a scene joint by id name (0 when the scene lacks it)."""
        s = self._scene
        if name not in s.ids:
            return 0.0
        return float(self._data.qpos[self._model.jnt_qposadr[s.ids[name]]])

    # -- sensing --------------------------------------------------------------------------
    def observation(self) -> ManipObservation:
        """The current sensor snapshot."""
        m, d, s = self._model, self._data, self._scene
        site = s.ids["tool_site"]
        pos = d.site_xpos[site].copy()
        rot = d.site_xmat[site].reshape(3, 3).copy()
        quat = np.zeros(4)
        mujoco.mju_mat2Quat(quat, d.site_xmat[site])
        vel = np.zeros(6)
        mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_SITE, site, vel, 0)
        fingers = (
            d.qpos[m.jnt_qposadr[s.ids["finger_left"]]]
            + d.qpos[m.jnt_qposadr[s.ids["finger_right"]]]
        ) / (2 * FINGER_TRAVEL)
        wiped = float(self._wiped.mean()) if self._wiped is not None else 0.0
        task = {
            "door.angle": self._joint_angle("door_hinge"),
            "handle.angle": self._joint_angle("handle_hinge"),
            "door.latched": (
                float(d.eq_active[s.ids["door_latch"]]) if "door_latch" in s.ids else 0.0
            ),
            "window.wiped": wiped,
        }
        if "lamp" in s.ids:
            task["button.lit"] = float(self._lit)
        head = np.zeros(2) if self._head_qpos is None else d.qpos[self._head_qpos].copy()
        return ManipObservation(
            t=float(d.time),
            dt=self._dt,
            ee_pos=pos,
            ee_quat=quat,
            ee_rot=rot,
            ee_twist=np.concatenate((vel[3:], vel[:3])),
            wrench=self.tool_wrench(),
            joints=d.qpos[s.arm_qpos].copy(),
            base=d.qpos[s.base_qpos].copy(),
            gripper=float(np.clip(fingers, 0.0, 1.0)),
            grasped=self._held,
            task=task,
            fixtures=self.fixtures(),
            head=head,
        )

    def tool_wrench(self) -> np.ndarray:
        """External wrench on the tool subtree about the tool site, tool frame (fx..tz)."""
        d, s = self._data, self._scene
        ext = d.cfrc_ext[s.tool_bodies].sum(axis=0)  # (torque, force) about the c-point
        c = d.subtree_com[self._model.body_rootid[s.ids["tool_body"]]]
        site = s.ids["tool_site"]
        p = d.site_xpos[site]
        rot = d.site_xmat[site].reshape(3, 3)
        force = ext[3:]
        moment = np.empty(3)
        mujoco.mju_cross(moment, c - p, force)
        torque = ext[:3] + moment
        return np.concatenate((rot.T @ force, rot.T @ torque))

    def raw_ft(self) -> np.ndarray:
        """The MuJoCo wrist force/torque sensor as mounted (flange frame, gravity, inertia in)."""
        d, m, s = self._data, self._model, self._scene
        fa = m.sensor_adr[s.ids["ft_force"]]
        ta = m.sensor_adr[s.ids["ft_torque"]]
        return np.concatenate((d.sensordata[fa : fa + 3], d.sensordata[ta : ta + 3]))

    def render(self, camera: str = "head", width: int = 320, height: int = 240) -> np.ndarray:
        """An (height, width, 3) uint8 image from the ``head`` or ``wrist`` camera."""
        return self._camera.render(self._data, camera, width, height)

    # -- fixtures: what a person (a teacher) sees of the room ---------------------------------
    def fixtures(self) -> dict[str, Any]:
        """The scene's fixtures where they are now, JSON-ready (lists of floats).

        One entry per fixture the scene has (``observation`` module docstring): ``handle``
        (grasp_pos, grasp_rot, pivot, axis), ``door`` (hinge, axis), ``window`` (centre,
        normal, half, tangents), ``sponge`` (half) and ``objects`` (grasp point per name).
        Every observation carries it; right after ``reset`` it is the layout a recorder
        stores in the demonstration metadata (``"fixtures"``), which the switching conditions
        read the demonstrated handle pose from.
        """
        s, d = self._scene, self._data
        ids = s.ids
        out: dict[str, Any] = {}
        if "handle_grasp" in ids:
            site, joint = ids["handle_grasp"], ids["handle_hinge"]
            out["handle"] = {
                "grasp_pos": d.site_xpos[site].tolist(),
                "grasp_rot": d.site_xmat[site].reshape(3, 3).tolist(),
                "pivot": d.xanchor[joint].tolist(),
                "axis": d.xaxis[joint].tolist(),
            }
        if "door_hinge" in ids:
            joint = ids["door_hinge"]
            out["door"] = {"hinge": d.xanchor[joint].tolist(), "axis": d.xaxis[joint].tolist()}
        if "window_centre" in ids:
            rot = d.xmat[ids["window_body"]].reshape(3, 3)
            out["window"] = {
                "centre": d.site_xpos[ids["window_centre"]].tolist(),
                "normal": (-rot[:, 0]).tolist(),
                "half": list(s.wipe_half),
                "tangents": rot[:, 1:].T.tolist(),
            }
        if "sponge" in ids:
            out["sponge"] = {"half": SPONGE_HALF}
        objects = [name for name in s.grasp_eq if name != "handle"]
        if objects:
            out["objects"] = {name: d.xpos[ids[f"{name}_body"]].tolist() for name in objects}
        if "table2_body" in ids:
            x0, x1, y0, y1 = s.layout.room or (*room.ROOM_X, *room.ROOM_Y)
            out["places"] = {k: list(v) for k, v in room.places(s.layout).items()}
            out["button"] = {
                "pos": d.site_xpos[ids["lamp_site"]].tolist(),
                "normal": (-d.site_xmat[ids["lamp_site"]].reshape(3, 3)[:, 0]).tolist(),
            }
            out["bins"] = {b: d.xpos[ids[b]].tolist() for b in room.BINS}
            out["room"] = {"x": [x0, x1], "y": [y0, y1]}
        return out

    # -- the same geometry as arrays, for scripts and tests ------------------------------------
    def handle_grasp_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """World pose (position, rotation world <- tool) the tool must take to grasp the lever."""
        s, d = self._scene, self._data
        self._require("handle_grasp", "door")
        site = s.ids["handle_grasp"]
        return d.site_xpos[site].copy(), d.site_xmat[site].reshape(3, 3).copy()

    def handle_axis(self) -> tuple[np.ndarray, np.ndarray]:
        """The lever's pivot point and axis (world); turning the handle down is positive."""
        self._require("handle_hinge", "door")
        j = self._scene.ids["handle_hinge"]
        return self._data.xanchor[j].copy(), self._data.xaxis[j].copy()

    def door_hinge(self) -> tuple[np.ndarray, np.ndarray]:
        """A point on the door hinge axis and its direction (world); opening is positive."""
        self._require("door_hinge", "door")
        j = self._scene.ids["door_hinge"]
        return self._data.xanchor[j].copy(), self._data.xaxis[j].copy()

    def window_region(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Wipe region: centre, normal (toward the robot), half extents, tangent axes (2, 3)."""
        self._require("window_centre", "window")
        s, d = self._scene, self._data
        centre = d.site_xpos[s.ids["window_centre"]].copy()
        rot = d.xmat[s.ids["window_body"]].reshape(3, 3)
        return centre, -rot[:, 0].copy(), np.array(s.wipe_half), rot[:, 1:].T.copy()

    def wiped_grid(self) -> np.ndarray | None:
        """The boolean wipe grid (u along the first tangent, v along the second), or None."""
        return None if self._wiped is None else self._wiped.copy()

    def grasp_point(self, name: str) -> np.ndarray:
        """Where the tool site must be to grasp ``name`` ("handle" or a table object)."""
        if name not in self._scene.grasp_eq:
            raise UnknownNameError(
                f"nothing graspable is called {name!r}; choose one of "
                f"{', '.join(self._scene.grasp_eq) or '(none in this task)'}"
            )
        return self._grasp_point(name).copy()

    def _require(self, key: str, fixture: str) -> None:
        """ParameterError when the scene lacks the fixture a helper needs."""
        if key not in self._scene.ids:
            tasks = _FIXTURE_TASKS.get(fixture, "room")
            raise ParameterError(
                f"the {self._task!r} scene has no {fixture}; use a task with one ({tasks})"
            )

    # -- the room task: objects, switches, head, laser, ground truth for vision ----------------
    def work_spot(self) -> np.ndarray:
        """(x, y, z_top): the nominal object position on the work table (world x, y [m]) and the
        table top's height; in reach of a top-down grasp and centred in the head image at the
        home pan/tilt."""
        self._require("table_body", "table")
        body = self._scene.ids["table_body"]
        rot = self._data.xmat[body].reshape(3, 3)
        spot = self._data.xpos[body] + rot @ np.array([*room.WORK_SPOT, 0.0])
        return np.array([spot[0], spot[1], room.TABLE_TOP])

    def place_object(self, name: str, xy: Sequence[float], yaw: float = 0.0) -> None:
        """Put object ``name`` at rest on the work table (on a bin's floor if ``xy`` is in a
        bin) at world ``xy`` [m] with ``yaw`` [rad]; a grasp on it lets go."""
        self._object(name)
        x, y = _finite(xy, 2, "xy", "world x, y [m]")
        (yaw,) = _finite([yaw], 1, "yaw", "an angle [rad]")
        body = self._scene.ids["table_body"]
        rel = self._data.xmat[body].reshape(3, 3).T @ (np.array([x, y, 0]) - self._data.xpos[body])
        if abs(rel[0]) > 0.4 or abs(rel[1]) > 0.5:
            raise ParameterError(
                f"({x:.2f}, {y:.2f}) is off the work table; place objects within 0.4 m x 0.5 m "
                "of its centre (robot.work_spot() is on it)"
            )
        z = room.TABLE_TOP + self._half_height(name)
        if self._bin_at(np.array([x, y, z])) is not None:
            z += 0.01  # the bin's floor plate
        self._set_object(name, np.array([x, y, z]), yaw)

    def park_object(self, name: str) -> None:
        """Put object ``name`` back on its parking spot on the second table (a grasp lets go)."""
        self._object(name)
        self._require("table2_body", "second table")
        pos, yaw = room.parked_pose(self._scene.layout, name, 2 * self._half_height(name))
        self._set_object(name, pos, yaw)

    def object_pose(self, name: str) -> tuple[np.ndarray, float]:
        """Object ``name``'s centre (world [m]) and yaw [rad] (its x axis about world z)."""
        self._object(name)
        body = self._scene.ids[f"{name}_body"]
        rot = self._data.xmat[body].reshape(3, 3)
        return self._data.xpos[body].copy(), math.atan2(rot[1, 0], rot[0, 0])

    def in_bin(self, name: str) -> str | None:
        """The bin ("bin_left", "bin_right") object ``name``'s centre is inside, or None."""
        self._object(name)
        return self._bin_at(self._data.xpos[self._scene.ids[f"{name}_body"]])

    def set_door(self, angle: float) -> None:
        """Set the door: 0 closed and latched, > 0 open by ``angle`` [rad] (up to 1.6)."""
        self._require("door_hinge", "door")
        (angle,) = _finite([angle], 1, "door angle", "an angle [rad]")
        if not 0.0 <= angle <= DOOR_MAX:
            raise ParameterError(
                f"door angle {angle} is outside [0, {DOOR_MAX}] rad; 0 is closed, 1.2 wide open"
            )
        m, d, s = self._model, self._data, self._scene
        for joint, value in (("door_hinge", angle), ("handle_hinge", 0.0)):
            j = s.ids[joint]
            d.qpos[m.jnt_qposadr[j]] = value
            d.qvel[m.jnt_dofadr[j]] = 0.0
        d.eq_active[s.ids["door_latch"]] = int(angle < LATCH_CLOSED)
        if self._held == "handle":
            d.eq_active[s.grasp_eq["handle"]] = 0
            self._held = None
        mujoco.mj_forward(m, d)

    def set_button(self, lit: bool) -> None:
        """Switch the status lamp beside the door on (bright, glowing) or off (dark)."""
        self._require("lamp", "status button")
        self._lit = bool(lit)
        self._paint_lamp()
        mujoco.mj_forward(self._model, self._data)

    def set_lighting(self, scale: float) -> None:
        """Scale the scene's lights and the headlight (diffuse, ambient) by ``scale`` (e.g.
        0.7..1.3) against the scene's own, to vary the lighting between runs; reset() undoes."""
        (scale,) = _finite([scale], 1, "lighting scale", "a factor")
        lo, hi = LIGHTING_RANGE
        if not lo <= scale <= hi:
            raise ParameterError(
                f"lighting scale {scale} is outside [{lo}, {hi}]; use e.g. 0.7-1.3"
            )
        self._scale_lights(scale)
        mujoco.mj_forward(self._model, self._data)

    def look_at(self, point: Sequence[float]) -> tuple[float, float]:
        """The head (pan, tilt) [rad] that centres world ``point`` in the head image, for
        ``ManipAction(head=...)`` (not clipped to the joint ranges)."""
        self._require("head_pan", "pan-tilt head")
        target = np.asarray(_finite(point, 3, "point", "world x, y, z [m]"))
        base = self._scene.ids["base_body"]
        rot = self._data.xmat[base].reshape(3, 3)
        rel = rot.T @ (target - self._data.xpos[base]) - np.array(room.HEAD_PIVOT)
        return math.atan2(rel[1], rel[0]), math.atan2(-rel[2], math.hypot(rel[0], rel[1]))

    def set_base(self, x: float, y: float, yaw: float) -> None:
        """Put the base at rest at world (x, y [m], yaw [rad]), the arm as it is (e.g. at a place
        from ``fixtures()["places"]``); its servos hold it there."""
        pose = np.array(_finite([x, y, yaw], 3, "base pose", "x, y [m], yaw [rad]"))
        d, s = self._data, self._scene
        d.qpos[s.base_qpos] = pose
        d.qvel[s.base_dof] = 0.0
        d.act[self._act_adr[:3]] = pose
        mujoco.mj_forward(self._model, d)

    def laser(self, beams: int = 181, fov: float = math.pi, max_range: float = 8.0) -> np.ndarray:
        """(beams,) ranges [m] of a level laser at the front of the base (``laser.LASER_MOUNT``),
        right to left over ``fov`` (``laser_angles``); it never sees the robot, and beams that
        hit nothing within ``max_range`` read ``max_range``."""
        angles = laser_angles(beams, fov)
        base = self._scene.ids["base_body"]
        origin = self._data.xpos[base] + self._data.xmat[base].reshape(3, 3) @ LASER_MOUNT
        yaw = float(self._data.qpos[self._scene.base_qpos[2]])
        return laser_scan(
            self._model,
            self._data,
            origin,
            yaw,
            angles,
            max_range,
            self._laser_groups,
            self._robot_geoms,
        )

    def render_mask(
        self, name: str, camera: str = "head", width: int = 320, height: int = 240
    ) -> np.ndarray:
        """(height, width) bool: where object ``name`` is visible in ``camera``'s image (MuJoCo's
        segmentation rendering), the ground truth of a segmentation."""
        self._object(name)
        body = self._scene.ids[f"{name}_body"]
        geoms = np.flatnonzero(self._model.geom_bodyid == body)
        return np.isin(self._camera.segment(self._data, camera, width, height), geoms)

    def camera_pose(self, camera: str = "head") -> tuple[np.ndarray, np.ndarray]:
        """The camera's position (3,) and rotation (3, 3) world <- camera, in MuJoCo's
        convention: the camera looks along its -z, +y is up and +x right in the image."""
        cam = camera_id(self._model, camera)
        return self._data.cam_xpos[cam].copy(), self._data.cam_xmat[cam].reshape(3, 3).copy()

    def camera_fovy(self, camera: str = "head") -> float:
        """The camera's vertical field of view [deg]."""
        return float(self._model.cam_fovy[camera_id(self._model, camera)])

    def _object(self, name: str) -> None:
        """UnknownNameError unless the scene has a table object called ``name``."""
        names = [n for n in self._scene.grasp_eq if n != "handle"]
        if name not in names:
            raise UnknownNameError(
                f"no object is called {name!r}; choose one of {', '.join(names) or '(none here)'}"
            )

    def _half_height(self, name: str) -> float:
        """Half the height of object ``name`` standing upright [m] (its geom's bounding box)."""
        body = self._scene.ids[f"{name}_body"]
        geom = int(np.flatnonzero(self._model.geom_bodyid == body)[0])
        return float(self._model.geom_aabb[geom, 5])

    def _set_object(self, name: str, pos: np.ndarray, yaw: float) -> None:
        """Teleport an object to rest at ``pos`` with ``yaw``, letting go of it if held."""
        m, d, s = self._model, self._data, self._scene
        if self._held == name:
            d.eq_active[s.grasp_eq[name]] = 0
            self._held = None
        joint = int(m.body_jntadr[s.ids[f"{name}_body"]])
        adr, dof = m.jnt_qposadr[joint], m.jnt_dofadr[joint]
        d.qpos[adr : adr + 3] = pos
        d.qpos[adr + 3 : adr + 7] = (math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2))
        d.qvel[dof : dof + 6] = 0.0
        mujoco.mj_forward(m, d)

    def _bin_at(self, pos: np.ndarray) -> str | None:
        """The bin whose inside holds world point ``pos``, or None."""
        for name in room.BINS:
            if name not in self._scene.ids:
                return None
            body = self._scene.ids[name]
            rel = self._data.xmat[body].reshape(3, 3).T @ (pos - self._data.xpos[body])
            inside = max(abs(rel[0]), abs(rel[1])) <= room.BIN_HALF
            if inside and -0.01 <= rel[2] <= room.BIN_WALL + 0.1:
                return name
        return None

    def _paint_lamp(self) -> None:
        """Show the lamp lit or unlit (its material: colour and glow)."""
        if "lamp_material" not in self._scene.ids:
            return
        mat = self._scene.ids["lamp_material"]
        self._model.mat_rgba[mat] = room.LAMP_LIT if self._lit else room.LAMP_UNLIT
        self._model.mat_emission[mat] = LAMP_GLOW if self._lit else 0.0

    def _scale_lights(self, scale: float) -> None:
        """Set the lights and headlight to ``scale`` times the scene's own."""
        m = self._model
        m.light_diffuse[:] = self._light_base[0] * scale
        m.light_ambient[:] = self._light_base[1] * scale
        m.vis.headlight.diffuse[:] = self._light_base[2] * scale
        m.vis.headlight.ambient[:] = self._light_base[3] * scale

    # -- construction -------------------------------------------------------------------------
    def _build(self, scene: Scene) -> None:
        """Adopt a compiled scene: model, data, actuator maps, wipe grid, camera."""
        self._scene = scene
        m = self._model = scene.model
        m.opt.timestep = 1.0 / self._physics_rate
        self._data = mujoco.MjData(m)
        self._body_dof = scene.body_dof
        self._jacp = np.zeros((3, m.nv))
        self._jacr = np.zeros((3, m.nv))
        names = (
            "base_x",
            "base_y",
            "base_yaw",
            "shoulder_pan",
            "shoulder_lift",
            "elbow",
            "wrist_1",
            "wrist_2",
            "wrist_3",
        )
        aid = lambda n: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, n)  # noqa: E731
        self._pos_act = np.array([aid(f"{n}_pos") for n in names])
        self._vel_act = np.array([aid(f"{n}_vel") for n in names])
        self._act_adr = m.actuator_actadr[self._pos_act]
        home = room.ARM_HOME if scene.task == "room" else ARM_HOME
        self._home = np.asarray(home, dtype=float)
        self._servo_qpos = np.concatenate((scene.base_qpos, scene.arm_qpos))
        arm_j = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n) for n in names[3:]]
        self._arm_lo = m.jnt_range[arm_j, 0] + LIMIT_MARGIN
        self._arm_hi = m.jnt_range[arm_j, 1] - LIMIT_MARGIN
        if "pane" in scene.ids:
            hu, hv = scene.wipe_half
            nu, nv = round(2 * hu / WIPE_CELL), round(2 * hv / WIPE_CELL)
            self._wipe_u = -hu + WIPE_CELL * (np.arange(nu) + 0.5)
            self._wipe_v = -hv + WIPE_CELL * (np.arange(nv) + 0.5)
            self._wipe_shape: tuple[int, int] | None = (nu, nv)
        else:
            self._wipe_shape = None
        if "head_pan" in scene.ids:
            joints = [scene.ids["head_pan"], scene.ids["head_tilt"]]
            self._head_qpos: np.ndarray | None = m.jnt_qposadr[joints]
            self._head_act = np.array([scene.ids["head_pan_act"], scene.ids["head_tilt_act"]])
            self._head_range = m.jnt_range[joints].copy()
        else:
            self._head_qpos = None
        self._light_base = (
            m.light_diffuse.copy(),
            m.light_ambient.copy(),
            m.vis.headlight.diffuse.copy(),
            m.vis.headlight.ambient.copy(),
        )
        base = scene.ids["base_body"]
        self._robot_geoms = frozenset(
            int(g) for g in range(m.ngeom) if _descends(m, int(m.geom_bodyid[g]), base)
        )
        self._laser_groups: np.ndarray | None = None
        if "head_pan" in scene.ids:  # the room puts the robot's geoms in a group of their own
            self._laser_groups = np.zeros(6, dtype=np.uint8)
            self._laser_groups[room.WORLD_GROUP] = 1
        self._camera = SceneCamera(m)


def _finite(values: Any, n: int, what: str, meaning: str) -> list[float]:
    """``values`` as ``n`` finite floats, or ParameterError saying what they mean."""
    try:
        array = np.asarray(values, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        array = np.array([np.nan])
    if array.shape != (n,) or not np.isfinite(array).all():
        raise ParameterError(f"the {what} must be {n} finite number(s) ({meaning}), got {values!r}")
    return [float(v) for v in array]


def _descends(model: mujoco.MjModel, body: int, ancestor: int) -> bool:
    """Whether ``body`` is ``ancestor`` or inside its subtree."""
    while body > 0:
        if body == ancestor:
            return True
        body = int(model.body_parentid[body])
    return False


def _weighted_dls(
    jac: np.ndarray, v: np.ndarray, damping_sq: float, weights: np.ndarray
) -> np.ndarray:
    """``control.dls_velocities`` without input checks, for the control loop."""
    jw = jac * weights
    gram = jw @ jac.T
    gram.flat[::7] += damping_sq
    return jw.T @ np.linalg.solve(gram, v)
