"""What the person shows at the work table, request by request, and the behavior library.

The sorting experiment and the planned request both run programs that work at the table (the
behavior library's SORT, PICK_AND_PLACE, FIND_OBJECT, ...); their training requests are
answered alike, by the node's own name: ``ready`` (drag the arm out of the camera's view),
``look`` (arrow keys toward the work spot), ``recognise`` / ``locate`` (show the object),
``approach`` (drag to above it), ``servo`` (hold still for the hand camera), ``descend`` (drag
down to the grasp), ``carry`` (drag up and over a bin), ``drive`` (drive to the table place).
"""

from __future__ import annotations

from collections.abc import Callable
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from repertoire.demonstration.teachers.room_person import RoomPerson, TeachingError, down

PREGRASP = 0.15  # [m] the tool above the object's centre before the servo
GRASP_ABOVE = 0.015  # [m] the tool above the object's centre when it closes
CARRY = 0.16  # [m] the tool above a bin's floor before the release


def library_path() -> Path:
    """The packaged behavior library (SORT, PICK_AND_PLACE, STATUS_CHECK, ...)."""
    return Path(str(resources.files("repertoire.programs") / "library" / "manipulation.xml"))


class TableLesson:
    """What the person shows at each training request of a program that works at the table:
    by the node's own name (its last path part), as a person reads the request's prompt."""

    def __init__(self, robot: Any, person: RoomPerson, bin_for: Callable[[str], str]) -> None:
        self.robot, self.person, self.bin_for = robot, person, bin_for

    def demonstrate(self, node: str, kind: str, name: str) -> Path:
        """The demonstration file for the node at path ``node`` with object ``name`` out."""
        leaf = node.rsplit("/", 1)[-1]
        robot, person = self.robot, self.person
        position, yaw = robot.object_pose(name)
        top = position[2] + _half_height(robot, name)
        if leaf == "drive":
            return person.drive_to(robot.fixtures()["places"]["table"], node=node)
        if leaf == "ready":
            return person.drag([ready_pose(robot)], node=node)
        if leaf == "look":
            return person.point_camera_at(robot.work_spot() + np.array([0.0, 0.0, 0.03]), node=node)
        if leaf in ("recognise", "locate"):
            return person.show_object(name, position[:2], yaw, node=node)[0]
        if leaf == "approach":
            above = np.array([position[0], position[1], top + PREGRASP - 0.03])
            return person.drag([(above, down(yaw))], node=node)
        if leaf == "servo":
            return person.show_hand_view(node=node)
        if leaf == "descend":  # to a little above the centre: the fingers clear the table
            grasp = position + np.array([0.0, 0.0, GRASP_ABOVE])
            return person.drag([(grasp, down(yaw))], node=node)
        if leaf == "carry":
            here = robot.observation()
            lift = (here.ee_pos + np.array([0.0, 0.0, 0.12]), here.ee_quat)
            centre = np.asarray(robot.fixtures()["bins"][self.bin_for(node)])
            over = (np.array([centre[0], centre[1], centre[2] + CARRY]), down(0.0))
            return person.drag([lift, over], node=node)
        raise TeachingError(f"the lesson at the table has nothing to show for {node} ({kind})")


def sort_bin(node: str) -> str:
    """The sorting program's bins: its upper branch (``left``) fills the left bin."""
    return "bin_left" if "/left/" in node else "bin_right"


def ready_pose(robot: Any) -> tuple[np.ndarray, np.ndarray]:
    """Where the arm waits while the head camera looks: tool down, left of the line of sight."""
    spot = robot.work_spot()
    return np.array([spot[0] - 0.2, spot[1] + 0.3, spot[2] + 0.3]), down(0.0)


def _half_height(robot: Any, name: str) -> float:
    spec = next(o for o in robot.objects if o.name == name)
    return float(spec.size[2]) / 2.0
