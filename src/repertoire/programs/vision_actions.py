"""The vision primitives of the programs paper: learn, recognise, compare, locate, servo.

Each is a thin wrapper around ``repertoire.vision`` (the algorithms and their documentation
live there); this module says what a program sees of them: ports, training, and when they
finish.

=================== ======================== =============================================
primitive           trained by               does
=================== ======================== =============================================
LEARN_OBJECT        (nothing)                segments the object between a background and
                                             a scene image; outputs its model
OBJECT_RECOGNITION  show-object (a .model)   SIFT + ratio test + RANSAC: is it that object?
OBJECT_SIMILARITY   show-object (a .model)   co-occurrence histograms: how alike is it?
IMAGE_SIMILARITY    show-image (a .png)      co-occurrence histograms of whole images
LOCATE_OBJECT       show-object (a .model)   where the object lies on the table (head
                                             camera ray meets the table-top plane)
VISUAL_SERVO        show-view (a .png)       moves the hand until the hand camera sees
                                             the object where it saw it when taught
=================== ======================== =============================================

"show-object" is the paper's two-step demonstration: the robot captures the background, the
person places the object, the robot captures again and segments it (``repertoire vision
learn-object`` makes the same file from any two photographs). A wired ``model`` input (from
LEARN_OBJECT) replaces the training, as a wired place does for MOVE_TO.
"""

from __future__ import annotations

import logging
from dataclasses import replace
from pathlib import Path
from typing import Any, ClassVar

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
from repertoire.programs.ports import Port, Pose

log = logging.getLogger(__name__)

SHOW_OBJECT = Demonstrate(
    "show-object",
    "clear the view and capture the background, then place the object and capture again",
    MANIPULATOR,
)
OBJECT_HEIGHT = "0.06"  # [m] default height of an object's top face above the table


def _read_model(path: Path) -> Any:
    from repertoire.vision.model_file import load_model

    try:
        return load_model(path)
    except RepertoireError as exc:
        raise TrainingError(str(exc)) from None


def _read_png(path: Path) -> np.ndarray:
    from repertoire.vision.image_files import read_image

    try:
        return read_image(path)
    except RepertoireError as exc:
        raise TrainingError(str(exc)) from None


def _hold() -> Any:
    from repertoire.world.manipulator.observation import ManipAction

    return ManipAction(twist=np.zeros(6))


class _ModelUser(ActionPrimitive):
    """A primitive that needs one object's model: wired in, or its training's .model file."""

    robot: ClassVar[str | None] = MANIPULATOR
    demonstration: ClassVar[Demonstrate | None] = SHOW_OBJECT

    def needs_training(self, inputs: Any) -> bool:
        return inputs.get("model") is None and self.training is None

    def train(self, demonstration: Path) -> dict[str, str]:
        model = _read_model(demonstration)
        values = {"keypoints": str(len(model))}
        if getattr(model, "threshold", None) is not None:
            values["threshold"] = str(model.threshold)
        return values

    def reset(self) -> None:
        self._model: Any = None

    def model(self, tick: Tick) -> Any:
        """The wired model, else the one this instance was taught (read once per run)."""
        if tick.inputs.get("model") is not None:
            return tick.inputs["model"]
        if self._model is None:
            assert self.training is not None
            self._model = _read_model(tick.training_file(self.training))
        return self._model


class LearnObject(ActionPrimitive):
    """Segment the object that appeared between two images and learn its model."""

    name: ClassVar[str] = "LEARN_OBJECT"
    inputs: ClassVar[tuple[Port, ...]] = (
        Port("background", "Image", "the view without the object"),
        Port("image", "Image", "the same view with the object placed"),
    )
    outputs: ClassVar[tuple[Port, ...]] = (
        Port("model", "ObjectModel", "the object's SIFT features, colours and mask"),
        Port("threshold", "Number", "the difference threshold the automatic search chose"),
        Port("pixels", "Number", "the object's pixels"),
    )

    def run(self, tick: Tick) -> Step:
        from repertoire.vision.model_file import model_from_segmentation

        model = model_from_segmentation(tick.inputs["background"], tick.inputs["image"])
        threshold = float(model.threshold) if model.threshold is not None else 0.0
        outputs = {"model": model, "threshold": threshold, "pixels": model.pixels}
        return Step(Status.SUCCESS, outputs=outputs)


