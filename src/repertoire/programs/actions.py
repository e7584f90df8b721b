"""Action primitives: the trainable black boxes that programs are wired from.

A primitive declares its ports, the robot it needs, and what a person must demonstrate to train
it (or that it needs no training, like CLOSE_GRIPPER). Its author writes three hooks, as in
py_trees' ``initialise``/``update`` split; the framework does the bookkeeping::

    user hooks        train(demonstration) -> learned values     from a recording, once
                      reset()                                     each time the node starts
                      run(tick) -> Step(status, action, outputs)  each control step
    framework         teach(path, workspace)  copies the file in, keeps a Training record
                      tick(tick)              NEEDS_DEMONSTRATION if untrained, status, outputs,
                                              a user hook's exception turned into a FAILURE

    >>> class Beep(ActionPrimitive):
    ...     name = "BEEP"
    ...     outputs = (Port("done", "Bool"),)
    ...     def run(self, tick):
    ...         return Step(Status.SUCCESS, outputs={"done": True})
    >>> register_primitive(Beep)            # repertoire.programs.registry

Training belongs to the instance: two MOVE_TO nodes in one program keep two ``Training``
records, each referring to its own demonstration file in the workspace.
"""

from __future__ import annotations

import abc
import enum
import hashlib
import logging
import shutil
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from repertoire.errors import RepertoireError
from repertoire.programs.ports import PORT_TYPES, Port

log = logging.getLogger(__name__)

MOBILE = "mobile"
MANIPULATOR = "manipulator"


class TrainingError(RepertoireError):
    """A demonstration cannot train this primitive (wrong robot, missing columns, no file)."""


class Status(enum.Enum):
    """What a node reports after a tick."""

    IDLE = "IDLE"  # not started in this run
    RUNNING = "RUNNING"
    SUCCESS = "SUCCESS"
    FAILURE = "FAILURE"
    NEEDS_DEMONSTRATION = "NEEDS_DEMONSTRATION"


@dataclass(frozen=True)
class Demonstrate:
    """What a person must show to train a primitive, as a training request tells them."""

    kind: str  # drive | drag-arm | show-object | show-background | point-camera
    prompt: str  # one sentence for the person
    robot: str | None  # MOBILE or MANIPULATOR: whose recording trains it; None: either


@dataclass
class Training:
    """One instance's training: its demonstration (a file in the workspace) and what was learned.

    ``source`` is relative to the workspace, so a workspace moves as a whole; ``values`` are the
    learned parameters as text, so a program file shows what its primitives learned.
    """

    source: str
    sha256: str
    values: dict[str, str] = field(default_factory=dict)


@dataclass
class Tick:
    """What a primitive sees on one control step."""

    obs: Any  # the robot's latest observation
    robot: Any
    inputs: Mapping[str, Any]  # this node's input values, by port name
    elapsed: float  # [s] since this node started
    dt: float  # [s] control period
    rng: np.random.Generator
    workspace: Path | None = None  # the program's folder: training files are relative to it

    def training_file(self, training: Training) -> Path:
        """The stored demonstration of ``training`` (a path relative to the workspace)."""
        if self.workspace is None:
            raise TrainingError("this run has no workspace to read training files from")
        return Path(self.workspace) / training.source


@dataclass
class Step:
    """A primitive's answer for one tick: its status, the action to send, its outputs."""

    status: Status
    action: Any = None  # None: nothing to send this step
    outputs: dict[str, Any] = field(default_factory=dict)
    message: str = ""  # why, for FAILURE


def sha256(path: Path) -> str:
    """The hex SHA-256 of a file: a training record names exactly the data it came from."""
    digest = hashlib.sha256()
    with path.open("rb") as handle:
        for chunk in iter(lambda: handle.read(1 << 20), b""):
            digest.update(chunk)
    return digest.hexdigest()


