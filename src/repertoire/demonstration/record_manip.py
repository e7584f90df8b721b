"""Record a mobile-manipulator demonstration: a demonstrator teleoperates, every channel is logged.

    >>> robot = MobileManipulator(task="door", physics_rate=500.0, control_rate=50.0)
    >>> run = ManipRecorder(robot).record(make_demonstrator("door", seed=3), seed=3)
    >>> run.demonstration.write("door.parquet"); run.summary()     # {"door_angle": 1.21, ...}

The loop, one row per control step::

    obs_i --> demonstrator(obs_i) --> label_i (behavior), cmd_i (operator twist),
      |                               hand wrench, gripper
      |                                   |
      |       robot.apply_hand_force(hand) | fuse(behavior_i, cmd_i, obs_i) --> twist_i
      |                                   v
      +--> row i: t, ee pose and twist, wrench, joints, gripper, task state, cmd_i, label_i
                                      robot.step(twist_i, gripper_i) --> obs_{i+1}

The columns are declared once in ``MANIP_COLUMNS`` (name -> (Arrow type, unit, meaning)); the
table, the documentation check in the tests and ``repertoire show`` all read that declaration.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import pyarrow as pa

from repertoire.behaviors.constraints import fuse
from repertoire.demonstration.dataset import Demonstration
from repertoire.errors import ParameterError
from repertoire.files import provenance

if TYPE_CHECKING:  # the simulator is only needed to run, not to read the schema
    from repertoire.demonstration.demonstrators import Demonstrator
    from repertoire.world.manipulator.robot import MobileManipulator

log = logging.getLogger(__name__)

KIND = "manip"
_F64 = pa.float64()

#: Every column of a manipulator demonstration: name -> (Arrow type, unit, meaning).
MANIP_COLUMNS: dict[str, tuple[pa.DataType, str, str]] = {
    "t": (_F64, "s", "time since the start of the run"),
    **{f"ee.{a}": (_F64, "m", f"tool point {a} in the world frame") for a in "xyz"},
    **{f"ee.q{a}": (_F64, "1", f"tool orientation quaternion {a} (world <- tool, w first)")
       for a in "wxyz"},
    **{f"ee.v{a}": (_F64, "m/s", f"measured tool velocity along world {a}") for a in "xyz"},
    **{f"ee.w{a}": (_F64, "rad/s", f"measured tool angular velocity about world {a}")
       for a in "xyz"},
    **{f"cmd.v{a}": (_F64, "m/s", f"operator command: velocity along world {a}") for a in "xyz"},
    **{f"cmd.w{a}": (_F64, "rad/s", f"operator command: angular velocity about world {a}")
       for a in "xyz"},
    **{f"wrench.f{a}": (_F64, "N", f"wrist force along tool {a}, on the tool") for a in "xyz"},
    **{f"wrench.t{a}": (_F64, "N m", f"wrist torque about tool {a}, on the tool") for a in "xyz"},
    **{f"joint.{k}": (_F64, "rad", f"arm joint {k} position") for k in range(6)},
    "base.x": (_F64, "m", "mobile base x in the world frame"),
    "base.y": (_F64, "m", "mobile base y in the world frame"),
    "base.yaw": (_F64, "rad", "mobile base heading"),
    "gripper": (_F64, "1", "gripper opening, 1 open, 0 closed"),
    "grasped": (pa.string(), "", "name of the grasped object, null when nothing is held"),
    "label": (pa.string(), "", "the behavior being demonstrated (the operator's selection)"),
    "door.angle": (_F64, "rad", "door leaf angle from closed"),
    "handle.angle": (_F64, "rad", "door handle angle from rest"),
    "window.wiped": (_F64, "1", "fraction of the window's wipe region wiped so far"),
}

#: Channels ``repertoire show`` draws, one panel each: (title, columns).
PANELS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("tool position [m]", ("ee.x", "ee.y", "ee.z")),
    ("measured twist [m/s, rad/s]", ("ee.vx", "ee.vy", "ee.vz", "ee.wx", "ee.wy", "ee.wz")),
    ("operator command [m/s, rad/s]",
     ("cmd.vx", "cmd.vy", "cmd.vz", "cmd.wx", "cmd.wy", "cmd.wz")),
    ("wrist force, tool frame [N]", ("wrench.fx", "wrench.fy", "wrench.fz")),
    ("wrist torque, tool frame [N m]", ("wrench.tx", "wrench.ty", "wrench.tz")),
    ("joints [rad]", tuple(f"joint.{k}" for k in range(6))),
    ("task state", ("door.angle", "handle.angle", "window.wiped", "gripper")),
)

#: What the wrist sensor measures, for the metadata.
SENSORS: dict[str, Any] = {
    "wrist_ft": {"frame": "tool", "quantity": "wrench the environment exerts on the tool",
                 "gravity_compensated": True, "columns": [f"wrench.{a}" for a in
                                                          ("fx", "fy", "fz", "tx", "ty", "tz")]},
    "twist": {"frame": "world", "point": "tool point", "columns": [
        f"ee.{a}" for a in ("vx", "vy", "vz", "wx", "wy", "wz")]},
    "operator": {"device": "spacemouse", "frame": "world"},
}


@dataclass
class ManipRun:
    """A finished manipulator recording: its table and the figures a user checks first."""

    demonstration: Demonstration
    steps: int
    seconds: float
    door_angle: float
    handle_angle: float
    wiped: float
    max_force: float
    max_torque: float
    finite: bool
    labels: list[str]
    extra: dict[str, Any] = field(default_factory=dict)

    def summary(self) -> dict[str, Any]:
        """The run's figures as a JSON-ready dict."""
        return {
            "steps": self.steps, "seconds": round(self.seconds, 3),
            "door_angle": round(self.door_angle, 4), "handle_angle": round(self.handle_angle, 4),
            "window_wiped": round(self.wiped, 4), "max_force_N": round(self.max_force, 3),
            "max_torque_Nm": round(self.max_torque, 3), "wrench_finite": self.finite,
            "labels": self.labels, **self.extra,
        }