class ObjectRecognition(_ModelUser):
    """Whether the image shows exactly the trained object (SIFT features, RANSAC homography)."""

    name: ClassVar[str] = "OBJECT_RECOGNITION"
    inputs: ClassVar[tuple[Port, ...]] = (
        Port("image", "Image", "where to look for the object"),
        Port("model", "ObjectModel", "the object; unwired: the trained one", required=False),
    )
    outputs: ClassVar[tuple[Port, ...]] = (
        Port("found", "Bool", "whether the object is in the image"),
        Port("inliers", "Number", "feature matches consistent with one homography"),
    )

    def run(self, tick: Tick) -> Step:
        from repertoire.vision.features import match

        found = match(self.model(tick), tick.inputs["image"])
        log.info("%s: %d inliers, found=%s", self.name, found.inliers, found.found)
        return Step(Status.SUCCESS, outputs={"found": found.found, "inliers": found.inliers})


class ObjectSimilarity(_ModelUser):
    """How alike the object in the image is to the trained one (colour co-occurrences)."""

    name: ClassVar[str] = "OBJECT_SIMILARITY"
    inputs: ClassVar[tuple[Port, ...]] = (
        Port("image", "Image", "the image to compare, e.g. from the hand camera"),
        Port("model", "ObjectModel", "the object; unwired: the trained one", required=False),
        Port("threshold", "Number", "similar from this score on", required=False, default="0.5"),
    )
    outputs: ClassVar[tuple[Port, ...]] = (
        Port("similarity", "Number", "histogram intersection in [0, 1]"),
        Port("similar", "Bool", "similarity >= threshold"),
    )

    def run(self, tick: Tick) -> Step:
        from repertoire.vision.features import match, similarity_to

        model, image = self.model(tick), tick.inputs["image"]
        found = match(model, image)  # compare the object where it is, when it can be found
        score = similarity_to(model, image, found.homography if found.found else None)
        threshold = float(tick.inputs.get("threshold", 0.5))
        return Step(Status.SUCCESS, outputs={"similarity": score, "similar": score >= threshold})


class ImageSimilarity(ActionPrimitive):
    """How alike an image is to the view the person showed when teaching (whole images)."""

    name: ClassVar[str] = "IMAGE_SIMILARITY"
    robot: ClassVar[str | None] = MANIPULATOR
    inputs: ClassVar[tuple[Port, ...]] = (Port("image", "Image", "the image to compare"),)
    outputs: ClassVar[tuple[Port, ...]] = (
        Port("similarity", "Number", "histogram intersection in [0, 1]"),
    )
    demonstration: ClassVar[Demonstrate | None] = Demonstrate(
        "show-image", "set the scene as it should be remembered and capture the view", MANIPULATOR
    )

    def train(self, demonstration: Path) -> dict[str, str]:
        image = _read_png(demonstration)
        return {"size": f"{image.shape[1]}x{image.shape[0]}"}

    def reset(self) -> None:
        self._reference: np.ndarray | None = None

    def run(self, tick: Tick) -> Step:
        from repertoire.vision.histograms import cooccurrence_histogram, intersection

        image = tick.inputs["image"]
        if self._reference is None:
            assert self.training is not None
            shown = _read_png(tick.training_file(self.training))
            self._size = shown.shape[:2]
            self._reference = cooccurrence_histogram(shown)
        if image.shape[:2] != self._size:  # pixel pairs within a radius: same camera, same size
            (h, w), (th, tw) = image.shape[:2], self._size
            return Step(
                Status.FAILURE,
                message=f"IMAGE_SIMILARITY got a {w}x{h} picture but was shown a {tw}x{th} one; "
                "teach it with a picture from the camera it compares",
            )
        score = intersection(self._reference, cooccurrence_histogram(image))
        return Step(Status.SUCCESS, outputs={"similarity": score})


