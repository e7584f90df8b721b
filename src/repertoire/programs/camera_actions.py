"""Primitives of the manipulator's cameras: point the pan-tilt head, take a picture.

MOVE_CAMERA is the paper's camera primitive: untrained, it stops and the person turns the
camera to the wanted direction with the arrow keys ("the user is asked to rotate the camera to
the desired direction using the keyboard"). The demonstration is that sequence of key presses
(``demonstration.keypresses``: a ``t,key`` CSV); the head starts from its home direction (where
a reset leaves it) and each press turns it one step (left: pan left, up: look up); the
direction they add up to is what MOVE_CAMERA learns and goes back to.

CAPTURE_IMAGE and CAPTURE_HAND_IMAGE need no training: they take a picture with the head
camera or the hand (wrist) camera and put it on their ``image`` output.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import ClassVar

import numpy as np

from repertoire.errors import RepertoireError
from repertoire.programs.actions import (
    MANIPULATOR,
    ActionPrimitive,
    Demonstrate,
    Status,
    Step,
    Tick,
    TrainingError,
)
from repertoire.programs.ports import Port

KEY_STEP_DEG = 2.0  # one arrow key press turns the head this far


def _head_home() -> tuple[float, float]:
    """The pan-tilt head's direction after a reset, where the key presses start from."""
    from repertoire.world.manipulator.room import HEAD_HOME

    return HEAD_HOME


def _hold() -> object:
    from repertoire.world.manipulator.observation import ManipAction

    return ManipAction(twist=np.zeros(6))


class MoveCamera(ActionPrimitive):
    """Turn the pan-tilt head camera to the direction the person showed with the arrow keys."""

    name: ClassVar[str] = "MOVE_CAMERA"
    robot: ClassVar[str | None] = MANIPULATOR
    outputs: ClassVar[tuple[Port, ...]] = (
        Port("pan", "Number", "the head's pan angle it turned to [rad]"),
        Port("tilt", "Number", "the head's tilt angle it turned to [rad]"),
    )
    demonstration: ClassVar[Demonstrate | None] = Demonstrate(
        "point-camera",
        "turn the camera with the arrow keys until it looks where it should, then stop",
        MANIPULATOR,
    )
    timeout: ClassVar[float] = 6.0
    tolerance: ClassVar[float] = 0.01  # [rad] on pan and tilt
    settle: ClassVar[float] = 0.2  # [s] the head must stay on target this long

    def train(self, demonstration: Path) -> dict[str, str]:
        from repertoire.demonstration.keypresses import camera_angles, read_key_presses

        try:
            presses = read_key_presses(demonstration)
        except RepertoireError as exc:
            raise TrainingError(str(exc)) from None
        wide = (-math.pi, math.pi)  # the head's own limits clip where it can go
        pan, up = camera_angles(presses, step_deg=KEY_STEP_DEG, pan_range=wide, tilt_range=wide)
        home_pan, home_tilt = _head_home()
        return {
            "pan": f"{home_pan + pan:.5f}",
            "tilt": f"{home_tilt - up:.5f}",  # the head's tilt is positive looking down
            "presses": str(len(presses)),
        }

    def reset(self) -> None:
        assert self.training is not None
        values = self.training.values
        self._target = (float(values["pan"]), float(values["tilt"]))
        self._still = 0.0

    def run(self, tick: Tick) -> Step:
        from repertoire.world.manipulator.observation import ManipAction

        head = np.asarray(getattr(tick.obs, "head", np.zeros(2)), dtype=float)
        error = float(np.max(np.abs(head - np.asarray(self._target))))
        action = ManipAction(twist=np.zeros(6), head=self._target)
        self._still = self._still + tick.dt if error <= self.tolerance else 0.0
        if self._still >= self.settle:
            pan, tilt = (float(v) for v in head)
            return Step(Status.SUCCESS, action, {"pan": pan, "tilt": tilt})
        return Step(Status.RUNNING, action)


def _image_size(camera: str) -> tuple[int, int]:
    from repertoire.world.manipulator.room import HAND_IMAGE, HEAD_IMAGE

    return HEAD_IMAGE if camera == "head" else HAND_IMAGE


class _Capture(ActionPrimitive):
    """Take one picture with a named camera once the robot has stood still for a moment."""

    robot: ClassVar[str | None] = MANIPULATOR
    camera: ClassVar[str]
    settle: ClassVar[float] = 0.1  # [s] standing still before the shutter
    timeout: ClassVar[float] = 2.0

    def run(self, tick: Tick) -> Step:
        if tick.elapsed + 1e-9 < self.settle:
            return Step(Status.RUNNING, _hold())
        width, height = _image_size(self.camera)
        image = tick.robot.render(self.camera, width, height)
        return Step(Status.SUCCESS, _hold(), {"image": image})


class CaptureImage(_Capture):
    """Take a picture with the head camera."""

    name: ClassVar[str] = "CAPTURE_IMAGE"
    camera: ClassVar[str] = "head"
    outputs: ClassVar[tuple[Port, ...]] = (Port("image", "Image", "the head camera's picture"),)


class CaptureHandImage(_Capture):
    """Take a picture with the hand camera (on the wrist, looking along the gripper)."""

    name: ClassVar[str] = "CAPTURE_HAND_IMAGE"
    camera: ClassVar[str] = "wrist"
    outputs: ClassVar[tuple[Port, ...]] = (Port("image", "HandImage", "the hand camera's picture"),)


#: the primitives this module adds to the registry
BUILTINS: tuple[type[ActionPrimitive], ...] = (MoveCamera, CaptureImage, CaptureHandImage)