class ActionPrimitive(abc.ABC):
    """Base class of every action primitive; subclasses set the class attributes and hooks."""

    name: ClassVar[str]
    robot: ClassVar[str | None] = None  # MOBILE, MANIPULATOR, or None (any robot)
    inputs: ClassVar[tuple[Port, ...]] = ()
    outputs: ClassVar[tuple[Port, ...]] = ()
    demonstration: ClassVar[Demonstrate | None] = None  # None: needs no training
    timeout: ClassVar[float] = 60.0  # [s] a RUNNING node is failed after this long

    def __init__(self, training: Training | None = None) -> None:
        self.training = training
        self.status = Status.IDLE
        self.results: dict[str, Any] = {}  # the output values of the last SUCCESS
        self._started = False

    # -- user hooks ------------------------------------------------------------------------
    def train(self, demonstration: Path) -> dict[str, str]:
        """Learn from a demonstration file; return the learned values as text."""
        raise TrainingError(f"{self.name} needs no training")

    def reset(self) -> None:  # noqa: B027  (an optional hook)
        """Prepare for a new run of this node (called on its first tick)."""

    @abc.abstractmethod
    def run(self, tick: Tick) -> Step:
        """One control step: the status, the action for the robot and any outputs."""

    def needs_training(self, inputs: Mapping[str, Any]) -> bool:
        """Whether this instance must be taught before it can run with these inputs."""
        return self.demonstration is not None and self.training is None

    # -- framework -------------------------------------------------------------------------
    @property
    def trained(self) -> bool:
        """Whether this instance holds training data (always true for untrainable ones)."""
        return self.demonstration is None or self.training is not None

    def teach(self, demonstration: Path, workspace: Path, *, key: str) -> Training:
        """Train this instance from ``demonstration``: copy it into ``workspace`` and learn.

        The copy is named after ``key`` (the node's path) and the file's hash, so two instances
        never share or overwrite each other's data, and the program can always be retrained.
        """
        if self.demonstration is None:
            raise TrainingError(f"{self.name} needs no training; nothing to teach")
        source = Path(demonstration)
        if not source.is_file():
            raise TrainingError(f"demonstration {source} does not exist; record one first")
        values = self.train(source)
        digest = sha256(source)
        folder = Path(workspace) / "training"
        folder.mkdir(parents=True, exist_ok=True)
        stored = folder / f"{key.replace('/', '.')}-{digest[:12]}{source.suffix}"
        if not stored.exists():
            tmp = stored.with_name(f".{stored.name}.tmp")
            shutil.copyfile(source, tmp)
            tmp.replace(stored)
        self.training = Training(stored.relative_to(workspace).as_posix(), digest, dict(values))
        log.info("trained %s (%s) from %s", key, self.name, source)
        return self.training

    def start(self) -> None:
        """Mark the node as not yet started, so its next tick calls ``reset``."""
        self._started = False
        self.status = Status.IDLE
        self.results = {}

    def tick(self, tick: Tick) -> Step:
        """Run one step with the bookkeeping: training check, reset, output checks, timeout."""
        if self.needs_training(tick.inputs):
            self.status = Status.NEEDS_DEMONSTRATION
            return Step(Status.NEEDS_DEMONSTRATION)
        try:
            if not self._started:
                self.reset()
                self._started = True
            step = self.run(tick)
        except RepertoireError as exc:
            step = Step(Status.FAILURE, message=str(exc))
        if step.status is Status.RUNNING and tick.elapsed > self.timeout:
            step = Step(Status.FAILURE, message=f"{self.name} did not finish in {self.timeout} s")
        if step.status is Status.SUCCESS:
            missing = [p.name for p in self.outputs if p.name not in step.outputs]
            bad = [
                f"{p.name} is not a {p.type}"
                for p in self.outputs
                if p.name in step.outputs and not PORT_TYPES[p.type].check(step.outputs[p.name])
            ]
            if missing or bad:
                problem = "; ".join([f"no value for output {m}" for m in missing] + bad)
                step = Step(Status.FAILURE, message=f"{self.name}: {problem}")
        self.status = step.status
        if step.status is Status.SUCCESS:
            self.results = dict(step.outputs)
        return step

    @classmethod
    def describe(cls) -> dict[str, Any]:
        """The primitive as the palette shows it: ports, robot, what to demonstrate."""
        demo = cls.demonstration
        return {
            "name": cls.name,
            "doc": (cls.__doc__ or "").strip().splitlines()[0] if cls.__doc__ else "",
            "robot": cls.robot,
            "inputs": [p.describe() for p in cls.inputs],
            "outputs": [p.describe() for p in cls.outputs],
            "trainable": demo is not None,
            "demonstration": None if demo is None else {"kind": demo.kind, "prompt": demo.prompt},
        }
