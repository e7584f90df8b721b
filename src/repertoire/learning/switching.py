"""Switching conditions: what ended each recognised behavior in the demonstration, task-relative.

    >>> diagram = recognizer.recognize(demo).diagram
    >>> diagram = learn_conditions(diagram, demo)
    >>> diagram.segments[2].conditions      # {'duration': 3.1, 'handle_angle': 0.47, ...}
    >>> diagram.to_xml("door.xml")          # conditions are floats, so they round-trip

A recognised diagram says *which* behaviors ran and *when*; to execute it on a door placed
elsewhere the robot also needs to know *when to switch*. For every segment we measure, in the
demonstration, the quantity a roboticist would watch for that behavior, at the segment's
recognised boundary, expressed relative to the task (a handle angle, a door angle, a distance
along the approach axis, a wiped fraction), never as an absolute position, so the condition
transfers to a new seed. The conditions per behavior (all values float, SI units):

==================  ===========================================================================
behavior            condition keys (the segment ends when ...)
==================  ===========================================================================
stand-still         ``duration``: the time seen has passed
force-following     ``goal`` 1 (handle): ... the handle is grasped; the tool is driven to the
                    handle grasp pose plus ``grasp_offset.x/y/z`` (handle frame, what the
                    teacher actually grasped) and closes within ``close_distance``.
                    ``goal`` 2 (pane): ... the tool presses the pane with at least
                    ``contact_force`` for ``stall_time``
turning             ``handle_angle``: ... the lever is down this far (90 % of the deepest seen)
                    and ``unlatched`` (1) the latch has let go
pulling             ``door_angle``: ... the door is open this far (seen at the boundary)
plane-move          ``wiped``: ... this fraction of the wipe region is wiped (seen at the end)
moving-back         ``retreat``: ... the tool is this far back along its approach axis [m]
==================  ===========================================================================

Every segment also carries ``duration`` (the per-segment timeout of the executor is a multiple
of it) and ``param.<name>``: the behavior's set points and gains as the demonstration used them
(from the file's ``behaviors`` metadata, or estimated from the wrench when it is missing: the
turning torque from |t_z|, the pulling force from |f_z|, the plane-move press force from |f_z|).
The turning torque is stored as a magnitude; its sign is chosen at run time from the handle
axis of the door the robot faces.
"""

from __future__ import annotations

import logging
import math
from typing import Any

import numpy as np

from repertoire.demonstration.dataset import Demonstration
from repertoire.errors import DemonstrationError
from repertoire.world.geometry import quaternion_matrix

log = logging.getLogger(__name__)

#: ``conditions["goal"]`` of a force-following segment: where the guided motion goes.
GOAL_NONE, GOAL_HANDLE, GOAL_PANE = 0.0, 1.0, 2.0
#: Fraction of the deepest demonstrated handle angle that counts as "turned".
HANDLE_FRACTION = 0.9
#: Fraction of the demonstrated press force that counts as "in contact" when reaching the pane.
CONTACT_FRACTION = 0.6
#: Set points a behavior's ``param.*`` may carry, and how each is estimated without metadata.
_SET_POINTS = {"turning": "torque", "pulling": "force", "plane-move": "press_limit"}


def _column(demo: Demonstration, name: str, default: float = math.nan) -> np.ndarray:
    """A float column, or ``default`` everywhere when the demonstration lacks it."""
    if demo.has(name):
        return np.asarray(demo.column(name), dtype=float)
    return np.full(len(demo), default)


def _rotations(demo: Demonstration) -> np.ndarray:
    """(T, 3, 3) world <- tool rotations from the quaternion columns (identity when missing)."""
    if not all(demo.has(f"ee.q{a}") for a in "wxyz"):
        return np.tile(np.eye(3), (len(demo), 1, 1))
    return quaternion_matrix(
        np.column_stack([np.asarray(demo.column(f"ee.q{a}"), dtype=float) for a in "wxyz"])
    )


