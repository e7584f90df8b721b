"""The scripted person who teaches a paused behavior program in the room, one skill per request.

    >>> person = RoomPerson(robot, folder=Path("lessons"), seed=0)
    >>> path = person.point_camera_at(robot.work_spot())       # MOVE_CAMERA: arrow-key presses
    >>> path = person.drag([(pregrasp, down)])                  # MOVE_ARM: drags the gripper
    >>> path, shown = person.show_object("rice", xy, yaw)      # OBJECT_RECOGNITION: two pictures
    >>> run.train(run.request.node, path)

Each skill is what a person does when a program stops and asks (``TrainingRequest.kind``):

==============  ================================================================================
point-camera    presses the arrow keys from the head's home direction until it looks at a point
                (``keypresses.point_camera``, with a person's timing and overshoot)
drag-arm        drags the gripper by hand through poses (``hand_drag``: the robot yields to the
                hand through its wrist sensor)
show-object     lifts the object away, lets the robot capture the background, puts it back and
                lets it capture again; the robot segments it (``vision.model_file``)
show-view       holds still while the hand camera's picture is taken
show-image      sets the scene (``setup``) and lets the head camera take the picture
drive           drives the base with the keys to a place (forward and turn keys, no sideways)
==============  ================================================================================

The person moves the robot where a real one would (the dragged arm stays where it was dragged,
the driven base where it was driven), so the program goes on from there, as in the paper. Every
file goes into ``folder`` (numbered in teaching order); the pictures they took are kept in
``shown`` for a report.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from repertoire.demonstration.keypresses import KeyPress, point_camera, write_key_presses
from repertoire.demonstration.record_manip import ManipLog, steps_for
from repertoire.demonstration.recorder import Recorder
from repertoire.demonstration.teachers.hand_drag import Target, drag_demonstration
from repertoire.errors import RepertoireError
from repertoire.world.geometry import wrap_angle
from repertoire.world.manipulator.observation import ManipAction, ManipObservation
from repertoire.world.manipulator.room import HAND_IMAGE as HAND_SIZE
from repertoire.world.manipulator.room import HEAD_IMAGE as HEAD_SIZE

log = logging.getLogger(__name__)

DRIVE_SPEED = 0.25  # [m/s] the forward key
DRIVE_TURN = 0.5  # [rad/s] the turn keys


class TeachingError(RepertoireError):
    """The scripted person could not give the demonstration asked for."""


@dataclass
class Shown:
    """What the person showed for one request, for the report: pictures and numbers."""

    kind: str
    node: str
    images: dict[str, np.ndarray]
    values: dict[str, Any]


def down(yaw: float = 0.0) -> np.ndarray:
    """The tool quaternion (w, x, y, z) pointing straight down, fingers closing across ``yaw``.

    Tool z (the approach) is world -z; tool y (the fingers' axis) is world y turned by ``yaw``.
    """
    half = yaw / 2.0
    return np.array([0.0, -math.sin(half), math.cos(half), 0.0])


class RoomPerson:
    """A person standing by the robot in the room, answering its training requests."""

    def __init__(self, robot: Any, folder: Path, seed: int) -> None:
        self.robot = robot
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=True)
        self.seed = int(seed)
        self.count = 0
        self.shown: list[Shown] = []

    def _path(self, stem: str, suffix: str) -> Path:
        self.count += 1
        return self.folder / f"{self.count:02d}-{stem}{suffix}"

    def _settle(self, steps: int = 10) -> ManipObservation:
        obs = None
        for _ in range(steps):
            obs = self.robot.step(ManipAction(twist=np.zeros(6)))
        assert obs is not None
        return obs

    def teach_through(
        self, run: Any, demonstrate: Callable[[str, str], Path], what: str
    ) -> list[dict[str, str]]:
        """Start a program run and answer each of its training requests, as a person standing
        by does: ``demonstrate(node, kind)`` gives the demonstration file, the run is taught
        and resumed from where the person left the robot. Returns the requests answered, in
        order; TeachingError names the node when the run ends other than succeeded."""
        answered: list[dict[str, str]] = []
        status = run.start()
        while status == "paused":
            request = run.request
            path = demonstrate(request.node, request.kind)
            run.train(request.node, path)
            run.obs = self.robot.observation()
            answered.append({"node": request.node, "kind": request.kind, "file": path.name})
            status = run.resume()
        if status != "succeeded":
            raise TeachingError(
                f"teaching {what} ended {status} at {run.failed_node}: {run.failure}"
            )
        return answered

    # -- skills --------------------------------------------------------------------------------
    def drag(
        self,
        targets: Sequence[Target],
        *,
        gripper: Mapping[int, float] | None = None,
        node: str = "",
        max_seconds: float = 60.0,
    ) -> Path:
        """Drag the gripper through ``targets`` (world poses) from where it is now."""
        path = self._path("drag", ".parquet")
        drag_demonstration(
            self.robot,
            targets,
            seed=self.seed + self.count,
            out=path,
            gripper=gripper,
            max_seconds=max_seconds,
            reset=False,
        )
        self.shown.append(Shown("drag-arm", node, {}, {"targets": len(targets)}))
        return path

    def point_camera_at(self, point: Sequence[float], *, node: str = "") -> Path:
        """Press the arrow keys, from the head's ``home`` (pan, tilt), until it looks at ``point``.

        The head's tilt is positive looking down, the keys' positive up (``keypresses``).
        """
        from repertoire.world.manipulator.room import HEAD_HOME as home

        pan, tilt = self.robot.look_at(point)
        presses = point_camera(
            (0.0, 0.0), (pan - home[0], -(tilt - home[1])), seed=self.seed + self.count
        )
        if not presses:  # already looking there: a file holds at least one press
            presses = [KeyPress(0.5, "left"), KeyPress(0.8, "right")]
        path = self._path("camera-keys", ".csv")
        write_key_presses(path, presses)
        self.shown.append(Shown("point-camera", node, {}, {"presses": len(presses)}))
        return path

    def show_object(
        self, name: str, xy: Sequence[float], yaw: float, *, node: str = ""
    ) -> tuple[Path, Shown]:
        """The paper's two-step demonstration: background, then the object put back in place."""
        from repertoire.vision.model_file import model_from_segmentation, save_model

        self.robot.park_object(name)
        self._settle(3)
        background = self.robot.render("head", *HEAD_SIZE)
        self.robot.place_object(name, xy, yaw)
        self._settle(3)
        scene = self.robot.render("head", *HEAD_SIZE)
        model = model_from_segmentation(background, scene)
        truth = self.robot.render_mask(name, "head", *HEAD_SIZE)
        path = self._path(f"object-{name}", ".model")
        save_model(model, path)
        shown = Shown(
            "show-object",
            node,
            {"background": background, "scene": scene, "truth": truth},
            {"object": name, "model": model},
        )
        self.shown.append(shown)
        return path, shown

    def show_hand_view(self, *, node: str = "") -> Path:
        """Hold still while the hand camera takes the picture a VISUAL_SERVO aims for."""
        self._settle(5)
        image = self.robot.render("wrist", *HAND_SIZE)
        return self._picture(image, "hand-view", "show-view", node)

    def show_view(self, setup: Callable[[Any], None] | None = None, *, node: str = "") -> Path:
        """Set the scene up (open the door, light the lamp...), then let the head camera look."""
        if setup is not None:
            setup(self.robot)
        self._settle(5)
        image = self.robot.render("head", *HEAD_SIZE)
        return self._picture(image, "view", "show-image", node)

    def _picture(self, image: np.ndarray, stem: str, kind: str, node: str) -> Path:
        from repertoire.vision.image_files import write_png

        path = self._path(stem, ".png")
        write_png(path, image)
        self.shown.append(Shown(kind, node, {"image": image}, {}))
        return path

    def drive_to(
        self, place: Sequence[float], *, via: Sequence[Sequence[float]] = (), node: str = ""
    ) -> Path:
        """Drive the base with the keys through ``via`` points to ``place`` (x, y, heading)."""
        keys = _KeyDriver([*(np.asarray(p[:2], float) for p in via)], np.asarray(place, float))
        path = self._path("drive", ".parquet")
        run = Recorder(self.robot, ManipLog()).record(
            keys, steps=steps_for(self.robot, 120.0), seed=self.seed + self.count, reset=False
        )
        if not keys.done:
            raise TeachingError(
                f"the person could not drive to {tuple(round(float(v), 2) for v in place)} in "
                "120 s; choose a place the base can reach"
            )
        run.demonstration.write(path)
        self.shown.append(Shown("drive", node, {}, {"seconds": run.seconds}))
        return path


class _KeyDriver:
    """A person on the keys: turn toward the next point, drive forward, at the place turn to
    its heading. Keys are on or off (a fixed speed), as on a keyboard."""

    spec = "key-drive"

    def __init__(self, via: list[np.ndarray], place: np.ndarray) -> None:
        self.points = [*via, place[:2]]
        self.heading = float(place[2])
        self.done = False

    def reset(self, seed: int | None = None) -> None:
        self.index = 0
        self.done = False

    def __call__(self, obs: ManipObservation) -> ManipAction:
        x, y, yaw = (float(v) for v in obs.base)
        last = self.index == len(self.points) - 1
        target = self.points[self.index]
        gap = math.hypot(target[0] - x, target[1] - y)
        if gap < (0.04 if last else 0.25):
            if not last:
                self.index += 1
                return self(obs)
            turn = wrap_angle(self.heading - yaw)
            if abs(turn) < 0.02:
                self.done = True
                return ManipAction(twist=np.zeros(6), base=np.zeros(3), label="drive")
            return _keys(0.0, math.copysign(DRIVE_TURN if abs(turn) > 0.2 else 0.15, turn))
        bearing = wrap_angle(math.atan2(target[1] - y, target[0] - x) - yaw)
        if abs(bearing) > 0.25:
            return _keys(0.0, math.copysign(DRIVE_TURN, bearing))
        speed = DRIVE_SPEED if gap > 0.3 else 0.08  # a person slows down to stop on the spot
        return _keys(speed, 1.2 * bearing)


def _keys(v: float, omega: float) -> ManipAction:
    return ManipAction(twist=np.zeros(6), base=np.array([v, 0.0, omega]), label="drive")
