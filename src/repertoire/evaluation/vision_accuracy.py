"""Accuracy of LEARN_OBJECT and OBJECT_RECOGNITION in the simulated room, on fixed seeds.

    >>> rows = segmentation_iou(robot_seed=0, placements=20, seed=0)
    >>> segmentation_summary(rows)["median_iou"]             # against MuJoCo's segmentation
    >>> rows = recognition_accuracy(robot_seed=0, seed=0)
    >>> recognition_summary(rows)["correct_share"], recognition_summary(rows)["false_accepts"]

Both measure the vision modules with their defaults (``segment_object``, ``learn_model``,
``match``), on the room task's head camera at the programs' picture size (``room.HEAD_IMAGE``,
960 x 720), with the head at its home direction (it centres the work spot).

Segmentation (``segmentation_iou``)
    Each placement is what a person does for the paper's two-step demonstration
    (``RoomPerson.show_object``): with the object parked, the robot captures the background;
    the person puts the object on the work table and the robot captures again; the pair goes
    to ``segment_object``. The object is drawn in turn from the robot's objects, at an offset
    uniform in a disc of ``radius`` (5 cm) around the work spot, a yaw uniform in
    +-``max_yaw`` (30 deg) and a lighting factor uniform in ``lighting`` (0.8..1.2), the same
    for both captures (they are a second apart). The arm is at its room home, as when the
    person shows an object; there it hides part of an object put left of the work spot (up
    to about 60 % on some rooms), in both captures alike (``clear_arm`` moves it away first).
    The truth is ``render_mask``: the object's visible pixels in MuJoCo's segmentation
    rendering of the second capture; a row keeps the IoU of the two masks. The simulator's
    camera draws no noise, so the two captures differ only where the object is; ``noise``
    (grey levels, default 0) adds independent Gaussian sensor noise to each capture, to see
    the automatic threshold work against some.

Recognition (``recognition_accuracy``)
    The arm first moves ``CLEAR_SHIFT`` (15 cm) left of its room home: at home it hides part
    of an object put 3-6 cm left of the work spot, which would mix occlusion into every
    other kind of view. Each object's model is learned once, as the person shows it (at the
    work spot, yaw 0, lighting 1.0, background then object). Then held-out views of every
    object, of these kinds (``VIEW_KINDS``): ``position`` (offset within 6 cm), ``yaw``
    (+-30 deg), ``turned`` (90, 180, -90 deg: ``TURNS``), ``lighting`` (0.7..1.3), ``occlusion`` (at
    another position and yaw, the arm moved between the camera and the object until 20-40 %
    of its visible pixels are hidden) and ``mixed`` (position, yaw and lighting drawn
    together). The object is alone on the table in each view; ``match`` runs with its own
    model (it must be found) and with every other object's model (it must not be: a found
    one is a false accept). One row per (view, model).

Why the occluder is the arm: another object as occluder would be in the picture too, and
finding its model there would be right, not a false accept, so the views would no longer test
"no false accept of the other object". The tool moves (world-frame twist, not turning) toward
the line of sight to the object's centre at a drawn height (0.93..1.0 m), at ``ARM_FAST``
while none of the object is hidden and at 0.1 m/s after, and stops once the share of the
object's pixels whose colour changed (checked every control step at ``OCCLUSION_SIZE``)
reaches a drawn target in 0.20..0.40; the row keeps the share hidden according to MuJoCo's
segmentation then (``render_mask`` before and after, at ``OCCLUSION_SIZE``).

Seeds: ``robot_seed`` draws the room (table pose, parking slots); ``seed`` draws the
placements and views (``numpy.random.default_rng``) and, from a generator of its own, the
sensor noise, so the same seed gives the same placements with and without noise.
"""

from __future__ import annotations

import logging
import math
import statistics
import time
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from repertoire.errors import ParameterError
from repertoire.vision.features import ObjectModel, match
from repertoire.vision.model_file import model_from_segmentation
from repertoire.vision.segmentation import segment_object
from repertoire.world.manipulator import ManipAction  # picks the GL backend before MuJoCo loads
from repertoire.world.manipulator.room import HEAD_IMAGE

if TYPE_CHECKING:
    from repertoire.world.manipulator.robot import MobileManipulator