def _head_camera(robot: Any, image: np.ndarray) -> Any:
    from repertoire.vision.camera import PinholeCamera

    position, rotation = robot.camera_pose("head")
    height, width = image.shape[:2]
    return PinholeCamera(width, height, robot.camera_fovy("head"), position, rotation)


class LocateObject(_ModelUser):
    """Where the trained object lies on the table, from the head camera's picture."""

    name: ClassVar[str] = "LOCATE_OBJECT"
    inputs: ClassVar[tuple[Port, ...]] = (
        Port("image", "Image", "the head camera's picture (taken where the head still points)"),
        Port("model", "ObjectModel", "the object; unwired: the trained one", required=False),
        Port("height", "Number", "its top face above the table [m]", False, OBJECT_HEIGHT),
    )
    outputs: ClassVar[tuple[Port, ...]] = (
        Port("position", "Pose", "the centre of its top face, world frame"),
        Port("yaw", "Number", "its turn on the table against the trained view [rad]"),
    )

    def run(self, tick: Tick) -> Step:
        from repertoire.vision.camera import locate
        from repertoire.vision.segmentation import refine_mask
        from repertoire.vision.servo import find_object

        image, model = tick.inputs["image"], self.model(tick)
        view = find_object(model, image)
        if view is None:
            return Step(Status.FAILURE, _hold(), message="LOCATE_OBJECT: the object is not in view")
        table = float(tick.robot.work_spot()[2])
        height = float(tick.inputs.get("height", OBJECT_HEIGHT))
        rough = _carried_mask(model, view.homography, image)
        mask = refine_mask(image, rough)
        # the mask holds the top and the front face: its centroid is the box's centre at about
        # half its height (within a few millimetres, measured in the room)
        x, y = locate(mask, _head_camera(tick.robot, image), table + height / 2)
        pose = Pose((x, y, table + height))
        return Step(Status.SUCCESS, _hold(), {"position": pose, "yaw": float(view.angle_rad)})


def _carried_mask(model: Any, homography: np.ndarray, image: np.ndarray) -> np.ndarray:
    """The model's object mask carried into ``image`` by the match's homography."""
    import cv2

    if model.crop_mask is None or model.bbox is None or model.image_size is None:
        raise TrainingError(
            "LOCATE_OBJECT needs an object model with its mask; learn one from a background "
            "and a scene (show-object, or `repertoire vision learn-object`)"
        )
    width, height = model.image_size
    full = np.zeros((height, width), np.uint8)
    x0, y0, x1, y1 = model.bbox
    full[y0:y1, x0:x1] = model.crop_mask
    shape = (image.shape[1], image.shape[0])
    return cv2.warpPerspective(full, homography, shape, flags=cv2.INTER_NEAREST) > 0


