"""Manipulator demonstrations: what the mobile manipulator logs at every step, and its figures.

    >>> robot = MobileManipulator(task="door", physics_rate=500.0, control_rate=50.0)
    >>> run = Recorder(robot, ManipLog()).record(make_teacher("door"), seed=3,
    ...                                          steps=steps_for(robot, seconds=240.0))
    >>> run.demonstration.write("door.parquet"); run.summary()     # {"door_angle": 1.21, ...}

``ManipLog`` is the step log the generic ``recorder.Recorder`` drives (``recorder.StepLog``)::

    obs_i --> teacher(obs_i) --> ManipAction_i: fused twist, gripper, hand wrench,
      |                                         label_i (behavior), operator_i (spacemouse)
      |                                   |
      +--> row i: t, ee pose and twist, wrench, joints, gripper, task state, cmd_i, label_i
                                      robot.step(action_i) --> obs_{i+1}

The row's columns are ``columns.MANIP``; the diagram executor (``programs.sequencer``) logs its
runs through the same ``ManipLog`` and ``manip_metadata``, so an execution reads like a
demonstration. The run ends when the teacher is ``done`` (its whole sequence performed).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from repertoire.demonstration.columns import MANIP
from repertoire.demonstration.dataset import Demonstration
from repertoire.demonstration.recorder import Recorder, Recording
from repertoire.demonstration.schema import Schema
from repertoire.errors import ParameterError
from repertoire.world.base import describe_source

if TYPE_CHECKING:  # the simulator is only needed to run, not to read the schema
    from repertoire.world.manipulator.observation import ManipAction, ManipObservation
    from repertoire.world.manipulator.robot import MobileManipulator

__all__ = [
    "MANIP",
    "PANELS",
    "SENSORS",
    "ManipLog",
    "ManipRun",
    "Recorder",
    "check_rates",
    "control_rate",
    "label_sequence",
    "label_spans",
    "manip_metadata",
    "physics_rate",
    "plot_channels",
    "steps_for",
]

log = logging.getLogger(__name__)


def _panel(title: str, *groups: str) -> tuple[str, tuple[str, ...]]:
    return title, tuple(n for g in groups for n in MANIP.names(group=g))


#: Channels ``repertoire show`` draws, one panel each: (title, columns).
PANELS: tuple[tuple[str, tuple[str, ...]], ...] = (
    _panel("tool position [m]", "ee.position"),
    _panel("measured twist [m/s, rad/s]", "ee.velocity", "ee.angular"),
    _panel("operator command [m/s, rad/s]", "cmd"),
    _panel("wrist force, tool frame [N]", "wrench.force"),
    _panel("wrist torque, tool frame [N m]", "wrench.torque"),
    _panel("joints [rad]", "joints"),
    _panel("task state", "task", "gripper"),
)

#: What the wrist sensor measures, for the metadata.
SENSORS: dict[str, Any] = {
    "wrist_ft": {
        "frame": "tool",
        "quantity": "wrench the environment exerts on the tool",
        "gravity_compensated": True,
        "columns": MANIP.names(group="wrench.force") + MANIP.names(group="wrench.torque"),
    },
    "twist": {
        "frame": "world",
        "point": "tool point",
        "columns": MANIP.names(group="ee.velocity") + MANIP.names(group="ee.angular"),
    },
    "operator": {"device": "spacemouse", "frame": "world"},
}

UNITS = {"length": "m", "angle": "rad", "time": "s", "force": "N", "torque": "N m"}


@dataclass
class ManipRun(Recording):
    """A finished manipulator recording: its table and the figures a user checks first."""

    seconds: float
    door_angle: float
    handle_angle: float
    wiped: float
    max_force: float
    max_torque: float
    finite: bool
    labels: list[str]

    def figures(self) -> dict[str, Any]:
        """Duration, task state, wrench extremes and the label sequence, rounded."""
        return {
            "steps": self.steps,
            "seconds": round(self.seconds, 3),
            "door_angle": round(self.door_angle, 4),
            "handle_angle": round(self.handle_angle, 4),
            "window_wiped": round(self.wiped, 4),
            "max_force_N": round(self.max_force, 3),
            "max_torque_Nm": round(self.max_torque, 3),
            "wrench_finite": self.finite,
            "labels": self.labels,
        }


#: [Hz] below this the admittance loops (wrist wrench -> twist) chatter on contact
MIN_CONTROL_RATE = 25.0


def check_rates(rate: float, physics: float) -> None:
    """Raise ParameterError unless the controller can hold ``rate`` on ``physics`` steps."""
    if not (math.isfinite(rate) and rate >= MIN_CONTROL_RATE):
        raise ParameterError(
            f"control rate {rate:g} Hz is too slow for the force loops; use "
            f"{MIN_CONTROL_RATE:g} Hz or more (50 Hz is the default)"
        )
    if not (math.isfinite(physics) and physics > 0):
        raise ParameterError(f"physics rate must be a positive number, got {physics:g}")
    if rate > physics:
        raise ParameterError(
            f"control rate {rate:g} Hz is above the physics rate {physics:g} "
            "Hz; lower --rate or raise --physics-rate"
        )
    ratio = physics / rate
    if abs(ratio - round(ratio)) > 1e-6:
        fits = [physics / k for k in range(1, int(physics // MIN_CONTROL_RATE) + 1)]
        nice = [f for f in fits if abs(f - round(f)) < 1e-9] or fits
        near = min(nice, key=lambda f: abs(f - rate))
        raise ParameterError(
            f"control rate {rate:g} Hz does not divide the physics rate "
            f"{physics:g} Hz; pick one that does (e.g. {near:g} Hz)"
        )


def control_rate(robot: Any) -> float:
    """The robot's control rate [Hz] (its control period's inverse)."""
    return float(round(1.0 / float(robot.dt), 9))


def physics_rate(robot: Any) -> float:
    """The robot's physics rate [Hz] (its MuJoCo time step's inverse)."""
    return float(round(1.0 / float(robot.model.opt.timestep), 9))


def steps_for(robot: Any, seconds: float) -> int:
    """The control steps that fill ``seconds`` of the robot's time (at least one)."""
    if not (seconds > 0 and math.isfinite(seconds)):
        raise ParameterError(f"the recording time must be > 0 s, got {seconds}")
    return max(1, math.ceil(seconds / float(robot.dt)))