__all__ = [
    "IOU_GOAL",
    "RECOGNITION_GOAL",
    "VIEW_KINDS",
    "learn_models",
    "recognition_accuracy",
    "recognition_summary",
    "segmentation_iou",
    "segmentation_summary",
    "summary",
]

log = logging.getLogger(__name__)

IOU_GOAL = 0.9  # the median IoU over the placements
RECOGNITION_GOAL = 0.95  # the share of own-object views found
VIEW_KINDS = ("position", "yaw", "turned", "lighting", "occlusion", "mixed")
TURNS = (90.0, 180.0, -90.0)  # yaws of the turned views [deg]
SETTLE_STEPS = 3  # control steps between placing an object and a capture (as RoomPerson)
HEAD_STEPS = 25  # control steps after a reset, for the servos and objects to settle
OCCLUSION_SIZE = (160, 120)  # image size of the occlusion checks (a share, not a mask) [px]
OCCLUSION_SHARE = (0.2, 0.4)  # drawn target share of the object hidden by the arm
OCCLUDER_HEIGHT = (0.93, 1.0)  # height of the arm's target on the line of sight [m]
ARM_SPEED = 0.1  # [m/s] the occluding arm's tool speed
ARM_FAST = 0.3  # [m/s] the tool's speed on the way, before it hides anything
ARM_GAIN = 5.0  # [1/s] tool speed per metre to the target, below the speed limit
# The room home hides part of an object put 3-6 cm left of the work spot (+y: image left),
# so the recognition views move the tool this far left first [m, world]
CLEAR_SHIFT = (0.0, 0.15, 0.0)
MAX_ARM_STEPS = 400  # 8 s of control: the arm gives up if the object is still not hidden
CHANGED = 30  # a pixel whose colour moved more than this (max over channels) is hidden


# -- the robot --------------------------------------------------------------------------------
def _robot(robot_seed: int, robot: MobileManipulator | None) -> MobileManipulator:
    """The room robot of ``robot_seed``: ``robot`` reset to it, or a new one (default objects)."""
    if robot is None:
        from repertoire.world.manipulator.robot import MobileManipulator

        robot = MobileManipulator("room", seed=robot_seed)
    elif robot.task != "room":
        raise ParameterError(f"the vision accuracy needs the room task's robot, got {robot.task!r}")
    robot.reset(seed=robot_seed)
    _settle(robot, HEAD_STEPS)
    return robot


def _tool_step(robot: MobileManipulator, target: np.ndarray, speed: float = ARM_SPEED) -> Any:
    """One control step of the tool toward world ``target``, at most ``speed``, not turning."""
    velocity = ARM_GAIN * (target - robot.observation().ee_pos)
    norm = float(np.linalg.norm(velocity))
    if norm > speed:
        velocity *= speed / norm
    return robot.step(ManipAction(np.concatenate((velocity, np.zeros(3)))))


def _clear_arm(robot: MobileManipulator) -> None:
    """Move the tool from its room home CLEAR_SHIFT to the left, out of every view's way."""
    target = robot.observation().ee_pos + np.asarray(CLEAR_SHIFT)
    for _ in range(MAX_ARM_STEPS):
        if np.linalg.norm(target - _tool_step(robot, target, ARM_FAST).ee_pos) < 0.003:
            break
    _settle(robot)


def _names(robot: MobileManipulator) -> list[str]:
    """The robot's object names; recognition needs two at least (a found and a refused one)."""
    names = [spec.name for spec in robot.objects]
    if len(names) < 2:
        raise ParameterError(
            f"recognition needs at least two objects (one to find, one not to), got {names}"
        )
    return names


def _settle(robot: MobileManipulator, steps: int = SETTLE_STEPS) -> None:
    """Hold still for ``steps`` control steps, as a person waits before a capture."""
    for _ in range(steps):
        robot.step(ManipAction(np.zeros(6)))


def _park_all(robot: MobileManipulator) -> None:
    """Every object back on the second table: the work table is empty (a background)."""
    for spec in robot.objects:
        robot.park_object(spec.name)


def _camera(image: np.ndarray, noise: float, rng: np.random.Generator) -> np.ndarray:
    """``image`` with Gaussian sensor noise of ``noise`` grey levels (none when 0)."""
    if noise <= 0:
        return image
    return np.clip(image + rng.normal(0.0, noise, image.shape), 0, 255).astype(np.uint8)


