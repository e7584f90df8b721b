"""Teachers: the scripted drivers (and saved policies) whose demonstrations a learner imitates.

A teacher stands in for the person at the joystick in the paper's experiments (section V): it
takes the robot on a tour while the recorder logs every primitive's vote, and a learner later
finds fusion weights that imitate its hidden style. Every teacher satisfies
``repertoire.world.base.CommandSource``: ``reset(seed)`` once per episode, then
``teacher(obs) -> Command`` once per control step.

    >>> from repertoire.world.worlds import load_world
    >>> from repertoire.world.mobile import DiffDriveRobot
    >>> from repertoire.demonstration.teachers import make_teacher
    >>> robot = DiffDriveRobot(load_world("corridor-floor"), sensor_noise=0.01)
    >>> teacher = make_teacher("keep-right")
    >>> obs = robot.reset(seed=0)
    >>> teacher.reset(seed=0)
    >>> for _ in range(2000):
    ...     obs = robot.step(teacher(obs))
    >>> robot.collisions
    0

One concept per module:

    perception.py   Wall, Surroundings, nearest_wall, LocalMap: what a teacher knows, from the
                    observation alone (never the world, never ``obs.pose``)
    scripted.py     ScriptedTeacher: the shared pipeline (goal, safety, guard, recovery) and
                    its user hooks (``steer``, ``escape``, ``reset_style``)
    styles.py       WallFollower (keep-right, keep-left), CorridorCenter (center), Slalom
    policy.py       PolicyTeacher: ``fusion:PATH``, a saved fusion policy as a teacher
    registry.py     make_teacher, teacher_names: teachers by spec string
    manipulation.py DoorTeacher, WindowTeacher, HouseholdTeacher: the manipulator's scripted
                    person (``make_teacher("door", seed=3)``; the tasks are ``TASKS``)
"""

from repertoire.demonstration.teachers.manipulation import (
    TASKS,
    DoorTeacher,
    HouseholdTeacher,
    ManipulationStyle,
    ManipulationTeacher,
    WindowTeacher,
)
from repertoire.demonstration.teachers.perception import (
    FREE_REACH,
    HEADINGS,
    WALL_REACH,
    LocalMap,
    Surroundings,
    Wall,
    nearest_wall,
)
from repertoire.demonstration.teachers.policy import PolicyTeacher
from repertoire.demonstration.teachers.registry import make_teacher, teacher_names
from repertoire.demonstration.teachers.scripted import ScriptedTeacher
from repertoire.demonstration.teachers.styles import CorridorCenter, Slalom, WallFollower

__all__ = [
    "FREE_REACH",
    "HEADINGS",
    "TASKS",
    "WALL_REACH",
    "CorridorCenter",
    "DoorTeacher",
    "HouseholdTeacher",
    "LocalMap",
    "ManipulationStyle",
    "ManipulationTeacher",
    "PolicyTeacher",
    "ScriptedTeacher",
    "Slalom",
    "Surroundings",
    "Wall",
    "WallFollower",
    "WindowTeacher",
    "make_teacher",
    "nearest_wall",
    "teacher_names",
]