def label_sequence(labels: np.ndarray | Sequence[str | None]) -> list[str]:
    """The labels with consecutive repeats collapsed: the demonstrated behavior sequence."""
    out: list[str] = []
    for label in labels:
        if not out or out[-1] != label:
            out.append(str(label))
    return out


def label_spans(labels: np.ndarray | Sequence[str | None]) -> list[tuple[str, int, int]]:
    """(label, first row, row after the last) of each run of equal labels."""
    spans: list[tuple[str, int, int]] = []
    for i, label in enumerate(labels):
        if spans and spans[-1][0] == label:
            spans[-1] = (spans[-1][0], spans[-1][1], i + 1)
        else:
            spans.append((str(label), i, i + 1))
    return spans


def manip_metadata(
    robot: MobileManipulator,
    demo: Demonstration,
    *,
    teacher: dict[str, Any],
    behaviors: dict[str, Any],
    fixtures: dict[str, Any],
    **extra: Any,
) -> dict[str, Any]:
    """The metadata of a manipulator table: the one rule for recordings and executions.

    ``teacher`` describes what drove (the scripted person, or the diagram executor),
    ``behaviors`` each behavior used with its parameters, ``fixtures`` the scene's fixtures
    right after the reset (``MobileManipulator.fixtures()``); ``extra`` is added as is. The
    caller adds ``format`` and the provenance.
    """
    return {
        "kind": MANIP.kind,
        "rate": control_rate(robot),
        "physics_rate": physics_rate(robot),
        "robot": getattr(robot, "name", "mobile-manipulator"),
        "task": robot.task,
        "seed": robot.seed,
        "teacher": teacher,
        "labels": label_sequence(demo.column("label")) if len(demo) else [],
        "behaviors": behaviors,
        "fixtures": fixtures,
        "sensors": SENSORS,
        "columns": MANIP.column_docs(),
        "units": UNITS,
        **extra,
    }