def _offset(rng: np.random.Generator, radius: float) -> np.ndarray:
    """A point uniform in a disc of ``radius`` [m]."""
    r, a = radius * math.sqrt(rng.uniform()), rng.uniform(0, 2 * math.pi)
    return np.array([r * math.cos(a), r * math.sin(a)])


def _iou(a: np.ndarray, b: np.ndarray) -> float:
    """Intersection over union of two boolean masks (1 when both are empty)."""
    union = int(np.count_nonzero(a | b))
    return 1.0 if union == 0 else int(np.count_nonzero(a & b)) / union


# -- segmentation -----------------------------------------------------------------------------
def segmentation_iou(
    robot_seed: int = 0,
    placements: int = 20,
    seed: int = 0,
    *,
    radius: float = 0.05,
    max_yaw: float = math.radians(30.0),
    lighting: tuple[float, float] = (0.8, 1.2),
    noise: float = 0.0,
    clear_arm: bool = False,
    size: tuple[int, int] = HEAD_IMAGE,
    robot: MobileManipulator | None = None,
) -> list[dict[str, Any]]:
    """IoU of LEARN_OBJECT's mask against MuJoCo's segmentation, one row per placement.

    ``clear_arm`` moves the arm CLEAR_SHIFT left first (as the recognition views do), so no
    placement is partly hidden by it; by default it stays at its room home, where it hides
    part of objects put left of the work spot in both captures (``pixels_true`` drops).

    Rows: placement, object, dx_mm, dy_mm, offset_mm (from the work spot), yaw_deg, lighting,
    threshold (the automatic theta), pixels_true, pixels_segmented, iou, seconds; an empty
    segmentation (``ParameterError`` from ``segment_object``) is a row with threshold None and
    iou 0. ``robot`` (a room robot) is reused when given, reset to ``robot_seed``.
    """
    if placements < 1:
        raise ParameterError(f"placements must be at least 1, got {placements}")
    robot = _robot(robot_seed, robot)
    if clear_arm:
        _clear_arm(robot)
    names = [spec.name for spec in robot.objects]
    spot = robot.work_spot()
    rng, noise_rng = np.random.default_rng(seed), np.random.default_rng([seed, 1])
    rows: list[dict[str, Any]] = []
    for k in range(placements):
        started = time.perf_counter()
        name = names[k % len(names)]
        offset = _offset(rng, radius)
        yaw = float(rng.uniform(-max_yaw, max_yaw))
        light = float(rng.uniform(*lighting))
        robot.set_lighting(light)
        _park_all(robot)
        _settle(robot)
        background = _camera(robot.render("head", *size), noise, noise_rng)
        robot.place_object(name, (spot[:2] + offset).tolist(), yaw)
        _settle(robot)
        image = _camera(robot.render("head", *size), noise, noise_rng)
        truth = robot.render_mask(name, "head", *size)
        try:
            seg = segment_object(background, image)
            mask, theta = seg.mask, seg.theta
        except ParameterError as exc:
            log.warning("placement %d of %s: %s", k, name, exc)
            mask, theta = np.zeros_like(truth), None
        rows.append(
            {
                "placement": k,
                "object": name,
                "dx_mm": round(1000 * float(offset[0]), 1),
                "dy_mm": round(1000 * float(offset[1]), 1),
                "offset_mm": round(1000 * float(np.hypot(*offset)), 1),
                "yaw_deg": round(math.degrees(yaw), 1),
                "lighting": round(light, 3),
                "threshold": theta,
                "pixels_true": int(truth.sum()),
                "pixels_segmented": int(mask.sum()),
                "iou": round(_iou(mask, truth), 4),
                "seconds": round(time.perf_counter() - started, 2),
            }
        )
        log.debug("segmentation %s", rows[-1])
        robot.park_object(name)
    _robot(robot_seed, robot)
    return rows


def segmentation_summary(rows: Sequence[dict[str, Any]], goal: float = IOU_GOAL) -> dict[str, Any]:
    """The figures a report gives: placements, median, min and mean IoU, share at ``goal``."""
    if not rows:
        raise ParameterError("no segmentation rows to summarise; run segmentation_iou first")
    ious = [float(r["iou"]) for r in rows]
    return {
        "placements": len(ious),
        "median_iou": round(statistics.median(ious), 4),
        "min_iou": round(min(ious), 4),
        "mean_iou": round(statistics.fmean(ious), 4),
        "share_at_goal": round(sum(v >= goal for v in ious) / len(ious), 4),
        "goal": goal,
        "passed": statistics.median(ious) >= goal,
        "worst": min(rows, key=lambda r: float(r["iou"])),
    }


