"""Record a run: step any robot under any command source, one demonstration row per step.

    >>> robot = DiffDriveRobot(load_world("two-corridors"))
    >>> run = Recorder(robot, NavLog(navigation_repertoire())).record(
    ...     make_teacher("keep-right"), steps=600, seed=1)
    >>> run.demonstration.write("keep-right.parquet"); run.summary()

    >>> robot = MobileManipulator("door")
    >>> run = Recorder(robot, ManipLog()).record(make_teacher("door"), steps=12000, seed=3)

The loop, the same for every kind of robot::

    reset(seed) --> obs_0 --> log.begin(robot, source, obs_0)

    obs_i --> source(obs_i) --> action_i --> robot.step(action_i) --> obs_{i+1}
      |                            |                                     |
      +------ log.row(obs_i, action_i) --> row i         log.done(robot, source, obs_{i+1})?
                                            |                            | yes, or `steps` rows
                                          Rows (per-column buffers)      v
                                            +--> table + log.metadata --> log.result --> Run

What differs between kinds is the *step log* (``StepLog``): its schema (the columns a row
fills, ``demonstration.schema``), how it turns an observation and an action into a row by
column name, when a run is over, the metadata it writes and the result it returns. The
navigation log is ``record.NavLog``, the manipulator's ``record_manip.ManipLog``.

Rows are appended to per-column buffers that are flushed into Arrow chunks as they fill, so
memory grows with the rows recorded, never with ``steps`` (a run may be asked for 10**9 steps
and stop at the goal after 400).
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, Generic, Protocol, TypeVar

import pyarrow as pa

from repertoire.demonstration.dataset import Demonstration
from repertoire.demonstration.schema import FORMAT, Schema
from repertoire.errors import ParameterError
from repertoire.files import provenance
from repertoire.world.base import CommandSource, Robot

log = logging.getLogger(__name__)

RunT = TypeVar("RunT")
RunT_co = TypeVar("RunT_co", covariant=True)
ObsT_contra = TypeVar("ObsT_contra", contravariant=True)
ActT_contra = TypeVar("ActT_contra", contravariant=True)

#: rows a column buffer holds before it is flushed into an Arrow chunk
CHUNK_ROWS = 4096


class StepLog(Protocol[ObsT_contra, ActT_contra, RunT_co]):
    """What one kind of demonstration logs at every step and how its run ends.

    User hooks (a kind implements them; ``Recorder.record`` calls them in this order):
    ``begin`` after the reset, ``row`` once per step, ``done`` after each step, ``metadata``
    and ``result`` once at the end. A log may keep per-run state (set in ``begin``); ``begin``
    and ``row`` are also what a loop of its own (the diagram executor) calls to log in the same
    format.
    """

    @property
    def schema(self) -> Schema:
        """The bound schema: every column a row holds, in table order."""
        ...

    def begin(self, robot: Any, source: Any, obs: ObsT_contra) -> None:
        """A run starts at ``obs`` (the reset's observation): note what the metadata needs."""
        ...

    def row(self, obs: ObsT_contra, action: ActT_contra) -> Mapping[str, Any]:
        """Row i by column name: the observation at step i and the action sent from it."""
        ...

    def done(self, robot: Any, source: Any, obs: ObsT_contra) -> bool:
        """Whether the run is over after the step that led to ``obs`` (goal reached, ...)."""
        ...

    def metadata(self, robot: Any, source: Any, demo: Demonstration) -> dict[str, Any]:
        """The kind's metadata for the finished table (``kind``, ``rate``, robot, ...)."""
        ...

    def result(self, demo: Demonstration, robot: Any, source: Any, obs: ObsT_contra) -> RunT_co:
        """The finished run: the demonstration and the figures a user checks first."""
        ...


@dataclass
class Recording:
    """What every finished run has: its demonstration, its length, and extra figures.

    Subclasses (``record.Run``, ``record_manip.ManipRun``) add their kind's figures and list
    them, rounded, in ``figures``; ``summary`` appends ``extra``.
    """

    demonstration: Demonstration
    steps: int
    extra: dict[str, Any] = field(default_factory=dict, kw_only=True)

    def figures(self) -> dict[str, Any]:
        """The kind's figures, JSON-ready (a subclass hook)."""
        return {"steps": self.steps}

    def summary(self) -> dict[str, Any]:
        """The run's figures and ``extra`` as one JSON-ready dict."""
        return {**self.figures(), **self.extra}


class Rows:
    """A table being written row by row, by column name, in the order ``schema`` declares.

    >>> rows = Rows(MANIP)
    >>> rows.append(log.row(obs, action)); len(rows)          # 1
    >>> rows.table().column_names == MANIP.names()            # True

    Every row must hold exactly the schema's columns: a missing or unknown name is a bug in the
    step log and raises ``KeyError`` naming it. Each column's values are converted to its Arrow
    type (``Column.to_arrow``) every ``chunk`` rows.
    """

    def __init__(self, schema: Schema, chunk: int = CHUNK_ROWS) -> None:
        if chunk < 1:
            raise ParameterError(f"chunk must be at least 1 row, got {chunk}")
        self.schema = schema
        self.chunk = chunk
        self._columns = schema.columns()
        self._names = [c.name for c in self._columns]
        self._keys = set(self._names)
        self._buffers: dict[str, list[Any]] = {n: [] for n in self._names}
        self._chunks: dict[str, list[pa.Array]] = {n: [] for n in self._names}
        self._flushed = 0

    def __len__(self) -> int:
        return self._flushed + len(self._buffers[self._names[0]]) if self._names else 0

    def append(self, row: Mapping[str, Any]) -> None:
        """Add one row: a value for every column of the schema, by name."""
        if row.keys() != self._keys:
            missing = [n for n in self._names if n not in row]
            unknown = [n for n in row if n not in self._keys]
            raise KeyError(
                f"a {self.schema.kind} row must hold exactly the schema's columns; "
                f"missing: {missing or 'none'}, unknown: {unknown or 'none'}"
            )
        for name in self._names:
            self._buffers[name].append(row[name])
        if len(self._buffers[self._names[0]]) >= self.chunk:
            self._flush()

    def _flush(self) -> None:
        rows = len(self._buffers[self._names[0]]) if self._names else 0
        if not rows:
            return
        for column in self._columns:
            self._chunks[column.name].append(column.to_arrow(self._buffers[column.name]))
            self._buffers[column.name] = []
        self._flushed += rows

    def table(self) -> pa.Table:
        """Everything appended so far as an Arrow table (columns in schema order)."""
        self._flush()
        arrays = []
        for column in self._columns:
            chunks = self._chunks[column.name]
            arrays.append(
                pa.chunked_array(chunks, type=column.dtype) if chunks else column.to_arrow([])
            )
        return pa.Table.from_arrays(arrays, names=self._names)


class Recorder(Generic[RunT]):
    """Steps a robot under a command source and logs every step through a step log.

    Framework method: ``record``. The per-kind hooks are the step log's (``StepLog``).
    """

    def __init__(self, robot: Robot[Any, Any], log: StepLog[Any, Any, RunT]) -> None:
        self.robot = robot
        self.log = log

    def record(
        self,
        source: CommandSource[Any, Any],
        *,
        steps: int,
        seed: int | None = None,
        meta: Mapping[str, Any] | None = None,
        on_step: Callable[[int, int], None] | None = None,
        reset: bool = True,
        **reset_options: Any,
    ) -> RunT:
        """Reset robot and source with ``seed``, then run at most ``steps`` control steps.

        ``reset_options`` go to ``robot.reset`` (the mobile robot's ``start`` pose); ``meta``
        is merged into the metadata last; ``on_step(rows, steps)`` is called after each step.
        ``reset=False`` records from where the robot is now (a person teaching a paused
        program moves the robot from where the program left it); the source is still reset.
        """
        if not (isinstance(steps, int) and steps >= 1):
            raise ParameterError(f"steps must be a whole number >= 1, got {steps!r}")
        robot, step_log = self.robot, self.log
        if reset:
            obs = robot.reset(seed=seed, **reset_options)
        else:  # the manipulator's observation(), the mobile robot's observe()
            now = getattr(robot, "observation", None) or robot.observe  # type: ignore[attr-defined]
            obs = now()
        source.reset(seed)
        step_log.begin(robot, source, obs)
        rows = Rows(step_log.schema)
        for _ in range(steps):
            action = source(obs)
            rows.append(step_log.row(obs, action))
            obs = robot.step(action)
            if on_step is not None:
                on_step(len(rows), steps)
            if step_log.done(robot, source, obs):
                break
        demo = Demonstration(rows.table(), {})
        demo.meta = {
            "format": FORMAT,
            "seed": seed,
            **step_log.metadata(robot, source, demo),
            **provenance(),
            **dict(meta or {}),
        }
        log.debug("recorded %d rows of %s", len(demo), step_log.schema.kind)
        return step_log.result(demo, robot, source, obs)