class ManipLog:
    """The manipulator step log: tool pose and twist, wrench, joints, task state, command, label.

    ``cmd.*`` is the action's ``operator`` twist (the spacemouse), or the twist sent when the
    command source has no operator. A run ends when the source says it is ``done``. The log
    keeps the scene's fixtures of the run's first observation (``begin``) for the metadata.
    """

    def __init__(self) -> None:
        schema = MANIP
        self._twist = schema.names(group="ee.velocity") + schema.names(group="ee.angular")
        self._wrench = schema.names(group="wrench.force") + schema.names(group="wrench.torque")
        self._groups = {
            key: schema.group(key)
            for key in ("ee.position", "ee.orientation", "cmd", "joints", "base")
        }
        self._task = schema.names(group="task")
        self.fixtures: dict[str, Any] = {}

    @property
    def schema(self) -> Schema:
        """``MANIP``."""
        return MANIP

    def begin(self, robot: MobileManipulator, source: Any, obs: ManipObservation) -> None:
        """Keep the fixtures as the reset placed them (the door still closed)."""
        self.fixtures = robot.fixtures()

    def row(self, obs: ManipObservation, action: ManipAction) -> dict[str, Any]:
        """Row i: the observation at step i, the operator's command and the label of action i."""
        groups = self._groups
        operator = action.operator if action.operator is not None else action.twist
        row: dict[str, Any] = {
            "t": float(obs.t),
            **groups["ee.position"].values(obs.ee_pos),
            **groups["ee.orientation"].values(obs.ee_quat),
            **_spread(self._twist, obs.ee_twist),
            **groups["cmd"].values(operator),
            **_spread(self._wrench, obs.wrench),
            **groups["joints"].values(obs.joints),
            **groups["base"].values(obs.base),
            "gripper": float(obs.gripper),
            "grasped": obs.grasped,
            "label": action.label,
        }
        row.update({name: float(obs.task.get(name, math.nan)) for name in self._task})
        return row

    def done(self, robot: MobileManipulator, source: Any, obs: ManipObservation) -> bool:
        """Whether the teacher has performed its whole sequence (a source without ``done``
        runs for all the steps)."""
        return bool(getattr(source, "done", False))

    def metadata(
        self, robot: MobileManipulator, source: Any, demo: Demonstration
    ) -> dict[str, Any]:
        """``manip_metadata`` with the teacher's description and behaviors."""
        describe = getattr(source, "describe", None)
        behaviors = getattr(source, "behaviors", None)
        return manip_metadata(
            robot,
            demo,
            teacher=describe() if callable(describe) else {"name": describe_source(source)},
            behaviors=behaviors() if callable(behaviors) else {},
            fixtures=self.fixtures,
        )

    def result(
        self, demo: Demonstration, robot: MobileManipulator, source: Any, obs: ManipObservation
    ) -> ManipRun:
        """Final door and window state, the largest wrist force and torque, the labels."""
        finished = self.done(robot, source, obs)
        if not finished:
            labels = demo.column("label")
            log.warning(
                "%s stopped after %.0f s before finishing its sequence (phase %s)",
                describe_source(source),
                len(demo) * float(robot.dt),
                labels[-1] if len(labels) else "-",
            )
        force, torque = wrench_extremes(demo)
        handle = demo.column("handle.angle")
        return ManipRun(
            demonstration=demo,
            steps=len(demo),
            seconds=len(demo) * float(robot.dt),
            door_angle=float(obs.task.get("door.angle", math.nan)),
            handle_angle=float(np.nanmax(np.abs(handle))) if len(handle) else 0.0,
            wiped=float(obs.task.get("window.wiped", math.nan)),
            max_force=force,
            max_torque=torque,
            finite=bool(np.all(np.isfinite(_matrix(demo, self._wrench)))),
            labels=demo.meta["labels"],
            extra={"finished": finished},
        )