def reference_fixtures(demo: Demonstration) -> dict[str, Any]:
    """The demonstrated scene's fixtures at the start of the run (``MobileManipulator.fixtures``).

    Read from the metadata key ``"fixtures"``, which the recorder writes. A file recorded before
    that key existed has its scene rebuilt from its ``task`` and ``seed`` (the layout is a
    function of them); a file that says neither gets no fixtures, and grasp offsets default to
    zero. Only used to express where the teacher grasped relative to the handle.
    """
    fixtures = demo.meta.get("fixtures")
    if isinstance(fixtures, dict):
        return fixtures
    task, seed = demo.meta.get("task"), demo.meta.get("seed")
    if task is None or seed is None:
        log.info("%s names no fixtures, task or seed; grasp offsets default to zero", demo.name)
        return {}
    from repertoire.world.manipulator.scene import TASKS

    if str(task) not in TASKS:
        raise DemonstrationError(
            f"{demo.name} has no 'fixtures' metadata and its task {task!r} "
            f"is no manipulator scene ({', '.join(TASKS)}); re-record it "
            "with this version of repertoire"
        )
    from repertoire.world.manipulator.robot import MobileManipulator

    log.info(
        "%s has no 'fixtures' metadata: rebuilding the %s scene of seed %s", demo.name, task, seed
    )
    return MobileManipulator(task=str(task), seed=int(seed)).fixtures()  # at its reset


class _Channels:
    """The demonstration's channels the conditions are measured on, read once."""

    def __init__(self, demo: Demonstration) -> None:
        if not demo.has("t") or len(demo) < 2:
            raise DemonstrationError(
                f"{demo.name} needs a 't' column and at least 2 rows to "
                "learn switching conditions; pass a recorded demonstration"
            )
        self.t = np.asarray(demo.column("t"), dtype=float)
        self.ee = np.column_stack([_column(demo, f"ee.{a}", 0.0) for a in "xyz"])
        self.rot = _rotations(demo)
        self.wrench = np.column_stack(
            [_column(demo, f"wrench.{a}", 0.0) for a in ("fx", "fy", "fz", "tx", "ty", "tz")]
        )
        self.gripper = _column(demo, "gripper", 1.0)
        grasped = demo.column("grasped") if demo.has("grasped") else [None] * len(demo)
        self.grasped = np.array([g is not None and g == g and str(g) != "" for g in grasped])
        self.door = _column(demo, "door.angle")
        self.handle = _column(demo, "handle.angle")
        self.wiped = _column(demo, "window.wiped")
        self.behaviors = demo.meta.get("behaviors") or {}

    def rows(self, start: float, end: float) -> np.ndarray:
        """Row indices of the span [start, end) (at least one row)."""
        idx = np.flatnonzero((self.t >= start - 1e-9) & (self.t < end - 1e-9))
        if len(idx) == 0:
            idx = np.array([int(np.clip(np.searchsorted(self.t, start), 0, len(self.t) - 1))])
        return idx


def _finite(value: float, default: float) -> float:
    return float(value) if np.isfinite(value) else float(default)


def _nanmax(values: np.ndarray, default: float = math.nan) -> float:
    values = values[np.isfinite(values)]
    return float(values.max()) if len(values) else default


def _params(ch: _Channels, label: str, rows: np.ndarray) -> dict[str, float]:
    """``param.*``: the behavior's numeric parameters as demonstrated (metadata or estimate)."""
    params = dict((ch.behaviors.get(label) or {}).get("params") or {})
    out = {
        f"param.{k}": float(v)
        for k, v in params.items()
        if isinstance(v, int | float) and math.isfinite(float(v))
    }
    key = _SET_POINTS.get(label)
    if key is not None and f"param.{key}" not in out:  # estimate from the wrist reading
        axis = 5 if label == "turning" else 2
        out[f"param.{key}"] = float(np.percentile(np.abs(ch.wrench[rows, axis]), 75))
    if label == "turning" and "param.torque" in out:
        out["param.torque"] = abs(out["param.torque"])
    if label == "pulling" and "param.force" in out:
        out["param.force"] = -abs(out["param.force"])  # always pulls back along tool z
    return out


