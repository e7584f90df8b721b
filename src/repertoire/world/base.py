"""The robot contract: what every simulated (or real) robot and every command source provides.

In the spirit of Gymnasium's ``Env``, the whole contract fits in this file::

    robot.reset(seed) -> Observation          one seeding rule for every robot (below)
    robot.step(action) -> Observation         one control step

    source.reset(seed) -> None                a teacher, a policy, an executor, a live operator
    source(observation) -> action             the action to send this step

    >>> robot = DiffDriveRobot(load_world("two-corridors"))
    >>> teacher = make_teacher("keep-left")
    >>> obs = robot.reset(seed=3); teacher.reset(seed=3)
    >>> for _ in range(100):
    ...     obs = robot.step(teacher(obs))

**Seeding.** ``reset(seed)`` with an integer makes everything that follows reproducible: the
layout (a drawn start pose, the positions of the door, the window and the objects) and every
sensor-noise draw come from ``numpy.random.default_rng(seed)``. ``reset()`` without a seed goes
on drawing from the generator of the previous reset, and the first reset of a robot without a
seed uses seed 0, so no run ever depends on OS entropy. The same rule holds for command sources:
a teacher's style variation comes from the seed its ``reset`` was given.

**Teacher.** The person or script that demonstrates is a *teacher*, on every robot: a scripted
keep-left driver, a door-opening operator with a spacemouse, or a person in the studio. Anything
that satisfies ``CommandSource`` can teach, and so can a learned policy.

``repertoire.checks`` holds the checkers (``check_robot``, ``check_primitive``,
``check_policy``, ``check_demonstration``) that tell a user what is wrong with their own robot,
primitive, policy or file.
"""

from __future__ import annotations

from typing import Any, Protocol, TypeVar, runtime_checkable

ObsT = TypeVar("ObsT")
ActT = TypeVar("ActT")
ObsT_contra = TypeVar("ObsT_contra", contravariant=True)
ActT_co = TypeVar("ActT_co", covariant=True)
ObsT_co = TypeVar("ObsT_co", covariant=True)
ActT_contra = TypeVar("ActT_contra", contravariant=True)

#: the seed a robot or command source uses when it is reset for the first time without one
DEFAULT_SEED = 0


@runtime_checkable
class Robot(Protocol[ObsT_co, ActT_contra]):
    """A robot in a world: reset it, then step it one control period at a time.

    Framework hooks a robot implements: ``reset`` and ``step``; ``rate`` is its control rate.
    Everything else (rendering, fixtures, the world) is the robot's own business.
    """

    @property
    def rate(self) -> float:
        """Control steps per second [Hz]."""
        ...

    def reset(self, seed: int | None = None) -> ObsT_co:
        """Start a new run: layout and noise from ``seed`` (see the module docstring)."""
        ...

    def step(self, action: ActT_contra) -> ObsT_co:
        """Apply ``action`` for one control period and return the new observation."""
        ...


@runtime_checkable
class CommandSource(Protocol[ObsT_contra, ActT_co]):
    """Anything that drives a robot: a teacher, a learned policy, an executor, a live operator."""

    def reset(self, seed: int | None = None) -> None:
        """Forget the previous run; draw any variation from ``seed``."""
        ...

    def __call__(self, obs: ObsT_contra) -> ActT_co:
        """The action to send for this observation."""
        ...


def describe_source(source: Any) -> str:
    """The name a recording stores for its command source: its ``spec`` or its class name."""
    spec = getattr(source, "spec", None)
    return str(spec) if spec else type(source).__name__
