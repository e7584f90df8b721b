"""Primitives of the mobile manipulator's arm and gripper.

MOVE_ARM is the paper's arm primitive: "robot arm movement along a prerecorded trajectory ...
trained by the user by physically dragging the gripper". Untrained, it stops and asks the person
to drag the arm (in our simulator: any manipulator recording, e.g. ``repertoire record manip``,
whose tool path is the drag). It keeps waypoints every ``spacing`` metres of the tool path,
with the orientation there, and replays them with a proportional Cartesian controller (the
robot's own admittance and inverse kinematics turn the twist into joint speeds). It stops with
FAILURE if it feels a collision: a wrench above ``max_force`` that the demonstration did not.

OPEN_GRIPPER and CLOSE_GRIPPER need no training (the paper: "no training necessary");
CLOSE_GRIPPER reports whether it is holding something.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from repertoire.demonstration.dataset import Demonstration
from repertoire.errors import DemonstrationError
from repertoire.programs.actions import (
    MANIPULATOR,
    ActionPrimitive,
    Demonstrate,
    Status,
    Step,
    Tick,
    TrainingError,
)
from repertoire.programs.ports import Port, Pose

GAIN = 2.0  # [1/s] Cartesian position gain
ANGULAR_GAIN = 2.0  # [1/s]
MAX_SPEED = 0.2  # [m/s]
MAX_ANGULAR = 0.8  # [rad/s]
_POSITION = ("ee.x", "ee.y", "ee.z")
_QUATERNION = ("ee.qw", "ee.qx", "ee.qy", "ee.qz")


def read_drag(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """Tool positions (n, 3) and quaternions (n, 4) of a manipulator demonstration."""
    try:
        demo = Demonstration.read(path)
    except DemonstrationError as exc:
        raise TrainingError(str(exc)) from None
    if not all(demo.has(c) for c in (*_POSITION, *_QUATERNION)):
        raise TrainingError(
            f"{path} is not a recording of the manipulator (no ee.* columns); record one with "
            "`repertoire record manip`"
        )
    positions = np.column_stack([demo.column(c) for c in _POSITION]).astype(float)
    quaternions = np.column_stack([demo.column(c) for c in _QUATERNION]).astype(float)
    if len(positions) < 2 or not (np.isfinite(positions).all() and np.isfinite(quaternions).all()):
        raise TrainingError(f"{path} holds no usable arm motion (fewer than 2 finite poses)")
    return positions, quaternions


def waypoints(positions: np.ndarray, spacing: float, limit: int) -> np.ndarray:
    """Indices of waypoints every ``spacing`` metres along the path (at most ``limit``)."""
    keep = [0]
    for i in range(1, len(positions)):
        if np.linalg.norm(positions[i] - positions[keep[-1]]) >= spacing:
            keep.append(i)
    if keep[-1] != len(positions) - 1:
        keep.append(len(positions) - 1)
    if len(keep) > limit:
        keep = [keep[round(j)] for j in np.linspace(0, len(keep) - 1, limit)]
    return np.asarray(keep)


def _rotation_error(target: np.ndarray, current: np.ndarray) -> np.ndarray:
    """The rotation vector (world frame) that turns ``current`` onto ``target`` (w-first quats)."""
    from scipy.spatial.transform import Rotation

    def rot(q: np.ndarray) -> Rotation:
        return Rotation.from_quat([q[1], q[2], q[3], q[0]])

    return (rot(target) * rot(current).inv()).as_rotvec()


def _truthy(value: object) -> bool:
    """A Bool port's value, also when it arrives as its text literal."""
    if isinstance(value, str):
        return value.strip().lower() in ("true", "yes", "1")
    return bool(value)


def _clip(vector: np.ndarray, limit: float) -> np.ndarray:
    norm = float(np.linalg.norm(vector))
    return vector if norm <= limit else vector * (limit / norm)