def _force_following(
    ch: _Channels, rows: np.ndarray, following: str | None, fixtures: dict[str, Any], end_row: int
) -> dict[str, float]:
    """Conditions of a guided motion: to the handle (grasped) or onto the pane (pressing)."""
    to_handle = following in ("turning", "pulling") or bool(ch.grasped[end_row])
    if to_handle:
        cond = {"goal": GOAL_HANDLE, "grasped": 1.0, "close_distance": 0.008}
        held = np.flatnonzero(ch.grasped[rows[0] :])
        offset = np.zeros(3)
        if len(held) and "handle" in fixtures:
            pos = np.asarray(fixtures["handle"]["grasp_pos"], dtype=float)
            rot = np.asarray(fixtures["handle"]["grasp_rot"], dtype=float)
            offset = rot.T @ (ch.ee[rows[0] + held[0]] - pos)
            if np.linalg.norm(offset) > 0.03:  # not where the grasp point is: do not trust it
                offset = np.zeros(3)
        cond.update({f"grasp_offset.{a}": float(v) for a, v in zip("xyz", offset, strict=True)})
        return cond
    if following == "plane-move":
        tail = rows[ch.t[rows] >= ch.t[rows[-1]] - 0.3]
        speed = 0.01
        if len(tail) > 1:
            steps = np.linalg.norm(np.diff(ch.ee[tail], axis=0), axis=1) / np.diff(ch.t[tail])
            speed = max(speed, float(np.percentile(steps, 90)))
        press = (ch.behaviors.get("plane-move") or {}).get("params", {}).get("press_limit", 15.0)
        return {
            "goal": GOAL_PANE,
            "contact_force": CONTACT_FRACTION * float(press),
            "stall_time": 0.3,
            "stall_speed": speed,
        }
    return {"goal": GOAL_NONE}


def learn_conditions(
    diagram: Any, demo: Demonstration, fixtures: dict[str, Any] | None = None
) -> Any:
    """A copy of ``diagram`` whose segments carry the switching conditions ``demo`` showed.

    ``fixtures`` (``MobileManipulator.fixtures()`` of the demonstrated scene) default to
    ``reference_fixtures(demo)``; pass ``{}`` to learn without them (no grasp offsets).
    """
    ch = _Channels(demo)
    fixtures = reference_fixtures(demo) if fixtures is None else fixtures
    segments = list(diagram.segments)
    out = []
    for k, seg in enumerate(segments):
        label = str(seg.label)
        rows = ch.rows(float(seg.start), float(seg.end))
        end_row = int(rows[-1])
        following = str(segments[k + 1].label) if k + 1 < len(segments) else None
        cond: dict[str, float] = {"duration": max(float(seg.end) - float(seg.start), 0.0)}
        if label == "force-following":
            cond.update(_force_following(ch, rows, following, fixtures, end_row))
        elif label == "turning":
            deepest = _nanmax(ch.handle[rows], 0.5)
            cond.update(handle_angle=HANDLE_FRACTION * deepest, unlatched=1.0)
        elif label == "pulling":
            at_end = _finite(ch.door[end_row], 1.0)
            cond["door_angle"] = min(at_end, _nanmax(ch.door[rows], at_end))
        elif label == "plane-move":
            cond["wiped"] = _finite(ch.wiped[end_row], 0.9)
        elif label == "moving-back":
            approach = ch.rot[rows[0]][:, 2]
            cond["retreat"] = max(0.0, float(-(ch.ee[end_row] - ch.ee[rows[0]]) @ approach))
        cond.update(_params(ch, label, rows))
        merged = {**dict(getattr(seg, "conditions", None) or {}), **cond}
        out.append(
            type(seg)(
                label,
                float(seg.start),
                float(seg.end),
                {key: float(v) for key, v in merged.items()},
            )
        )
        log.debug("%s [%.2f, %.2f]: %s", label, seg.start, seg.end, cond)
    return type(diagram)(out, diagram.task, dict(getattr(diagram, "meta", None) or {}))