def wrench_extremes(demo: Demonstration) -> tuple[float, float]:
    """The largest wrist force [N] and torque [N m] norms of a manipulator table (inf for a
    non-finite reading, 0 for an empty table)."""
    out = []
    for group in ("wrench.force", "wrench.torque"):
        values = _matrix(demo, MANIP.names(group=group))
        norms = np.linalg.norm(np.nan_to_num(values, nan=np.inf), axis=1)
        out.append(float(norms.max()) if len(norms) else 0.0)
    return out[0], out[1]


def _spread(names: Sequence[str], vector: np.ndarray) -> dict[str, float]:
    """A row's entries for ``names`` from a vector of as many parts."""
    values = np.asarray(vector, dtype=float).reshape(-1)
    if len(values) != len(names):
        raise ValueError(f"{len(names)} columns ({', '.join(names)}), got {len(values)} values")
    return {name: float(v) for name, v in zip(names, values, strict=True)}


def _matrix(demo: Demonstration, names: Sequence[str]) -> np.ndarray:
    return (
        np.column_stack([demo.column(n) for n in names]) if len(demo) else np.zeros((0, len(names)))
    )


def plot_channels(demo: Demonstration, out: Any) -> Any:
    """Draw a manipulator demonstration's channels over time with its label bands, atomically."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from repertoire.files import atomic_path

    t = demo.column("t")
    labels = demo.column("label") if demo.has("label") else np.array(["-"] * len(t))
    names = list(dict.fromkeys(str(x) for x in labels))
    colours = plt.get_cmap("tab10")
    colour = {name: colours(k % 10) for k, name in enumerate(names)}
    panels = [(title, [c for c in cols if demo.has(c)]) for title, cols in PANELS]
    panels = [(title, cols) for title, cols in panels if cols]
    fig, axes = plt.subplots(
        len(panels), 1, figsize=(11, 1.9 * len(panels) + 1), sharex=True, squeeze=False
    )
    edges = np.append(t, t[-1] + (t[-1] - t[-2] if len(t) > 1 else 1.0 / demo.rate))
    for ax, (title, cols) in zip(axes[:, 0], panels, strict=True):
        for label, start, stop in label_spans(labels):
            ax.axvspan(edges[start], edges[stop], color=colour[label], alpha=0.15, lw=0)
        prefixes = {col.split(".", 1)[0] for col in cols}
        for col in cols:
            name = col.split(".", 1)[-1] if len(prefixes) == 1 else col
            ax.plot(t, demo.column(col), lw=1.0, label=name)
        ax.set_ylabel(title, fontsize=8, rotation=0, ha="right", va="center")
        ax.legend(fontsize=7, loc="upper left", ncol=6, frameon=False)
        ax.tick_params(labelsize=7)
    handles = [plt.Rectangle((0, 0), 1, 1, color=colour[n], alpha=0.4) for n in names]
    fig.legend(
        handles,
        names,
        loc="upper center",
        bbox_to_anchor=(0.5, 0.975),
        ncol=len(names),
        fontsize=8,
        frameon=False,
    )
    axes[-1, 0].set_xlabel("t [s]")
    title = (
        f"{demo.meta.get('task', '?')} demonstration, seed {demo.meta.get('seed', '?')}: "
        f"{' -> '.join(demo.meta.get('labels', []))}"
    )
    fig.suptitle(title, y=0.995, fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.955))
    with atomic_path(out) as tmp:
        fig.savefig(tmp, dpi=110)
    plt.close(fig)
    return out