# -- recognition ------------------------------------------------------------------------------
def learn_models(
    robot: MobileManipulator, size: tuple[int, int] = HEAD_IMAGE
) -> dict[str, ObjectModel]:
    """Every object's model as the person shows it: at the work spot, yaw 0, lighting 1.0,
    background (all parked) then the object; ``{name: ObjectModel}``."""
    spot = robot.work_spot()
    robot.set_lighting(1.0)
    models: dict[str, ObjectModel] = {}
    for spec in robot.objects:
        _park_all(robot)
        _settle(robot)
        background = robot.render("head", *size)
        robot.place_object(spec.name, spot[:2].tolist(), 0.0)
        _settle(robot)
        models[spec.name] = model_from_segmentation(background, robot.render("head", *size))
        log.info("model of %s: %d keypoints", spec.name, len(models[spec.name]))
        robot.park_object(spec.name)
    return models


def _views(names: Sequence[str], per_kind: int, rng: np.random.Generator) -> list[dict[str, Any]]:
    """The held-out views: per object, ``per_kind`` of each kind (``turned`` goes through
    TURNS, at the work spot, then again at offsets within 6 cm); each a dict of kind, object,
    offset, yaw, lighting, hide (and the occluder's height and aside)."""
    views: list[dict[str, Any]] = []
    for name in names:
        for kind in VIEW_KINDS:
            for k in range(per_kind):
                view: dict[str, Any] = {
                    "kind": kind,
                    "object": name,
                    "offset": np.zeros(2),
                    "yaw": 0.0,
                    "lighting": 1.0,
                    "hide": 0.0,
                }
                if kind in ("position", "occlusion", "mixed") or (
                    kind == "turned" and k >= len(TURNS)
                ):
                    view["offset"] = _offset(rng, 0.06)
                if kind in ("yaw", "occlusion", "mixed"):
                    view["yaw"] = float(rng.uniform(-math.radians(30), math.radians(30)))
                if kind == "turned":
                    view["yaw"] = math.radians(TURNS[k % len(TURNS)])
                if kind in ("lighting", "mixed"):
                    view["lighting"] = float(rng.uniform(0.7, 1.3))
                if kind == "occlusion":
                    view["hide"] = float(rng.uniform(*OCCLUSION_SHARE))
                    view["height"] = float(rng.uniform(*OCCLUDER_HEIGHT))
                    view["aside"] = float(rng.uniform(-0.01, 0.01))
                views.append(view)
    return views


def _occlude(robot: MobileManipulator, name: str, view: dict[str, Any]) -> float:
    """Move the arm between the head camera and object ``name`` until about ``view["hide"]``
    of the object is hidden; the share MuJoCo's segmentation reports hidden then."""
    width, height = OCCLUSION_SIZE
    full = robot.render_mask(name, "head", width, height)
    if not full.any():
        raise ParameterError(f"object {name!r} is out of the head camera's view")
    reference = robot.render("head", width, height).astype(np.int16)
    camera, _ = robot.camera_pose("head")
    centre, _ = robot.object_pose(name)
    # the point of the line of sight camera -> object centre at the drawn height, moved aside
    s = (camera[2] - view["height"]) / (camera[2] - centre[2])
    target = camera + s * (centre - camera)
    sight = (centre - camera)[:2] / np.linalg.norm((centre - camera)[:2])
    target[:2] += view["aside"] * np.array([-sight[1], sight[0]])
    goal, hidden = view["hide"] * np.count_nonzero(full), 0
    for _ in range(MAX_ARM_STEPS):
        # fast while nothing is hidden, then at ARM_SPEED checking every step
        _tool_step(robot, target, ARM_SPEED if hidden else ARM_FAST)
        image = robot.render("head", width, height).astype(np.int16)
        hidden = int(np.count_nonzero((np.abs(image - reference).max(axis=2) > CHANGED) & full))
        if hidden >= goal:
            break
    else:
        log.warning("the arm did not hide %.0f %% of %s", 100 * view["hide"], name)
    visible = robot.render_mask(name, "head", width, height)
    return 1.0 - float(np.count_nonzero(visible)) / float(np.count_nonzero(full))