#: [Hz] below this the admittance loops (wrist wrench -> twist) chatter on contact
MIN_CONTROL_RATE = 25.0


def check_rates(rate: float, physics: float) -> None:
    """Raise ParameterError unless the controller can hold ``rate`` on ``physics`` steps."""
    if not (math.isfinite(rate) and rate >= MIN_CONTROL_RATE):
        raise ParameterError(f"control rate {rate:g} Hz is too slow for the force loops; use "
                             f"{MIN_CONTROL_RATE:g} Hz or more (50 Hz is the default)")
    if not (math.isfinite(physics) and physics > 0):
        raise ParameterError(f"physics rate must be a positive number, got {physics:g}")
    if rate > physics:
        raise ParameterError(f"control rate {rate:g} Hz is above the physics rate {physics:g} "
                             "Hz; lower --rate or raise --physics-rate")
    ratio = physics / rate
    if abs(ratio - round(ratio)) > 1e-6:
        fits = [physics / k for k in range(1, int(physics // MIN_CONTROL_RATE) + 1)]
        nice = [f for f in fits if abs(f - round(f)) < 1e-9] or fits
        near = min(nice, key=lambda f: abs(f - rate))
        raise ParameterError(f"control rate {rate:g} Hz does not divide the physics rate "
                             f"{physics:g} Hz; pick one that does (e.g. {near:g} Hz)")


def control_rate(robot: Any) -> float:
    """The robot's control rate [Hz] (its control period's inverse)."""
    return float(round(1.0 / float(robot.dt), 9))


def physics_rate(robot: Any) -> float:
    """The robot's physics rate [Hz] (its MuJoCo time step's inverse)."""
    return float(round(1.0 / float(robot.model.opt.timestep), 9))


def label_sequence(labels: np.ndarray | list[str]) -> list[str]:
    """The labels with consecutive repeats collapsed: the demonstrated behavior sequence."""
    out: list[str] = []
    for label in labels:
        if not out or out[-1] != label:
            out.append(str(label))
    return out


def label_spans(labels: np.ndarray | list[str]) -> list[tuple[str, int, int]]:
    """(label, first row, row after the last) of each run of equal labels."""
    spans: list[tuple[str, int, int]] = []
    for i, label in enumerate(labels):
        if spans and spans[-1][0] == label:
            spans[-1] = (spans[-1][0], spans[-1][1], i + 1)
        else:
            spans.append((str(label), i, i + 1))
    return spans


def manip_columns(floats: np.ndarray, grasped: list[str | None],
                  labels: list[str]) -> dict[str, Any]:
    """The MANIP_COLUMNS of a table from logged rows: ``floats`` (T, 39) in column order with
    the task state last, the held object and the label per row."""
    task_names = ("door.angle", "handle.angle", "window.wiped")
    names = [c for c in MANIP_COLUMNS if c not in ("grasped", "label", *task_names)]
    columns: dict[str, Any] = {name: floats[:, k] for k, name in enumerate(names)}
    columns["grasped"] = pa.array(grasped, type=pa.string())
    columns["label"] = pa.array(labels, type=pa.string())
    for k, name in enumerate(task_names):
        columns[name] = floats[:, len(names) + k]
    return {name: columns[name] for name in MANIP_COLUMNS}


class ManipRecorder:
    """Steps a mobile manipulator under a demonstrator and logs each control step as a row."""

    def __init__(self, robot: MobileManipulator, max_seconds: float = 240.0) -> None:
        if not (max_seconds > 0 and math.isfinite(max_seconds)):
            raise ParameterError(f"max_seconds must be > 0, got {max_seconds}")
        self.robot = robot
        self.max_seconds = max_seconds

    def record(self, demonstrator: Demonstrator, *, seed: int = 0,
               meta: dict[str, Any] | None = None,
               on_step: Callable[[int, int], None] | None = None) -> ManipRun:
        """Run the demonstrator until it is done (or ``max_seconds``) and log every step."""
        robot = self.robot
        obs = robot.reset(seed)
        demonstrator.reset(robot, obs, seed)
        dt = float(robot.dt)
        limit = math.ceil(self.max_seconds / dt)
        floats = np.zeros((limit, 41))
        grasped: list[str | None] = []
        labels: list[str] = []
        n = 0
        for i in range(limit):
            act = demonstrator.act(obs)
            twist = fuse(act.behavior, act.operator, obs)
            self._log_row(floats[i], obs, act.operator)
            grasped.append(obs.grasped)
            labels.append(act.behavior.name)
            n = i + 1
            robot.apply_hand_force(act.hand_force, act.hand_torque)
            obs = robot.step(twist, gripper=act.gripper)
            if on_step is not None:
                on_step(n, limit)
            if demonstrator.done:
                break
        if not demonstrator.done:
            log.warning("%s stopped after %.0f s before finishing its sequence (phase %s)",
                        demonstrator.name, self.max_seconds, labels[-1] if labels else "-")
        return self._finish(floats[:n], grasped, labels, demonstrator, seed, meta, obs)

    @staticmethod
    def _log_row(row: np.ndarray, obs: Any, operator: np.ndarray) -> None:
        """Fill one row of float channels in ``MANIP_COLUMNS`` order (strings apart)."""
        row[0] = obs.t
        row[1:4] = obs.ee_pos
        row[4:8] = obs.ee_quat
        row[8:14] = obs.ee_twist
        row[14:20] = operator
        row[20:26] = obs.wrench
        row[26:32] = obs.joints
        row[32:35] = obs.base
        row[35] = obs.gripper
        task = obs.task
        row[36] = task.get("door.angle", np.nan)
        row[37] = task.get("handle.angle", np.nan)
        row[38] = task.get("window.wiped", np.nan)

    def _finish(self, floats: np.ndarray, grasped: list[str | None], labels: list[str],
                demonstrator: Demonstrator, seed: int, meta: dict[str, Any] | None,
                final: Any) -> ManipRun:
        """Build the table and metadata from the logged rows."""
        columns = manip_columns(floats, grasped, labels)
        robot = self.robot
        sequence = label_sequence(labels)
        metadata = {
            "kind": KIND,
            "rate": control_rate(robot),
            "physics_rate": physics_rate(robot),
            "robot": getattr(robot, "name", "mobile-manipulator"),
            "task": robot.task,
            "seed": seed,
            "demonstrator": demonstrator.describe(),
            "labels": sequence,
            "behaviors": demonstrator.behaviors(),
            "sensors": SENSORS,
            "columns": {name: {"unit": unit, "meaning": meaning}
                        for name, (_, unit, meaning) in MANIP_COLUMNS.items()},
            "units": {"length": "m", "angle": "rad", "time": "s", "force": "N",
                      "torque": "N m"},
            **provenance(),
            **(meta or {}),
        }
        demo = Demonstration.from_columns(columns, metadata)
        wrench = floats[:, 20:26]
        finite = bool(np.all(np.isfinite(wrench)))
        forces = np.linalg.norm(np.nan_to_num(wrench[:, :3], nan=np.inf), axis=1)
        torques = np.linalg.norm(np.nan_to_num(wrench[:, 3:], nan=np.inf), axis=1)
        task = final.task
        return ManipRun(
            demonstration=demo, steps=len(labels), seconds=len(labels) * float(robot.dt),
            door_angle=float(task.get("door.angle", float("nan"))),
            handle_angle=float(np.nanmax(np.abs(floats[:, 37]))) if len(floats) else 0.0,
            wiped=float(task.get("window.wiped", float("nan"))),
            max_force=float(forces.max()) if len(forces) else 0.0,
            max_torque=float(torques.max()) if len(torques) else 0.0,
            finite=finite, labels=sequence,
            extra={"finished": bool(demonstrator.done)},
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
    fig, axes = plt.subplots(len(panels), 1, figsize=(11, 1.9 * len(panels) + 1), sharex=True,
                             squeeze=False)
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
    fig.legend(handles, names, loc="upper center", bbox_to_anchor=(0.5, 0.975),
               ncol=len(names), fontsize=8, frameon=False)
    axes[-1, 0].set_xlabel("t [s]")
    title = (f"{demo.meta.get('task', '?')} demonstration, seed {demo.meta.get('seed', '?')}: "
             f"{' -> '.join(demo.meta.get('labels', []))}")
    fig.suptitle(title, y=0.995, fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.955))
    with atomic_path(out) as tmp:
        fig.savefig(tmp, dpi=110)
    plt.close(fig)
    return out