class MoveArm(ActionPrimitive):
    """Move the arm along the path the person dragged it through."""

    name: ClassVar[str] = "MOVE_ARM"
    robot: ClassVar[str | None] = MANIPULATOR
    inputs: ClassVar[tuple[Port, ...]] = (
        Port(
            "relative",
            "Bool",
            "replay the drag from where the tool is now, turned with it (after a VISUAL_SERVO)",
            required=False,
            default="false",
        ),
    )
    outputs: ClassVar[tuple[Port, ...]] = (Port("pose", "Pose", "where the tool ended"),)
    demonstration: ClassVar[Demonstrate | None] = Demonstrate(
        "drag-arm", "drag the gripper along the motion to the pose it should reach", MANIPULATOR
    )
    timeout: ClassVar[float] = 60.0
    spacing: ClassVar[float] = 0.03  # [m] between waypoints
    limit: ClassVar[int] = 60  # waypoints at most
    reach: ClassVar[float] = 0.02  # [m] a waypoint nearer than this is passed
    tolerance: ClassVar[float] = 0.005  # [m] at the last waypoint counts as there
    max_force: ClassVar[float] = 60.0  # [N] felt beyond this: a collision, stop

    def train(self, demonstration: Path) -> dict[str, str]:
        positions, quaternions = read_drag(demonstration)
        keep = waypoints(positions, self.spacing, self.limit)
        rows = np.column_stack([positions[keep], quaternions[keep]])
        return {"waypoints": ";".join(",".join(f"{v:.5f}" for v in row) for row in rows)}

    def reset(self) -> None:
        assert self.training is not None
        rows = [
            [float(v) for v in row.split(",")]
            for row in self.training.values["waypoints"].split(";")
            if row
        ]
        self._path = np.asarray(rows)
        self._next = 0
        self._anchored = False

    def _anchor(self, obs: Any) -> None:
        """Move the taught path so it starts at the tool's pose now, turned as the tool is.

        Right after teaching, the tool is still where the person's drag ended: then the path
        stays where it was shown (there is nothing left to replay).
        """
        from scipy.spatial.transform import Rotation

        if np.linalg.norm(np.asarray(obs.ee_pos, dtype=float) - self._path[-1, :3]) < self.reach:
            return

        xyzw = [1, 2, 3, 0]  # our quaternions are w-first, SciPy's w-last
        start = Rotation.from_quat(self._path[0, 3:][xyzw])
        turn = Rotation.from_quat(np.asarray(obs.ee_quat, dtype=float)[xyzw]) * start.inv()
        offsets = self._path[:, :3] - self._path[0, :3]
        quats = (turn * Rotation.from_quat(self._path[:, 3:][:, xyzw])).as_quat()
        here = np.asarray(obs.ee_pos, dtype=float)
        self._path = np.column_stack([here + turn.apply(offsets), quats[:, [3, 0, 1, 2]]])

    def run(self, tick: Tick) -> Step:
        from repertoire.world.manipulator.observation import ManipAction

        obs = tick.obs
        if not self._anchored:
            self._anchored = True
            if _truthy(tick.inputs.get("relative", False)):
                self._anchor(obs)
        if float(np.linalg.norm(obs.wrench[:3])) > self.max_force:
            return Step(Status.FAILURE, message="MOVE_ARM felt a collision and stopped")
        here = np.asarray(obs.ee_pos, dtype=float)
        last = len(self._path) - 1
        while self._next < last and np.linalg.norm(self._path[self._next, :3] - here) < self.reach:
            self._next += 1
        target = self._path[self._next]
        error = target[:3] - here
        turn = _rotation_error(target[3:], np.asarray(obs.ee_quat, dtype=float))
        if self._next == last and np.linalg.norm(error) < self.tolerance:
            pose = Pose(
                (float(here[0]), float(here[1]), float(here[2])),
                tuple(float(q) for q in obs.ee_quat),  # type: ignore[arg-type]
            )
            return Step(Status.SUCCESS, ManipAction(twist=np.zeros(6)), {"pose": pose})
        twist = np.concatenate(
            [_clip(GAIN * error, MAX_SPEED), _clip(ANGULAR_GAIN * turn, MAX_ANGULAR)]
        )
        return Step(Status.RUNNING, ManipAction(twist=twist))


class _Gripper(ActionPrimitive):
    """Drive the fingers to an opening and wait until they stop moving."""

    robot: ClassVar[str | None] = MANIPULATOR
    opening: ClassVar[float]
    settle: ClassVar[float] = 0.3  # [s] the fingers must be still this long
    timeout: ClassVar[float] = 4.0

    def reset(self) -> None:
        self._last: float | None = None
        self._still = 0.0

    def settled(self, tick: Tick) -> bool:
        gripper = float(tick.obs.gripper)
        if self._last is not None and abs(gripper - self._last) < 1e-3:
            self._still += tick.dt
        else:
            self._still = 0.0
        self._last = gripper
        return self._still >= self.settle or abs(gripper - self.opening) < 0.02

    def action(self) -> object:
        from repertoire.world.manipulator.observation import ManipAction

        return ManipAction(twist=np.zeros(6), gripper=self.opening)


class OpenGripper(_Gripper):
    """Open the gripper fully."""

    name: ClassVar[str] = "OPEN_GRIPPER"
    opening: ClassVar[float] = 1.0

    def run(self, tick: Tick) -> Step:
        if self.settled(tick):
            return Step(Status.SUCCESS, self.action())
        return Step(Status.RUNNING, self.action())


class CloseGripper(_Gripper):
    """Close the gripper; says whether it is holding something."""

    name: ClassVar[str] = "CLOSE_GRIPPER"
    opening: ClassVar[float] = 0.0
    outputs: ClassVar[tuple[Port, ...]] = (
        Port("holding", "Bool", "whether something is held"),
        Port("held", "Text", "what is held ('' when nothing)"),
    )

    def run(self, tick: Tick) -> Step:
        if self.settled(tick):
            held = tick.obs.grasped or ""
            return Step(Status.SUCCESS, self.action(), {"holding": bool(held), "held": held})
        return Step(Status.RUNNING, self.action())


class ReleaseObject(_Gripper):
    """Open the gripper over the drop place and wait until the object has left it."""

    name: ClassVar[str] = "RELEASE_OBJECT"
    opening: ClassVar[float] = 1.0
    outputs: ClassVar[tuple[Port, ...]] = (
        Port("released", "Text", "what was let go ('' when nothing was held)"),
    )

    def reset(self) -> None:
        super().reset()
        self._held: str | None = None

    def run(self, tick: Tick) -> Step:
        if self._held is None:
            self._held = tick.obs.grasped or ""
        if self.settled(tick) and not tick.obs.grasped:
            return Step(Status.SUCCESS, self.action(), {"released": self._held})
        return Step(Status.RUNNING, self.action())


#: the primitives this module adds to the registry
BUILTINS: tuple[type[ActionPrimitive], ...] = (MoveArm, OpenGripper, CloseGripper, ReleaseObject)