def recognition_accuracy(
    robot_seed: int = 0,
    seed: int = 0,
    *,
    per_kind: int = 2,
    size: tuple[int, int] = HEAD_IMAGE,
    robot: MobileManipulator | None = None,
    models: dict[str, ObjectModel] | None = None,
) -> list[dict[str, Any]]:
    """OBJECT_RECOGNITION on held-out views: one row per (view, model).

    Rows: view, kind, object (the one on the table), model, expected (whether the model should
    be found: its own object), found, inliers, matches, correct (found == expected), dx_mm,
    dy_mm, yaw_deg, lighting, occluded (share hidden, 0 without the arm). ``models`` (from
    ``learn_models`` on the same robot seed) are learned here when None.
    """
    if per_kind < 1:
        raise ParameterError(f"per_kind must be at least 1, got {per_kind}")
    robot = _robot(robot_seed, robot)
    names = _names(robot)
    _clear_arm(robot)
    if models is None:
        models = learn_models(robot, size)
    spot = robot.work_spot()
    rows: list[dict[str, Any]] = []
    moved = False
    for index, view in enumerate(_views(names, per_kind, np.random.default_rng(seed))):
        name = view["object"]
        if moved:  # the arm hid the last object: home, then out of the way again
            _robot(robot_seed, robot)
            _clear_arm(robot)
        _park_all(robot)
        robot.set_lighting(view["lighting"])
        robot.place_object(name, (spot[:2] + view["offset"]).tolist(), view["yaw"])
        _settle(robot)
        moved = view["kind"] == "occlusion"
        occluded = _occlude(robot, name, view) if moved else 0.0
        image = robot.render("head", *size)
        for model_name in names:
            result = match(models[model_name], image)
            expected = model_name == name
            rows.append(
                {
                    "view": index,
                    "kind": view["kind"],
                    "object": name,
                    "model": model_name,
                    "expected": expected,
                    "found": bool(result.found),
                    "inliers": int(result.inliers),
                    "matches": int(result.matches),
                    "correct": bool(result.found) == expected,
                    "dx_mm": round(1000 * float(view["offset"][0]), 1),
                    "dy_mm": round(1000 * float(view["offset"][1]), 1),
                    "yaw_deg": round(math.degrees(view["yaw"]), 1),
                    "lighting": round(view["lighting"], 3),
                    "occluded": round(occluded, 3),
                }
            )
            log.debug("recognition %s", rows[-1])
    _robot(robot_seed, robot)
    return rows


def recognition_summary(
    rows: Sequence[dict[str, Any]], goal: float = RECOGNITION_GOAL
) -> dict[str, Any]:
    """The figures a report gives: own-object views and the share found, other-object checks
    and false accepts, the share per view kind, and the rows that were wrong."""
    if not rows:
        raise ParameterError("no recognition rows to summarise; run recognition_accuracy first")
    own = [r for r in rows if r["expected"]]
    other = [r for r in rows if not r["expected"]]
    found = sum(bool(r["found"]) for r in own)
    false = sum(bool(r["found"]) for r in other)
    share = found / len(own) if own else 0.0
    by_kind = {
        kind: round(sum(bool(r["found"]) for r in own if r["kind"] == kind) / n, 4)
        for kind in dict.fromkeys(r["kind"] for r in own)
        if (n := sum(r["kind"] == kind for r in own))
    }
    return {
        "own_views": len(own),
        "found": found,
        "correct_share": round(share, 4),
        "other_checks": len(other),
        "false_accepts": false,
        "all_correct_share": round(sum(bool(r["correct"]) for r in rows) / len(rows), 4),
        "by_kind": by_kind,
        "min_own_inliers": min((int(r["inliers"]) for r in own), default=0),
        "max_other_inliers": max((int(r["inliers"]) for r in other), default=0),
        "goal": goal,
        "passed": share >= goal and false == 0 and len(own) > 0,
        "wrong": [r for r in rows if not r["correct"]],
    }


def summary(rows: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """``segmentation_summary`` or ``recognition_summary``, whichever the rows are from."""
    if rows and "iou" in rows[0]:
        return segmentation_summary(rows)
    return recognition_summary(rows)