class VisualServo(ActionPrimitive):
    """Move the hand over the object until the hand camera sees it as it did when taught.

    Taught by one hand-camera picture taken where the grasp should start (the person has
    dragged the gripper there with the object in its taught pose). Running, it matches each
    new hand picture to that one (SIFT, RANSAC homography), turns the offset and turn of the
    object into a tool motion in the table plane (pinhole model, the depth from the camera
    height above the object's top) and moves there, until the object sits within
    ``pixel_tolerance`` and ``angle_tolerance`` of where it was taught.
    """

    name: ClassVar[str] = "VISUAL_SERVO"
    robot: ClassVar[str | None] = MANIPULATOR
    inputs: ClassVar[tuple[Port, ...]] = (
        Port("height", "Number", "the object's top face above the table [m]", False, OBJECT_HEIGHT),
    )
    outputs: ClassVar[tuple[Port, ...]] = (
        Port("offset", "Number", "how far it moved the hand [m]"),
        Port("turn", "Number", "how far it turned the hand [rad]"),
    )
    demonstration: ClassVar[Demonstrate | None] = Demonstrate(
        "show-view",
        "with the object where it should be, hold the gripper where the grasp starts; the hand "
        "camera's view is remembered",
        MANIPULATOR,
    )
    timeout: ClassVar[float] = 12.0
    period: ClassVar[float] = 0.2  # [s] between pictures
    gain: ClassVar[float] = 0.8  # share of the seen error corrected per picture
    pixel_tolerance: ClassVar[float] = 2.0  # [px]
    angle_tolerance: ClassVar[float] = 0.03  # [rad]
    max_speed: ClassVar[float] = 0.08  # [m/s]

    def train(self, demonstration: Path) -> dict[str, str]:
        from repertoire.vision.features import learn_model
        from repertoire.world.manipulator.room import HAND_IMAGE

        image = _read_png(demonstration)
        if (image.shape[1], image.shape[0]) != HAND_IMAGE:
            raise TrainingError(
                f"{demonstration} is {image.shape[1]}x{image.shape[0]}, but the hand camera "
                f"takes {HAND_IMAGE[0]}x{HAND_IMAGE[1]} pictures; show the view with the hand "
                "camera (CAPTURE_HAND_IMAGE)"
            )
        model = learn_model(image)
        return {"keypoints": str(len(model)), "size": f"{image.shape[1]}x{image.shape[0]}"}

    def reset(self) -> None:
        self._model: Any = None
        self._target: np.ndarray | None = None
        self._next_look = 0.0
        self._twist = np.zeros(6)
        self._start: np.ndarray | None = None
        self._yaw = 0.0

    def _taught(self, tick: Tick) -> None:
        from repertoire.vision.features import learn_model

        assert self.training is not None
        image = _read_png(tick.training_file(self.training))
        self._model = learn_model(image)
        self._target = np.array([image.shape[1] / 2.0, image.shape[0] / 2.0])

    def run(self, tick: Tick) -> Step:
        from repertoire.vision.servo import find_object, servo_step
        from repertoire.world.manipulator.observation import ManipAction

        if self._model is None:
            self._taught(tick)
            self._start = np.asarray(tick.obs.ee_pos, dtype=float).copy()
        if tick.elapsed + 1e-9 < self._next_look:
            return Step(Status.RUNNING, ManipAction(twist=self._twist))
        self._next_look = tick.elapsed + self.period
        from repertoire.world.manipulator.room import HAND_IMAGE

        image = tick.robot.render("wrist", *HAND_IMAGE)
        view = find_object(self._model, image)
        if view is None:
            return Step(Status.FAILURE, _hold(), message="VISUAL_SERVO lost the object from view")
        assert self._target is not None
        # the taught picture's centre is where the model's own centre was: compare the two
        seen = np.asarray(view.centre_px, dtype=float) - (self._model.centre - self._target)
        error = float(np.hypot(*(seen - self._target)))
        if error <= self.pixel_tolerance and abs(view.angle_rad) <= self.angle_tolerance:
            moved = float(np.linalg.norm(np.asarray(tick.obs.ee_pos) - self._start))
            return Step(Status.SUCCESS, _hold(), {"offset": moved, "turn": self._yaw})
        position, rotation = tick.robot.camera_pose("wrist")
        top = float(tick.robot.work_spot()[2]) + float(tick.inputs.get("height", OBJECT_HEIGHT))
        depth = max(0.05, float(position[2]) - top)
        fx = (image.shape[0] / 2.0) / np.tan(np.radians(tick.robot.camera_fovy("wrist")) / 2.0)
        dx, dy, dyaw = servo_step(
            replace(view, centre_px=seen), self._target, 0.0, fx, depth, self.gain
        )
        move = rotation @ np.array([dx, dy, 0.0])
        move[2] = 0.0
        velocity = move / self.period
        speed = float(np.linalg.norm(velocity))
        if speed > self.max_speed:
            velocity *= self.max_speed / speed
        self._yaw += dyaw
        self._twist = np.concatenate([velocity, [0.0, 0.0, dyaw / self.period]])
        return Step(Status.RUNNING, ManipAction(twist=self._twist))


#: the primitives this module adds to the registry
BUILTINS: tuple[type[ActionPrimitive], ...] = (
    LearnObject,
    ObjectRecognition,
    ObjectSimilarity,
    ImageSimilarity,
    LocateObject,
    VisualServo,
)
