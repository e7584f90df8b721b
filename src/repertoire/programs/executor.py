"""Run a program on a robot: tick its nodes, plan for unmet preconditions, pause to be taught.

    >>> run = ProgramRun(Program.read("patrol.xml"), DiffDriveRobot(load_world("office")),
    ...                  database=BehaviorDatabase.read("db.xml"), seed=3)
    >>> run.start()                      # "paused": a MOVE_TO has not been taught yet
    >>> run.request.prompt               # "drive the robot to the place it should go, ..."
    >>> run.train(run.request.node, "drive-to-kitchen.parquet")
    >>> run.resume()                     # "succeeded" (or the next pause)

The executor keeps a stack of frames, one per body being run (the program, a nested behavior,
or a plan it made). Each control step it ticks the current node; a primitive's action goes to
the robot, its outputs onto the frame's blackboard, its status picks the next edge::

    SUCCESS -> the success edge, or the end of the body (the behavior succeeds)
    FAILURE -> a retry (``retries``), the failure edge (recovery), else the behavior fails;
               a failed behavior with effects is *replanned*: the planner looks for another way
               to reach its effects from the current state (without it); else the run stops
               naming the node that failed
    NEEDS_DEMONSTRATION -> the run pauses with a ``TrainingRequest``; ``train`` then ``resume``
               go on from that node

Before a nested behavior runs, its grounded PRECOND is checked against the symbolic state (the
program's STATE, then each behavior's EFFECT as it succeeds); if it does not hold, the planner
chains behaviors from the database that make it hold, and runs them first (the paper's
FETCH_MILK before POUR_MILK).

Every step of this is an event (a dict, JSON-ready): run started/finished, node started,
node finished with status and outputs, training requested, trained, plan made, fault, and
``snapshot`` events shaped like py_trees_js's (``{timestamp, visited_path, behaviours: {id:
{id, status, name, children, data}}}``) for a live view.

A paused run can be saved and resumed in another process (``checkpoint.save_run`` and
``restore_run``); ``frames`` holds the run's stack, ``instances`` finds a node path's primitive
and its training.
"""

from __future__ import annotations

import logging
import math
import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from repertoire.errors import ParameterError
from repertoire.programs.actions import (
    ActionPrimitive,
    Status,
    Step,
    Tick,
    Training,
)
from repertoire.programs.database import Behavior, BehaviorDatabase, Program
from repertoire.programs.frames import Frame, plan_graph
from repertoire.programs.graph import (
    BRANCH,
    FAILURE_EDGE,
    FALSE_EDGE,
    SUCCESS_EDGE,
    TRUE_EDGE,
    Graph,
    Node,
    check,
    split_source,
    walk,
)
from repertoire.programs.instances import RunError, find_primitive, training_for
from repertoire.programs.ports import PORT_TYPES, Port
from repertoire.programs.registry import primitive_class
from repertoire.programs.robots import idle_action, robot_kind
from repertoire.programs.strips import Atom, PlanningError, apply, format_atoms, holds

log = logging.getLogger(__name__)

MAX_SECONDS = 600.0  # [s] of simulated time a run may take by default
MAX_SECONDS_LIMIT = 86_400.0  # [s] the longest run one may ask for: a simulated day
_INSTANT_LIMIT = 100_000  # node transitions without a robot step: a bug, not a program


@dataclass(frozen=True)
class TrainingRequest:
    """What the paused run needs: which node, which primitive, and what to demonstrate."""

    node: str  # the node's path, e.g. "sort/left/arm1"
    primitive: str
    kind: str  # drive | drag-arm | show-object | ...
    prompt: str
    robot: str

    def to_json(self) -> dict[str, Any]:
        return {
            "node": self.node,
            "primitive": self.primitive,
            "kind": self.kind,
            "prompt": self.prompt,
            "robot": self.robot,
        }


class ProgramRun:
    """One run of a program on a robot; see the module docstring."""

    def __init__(
        self,
        program: Program,
        robot: Any,
        *,
        database: BehaviorDatabase | None = None,
        seed: int = 0,
        state: list[Atom] | None = None,
        max_seconds: float = MAX_SECONDS,
        planner: str = "auto",
        on_event: Callable[[dict[str, Any]], None] | None = None,
        snapshots: bool = True,
        prepare: Callable[[Any, Any], Any] | None = None,
    ) -> None:
        self.program = program
        self.prepare = prepare  # (robot, obs) -> obs: sets the scene up after the reset
        self.robot = robot
        self.database = database or BehaviorDatabase()
        self.seed = int(seed)
        self.max_seconds = float(max_seconds)
        if not math.isfinite(self.max_seconds) or not 0 < self.max_seconds <= MAX_SECONDS_LIMIT:
            raise ParameterError(
                f"max_seconds must be in (0, {MAX_SECONDS_LIMIT:g}] seconds", param="max_seconds"
            )
        self.planner = planner
        self.on_event = on_event
        self.snapshots = snapshots
        self.facts: frozenset[Atom] = frozenset(state if state is not None else program.state)
        self.status = "ready"
        self.request: TrainingRequest | None = None
        self.failed_node: str | None = None
        self.failure: str = ""
        self.database_changed = False  # training stored into a planned behavior
        self.events: list[dict[str, Any]] = []
        self.actions: list[Any] = []
        self.frames: list[Frame] = []
        self.instances: dict[str, ActionPrimitive] = {}
        self.statuses: dict[str, str] = {}
        self.visited: list[str] = []
        self.obs: Any = None
        self._stop_requested = False
        self.kind = robot_kind(robot)
        check(program.body, self.database, where=program.name)
        self._check_robot(program.body, "")
        self._rng = np.random.default_rng(self.seed)

    # -- public ----------------------------------------------------------------------------
    def start(self) -> str:
        """Reset the robot and run until the program ends or pauses; returns the status."""
        if self.status != "ready":
            raise RunError(f"this run has already started ({self.status}); make a new one")
        self.obs = self.robot.reset(seed=self.seed)
        if self.prepare is not None:
            self.obs = self.prepare(self.robot, self.obs)
        self.frames = [Frame(self.program.body, "", node=self.program.body.start, started=self.t)]
        self.emit(
            "run_started",
            program=self.program.name,
            robot=self.kind,
            seed=self.seed,
            state=format_atoms(self.facts),
        )
        self.status = "running"
        return self._loop()

    def resume(self) -> str:
        """Go on after a pause (the paused node must have been trained); returns the status."""
        if self.status != "paused":
            raise RunError(f"the run is {self.status}, not paused; nothing to resume")
        assert self.request is not None
        instance = self.instances.get(self.request.node)
        if instance is not None and not instance.trained:
            raise RunError(
                f"node {self.request.node} ({self.request.primitive}) is not trained yet; "
                "train it first"
            )
        self.request = None
        self.status = "running"
        self.emit("run_resumed")
        return self._loop()

    def train(self, node: str, demonstration: str | os.PathLike[str]) -> Training:
        """Teach the primitive at node path ``node`` from a demonstration file."""
        instance = self.instances.get(node) or self.instance_for(node)
        training = instance.teach(Path(demonstration), self.program.workspace, key=node)
        owner = self._planned_owner(node)
        if owner is None:
            self.program.training[node] = training
        else:  # a behavior the planner chose learns for every plan that uses it
            frame, behavior = owner
            behavior.training[node[len(frame.prefix) :]] = training
            self.database_changed = True
        self.emit("trained", node=node, primitive=instance.name, source=training.source)
        return training

    def _planned_owner(self, node: str) -> tuple[Frame, Behavior] | None:
        """The behavior a planner inserted that ``node`` sits in, if any (innermost)."""
        for i in range(len(self.frames) - 1, 0, -1):
            frame = self.frames[i]
            if (
                frame.behavior is not None
                and node.startswith(frame.prefix)
                and self.frames[i - 1].purpose in ("plan", "replan")
            ):
                return frame, frame.behavior
        return None

    @property
    def t(self) -> float:
        return float(getattr(self.obs, "t", 0.0)) if self.obs is not None else 0.0

    def summary(self) -> dict[str, Any]:
        """The run's outcome as the CLI's JSON line."""
        out: dict[str, Any] = {
            "program": self.program.name,
            "status": self.status,
            "t": round(self.t, 3),
            "steps": len(self.actions),
            "state": format_atoms(self.facts),
        }
        if self.request is not None:
            out["request"] = self.request.to_json()
        if self.failed_node is not None:
            out["failed_node"] = self.failed_node
            out["failure"] = self.failure
        return out

    # -- events ----------------------------------------------------------------------------
    def emit(self, event: str, **data: Any) -> None:
        record = {"event": event, "timestamp": round(self.t, 4), **data}
        self.events.append(record)
        if self.on_event is not None:
            self.on_event(record)

    def snapshot(self) -> dict[str, Any]:
        """The program tree now, in py_trees_js's snapshot shape."""
        behaviours: dict[str, dict[str, Any]] = {}
        root_children: list[str] = []

        def add(graph: Graph, prefix: str, into: list[str], depth: int) -> None:
            for node in graph.nodes.values():
                path = f"{prefix}{node.id}"
                entry: dict[str, Any] = {
                    "id": path,
                    "status": self.statuses.get(path, Status.IDLE.value),
                    "name": node.id,
                    "kind": node.kind,
                    "details": node.ref,
                    "children": [],
                    "data": {},
                }
                behaviours[path] = entry
                into.append(path)
                if node.behavior is not None and depth < 16:
                    body = self.database.behaviors.get(node.behavior)
                    if body is not None and body.body is not None:
                        add(body.body, f"{path}/", entry["children"], depth + 1)

        add(self.program.body, "", root_children, 0)
        behaviours["program"] = {
            "id": "program",
            "status": self.status.upper(),
            "name": self.program.name,
            "children": root_children,
            "data": {"state": format_atoms(self.facts)},
        }
        return {
            "timestamp": round(self.t, 4),
            "visited_path": list(self.visited),
            "behaviours": behaviours,
        }

    def _set_status(self, path: str, status: Status) -> None:
        self.statuses[path] = status.value
        if path not in self.visited:
            self.visited.append(path)
        if self.snapshots:
            snap = self.snapshot()
            self.emit("snapshot", visited_path=snap["visited_path"], behaviours=snap["behaviours"])

    # -- the loop --------------------------------------------------------------------------
    def stop(self) -> None:
        """Ask a running run to stop at its next step (from another thread: a browser that went
        away); the robot is sent a zero command and the run ends ``stopped``."""
        self._stop_requested = True

    def _loop(self) -> str:
        instant = 0
        while self.status == "running":
            if self._stop_requested:
                self.send(idle_action(self.robot))
                self.status = "stopped"
                break
            if self.t > self.max_seconds:
                self._fail(
                    self.frames[-1].path if self.frames else "program",
                    f"the run took longer than {self.max_seconds:g} s",
                )
                break
            stepped = self._advance()
            instant = 0 if stepped else instant + 1
            if instant > _INSTANT_LIMIT:
                self._fail(self.frames[-1].path, "the program loops without moving the robot")
        self.emit("run_finished", **self.summary())
        return self.status

    def _advance(self) -> bool:
        """Tick the current node once; True when the robot was stepped."""
        frame = self.frames[-1]
        assert frame.node is not None
        node = frame.graph.nodes[frame.node]
        path = frame.path
        if node.primitive is not None:
            return self._tick_primitive(frame, node, path)
        if node.control == BRANCH:
            value = self._inputs(frame, node, (Port("condition", "Bool"),))
            if value is None:
                return False
            taken = TRUE_EDGE if value["condition"] else FALSE_EDGE
            self.emit("node_finished", node=path, status="SUCCESS", outputs={}, branch=taken)
            self._set_status(path, Status.SUCCESS)
            self._go(frame, frame.graph.successor(node.id, taken))
            return False
        self._enter_behavior(frame, node, path)
        return False

    def _tick_primitive(self, frame: Frame, node: Node, path: str) -> bool:
        instance = self.instances.get(path)
        if instance is None:
            instance = self._instance(path, node, frame)
            self.instances[path] = instance
        cls = type(instance)
        values = self._inputs(frame, node, cls.inputs)
        if values is None:
            return False
        if instance.status is Status.IDLE:
            frame.started = self.t
            self.emit("node_started", node=path, kind="primitive", ref=node.primitive)
            self._set_status(path, Status.RUNNING)
        tick = Tick(
            self.obs,
            self.robot,
            values,
            self.t - frame.started,
            1.0 / self.robot.rate,
            self._rng,
            self.program.workspace,
        )
        step = instance.tick(tick)
        if step.status is Status.NEEDS_DEMONSTRATION:
            demo = cls.demonstration
            assert demo is not None
            who = demo.robot or robot_kind(self.robot)  # None: the robot the program runs on
            self.request = TrainingRequest(path, cls.name, demo.kind, demo.prompt, who)
            self.status = "paused"
            instance.start()
            self._set_status(path, Status.NEEDS_DEMONSTRATION)
            self.emit("training_requested", **self.request.to_json())
            return False
        stepped = False
        if step.action is not None or step.status is Status.RUNNING:
            self.send(step.action if step.action is not None else idle_action(self.robot))
            stepped = True
        if step.status is Status.RUNNING:
            return stepped
        self._finish(frame, node, path, step, instance)
        return stepped

    def send(self, action: Any) -> None:
        """Step the robot with ``action`` and keep it (a saved run replays them)."""
        self.obs = self.robot.step(action)
        self.actions.append(action)

    def _finish(
        self, frame: Frame, node: Node, path: str, step: Step, instance: ActionPrimitive
    ) -> None:
        outputs = {k: _describe(v) for k, v in step.outputs.items()}
        self.emit(
            "node_finished",
            node=path,
            status=step.status.value,
            outputs=outputs,
            **({"message": step.message} if step.message else {}),
        )
        self._set_status(path, step.status)
        instance.start()
        if step.status is Status.SUCCESS:
            for port, value in step.outputs.items():
                frame.values[f"{node.id}.{port}"] = value
            frame.attempts = 0
            self._go(frame, frame.graph.successor(node.id, SUCCESS_EDGE))
        else:
            self._failed(frame, node, path, step.message or f"{node.ref} failed")

    def _failed(self, frame: Frame, node: Node, path: str, message: str) -> None:
        """A node failed: retry it, take its recovery edge, or fail the body it is in."""
        if self.failed_node is None:
            self.failed_node, self.failure = path, message
        if frame.attempts < node.retries:
            frame.attempts += 1
            self.emit("retry", node=path, attempt=frame.attempts, of=node.retries)
            return  # same node again
        frame.attempts = 0
        recovery = frame.graph.successor(node.id, FAILURE_EDGE)
        if recovery is not None:
            self.emit("recovery", node=path, to=f"{frame.prefix}{recovery}")
            self.failed_node, self.failure = None, ""
            self._go(frame, recovery)
            return
        self._end_frame(Status.FAILURE)

    def _go(self, frame: Frame, target: str | None) -> None:
        if target is None:
            self._end_frame(Status.SUCCESS)
            return
        frame.node = target
        frame.attempts = 0
        frame.started = self.t

    def _end_frame(self, status: Status) -> None:
        """The current body ended with ``status``: hand it to the node that ran it."""
        done = self.frames.pop()
        if not self.frames:
            if status is Status.SUCCESS:
                self.status = "succeeded"
            else:
                self._stop()
            return
        parent = self.frames[-1]
        assert parent.node is not None
        node = parent.graph.nodes[parent.node]
        path = parent.path
        if done.purpose == "plan":  # preconditions planned for: now run the behavior itself
            if status is Status.SUCCESS:
                self.emit("plan_done", node=path)
                return
            self._failed(parent, node, path, f"the plan for {node.behavior}'s preconditions failed")
            return
        behavior = done.behavior
        if status is Status.SUCCESS:
            if done.purpose == "body" and behavior is not None:
                _, effect = behavior.signature.grounded(node.args)
                self.facts = apply(self.facts, effect)
            for port in done.graph.outputs:
                if port.source is not None and port.source in done.values:
                    parent.values[f"{node.id}.{port.name}"] = done.values[port.source]
            self.emit(
                "node_finished",
                node=path,
                status="SUCCESS",
                outputs={},
                **({"replanned": True} if done.purpose == "replan" else {}),
                state=format_atoms(self.facts),
            )
            self._set_status(path, Status.SUCCESS)
            parent.attempts = 0
            self._go(parent, parent.graph.successor(node.id, SUCCESS_EDGE))
            return
        self.emit("node_finished", node=path, status="FAILURE", outputs={})
        self._set_status(path, Status.FAILURE)
        if frame_has_recovery(parent, node) or parent.attempts < node.retries:
            self._failed(parent, node, path, self.failure or f"{node.behavior} failed")
            return
        if (
            done.purpose == "body"
            and behavior is not None
            and behavior.signature.effect
            and node.id not in parent.replanned
        ):
            parent.replanned.add(node.id)
            _, effect = behavior.signature.grounded(node.args)
            if self._push_plan(
                parent, node, path, list(effect), exclude=behavior.name, purpose="replan"
            ):
                return
        self._failed(parent, node, path, self.failure or f"{node.behavior} failed")

    def _stop(self) -> None:
        self.status = "failed"
        where = self.failed_node or "program"
        self.emit("fault", node=where, message=self.failure or "the program failed")

    def _fail(self, path: str, message: str) -> None:
        self.failed_node, self.failure = path, message
        self.status = "failed"
        self.emit("fault", node=path, message=message)

    # -- behaviors and planning ------------------------------------------------------------
    def _enter_behavior(self, frame: Frame, node: Node, path: str) -> None:
        assert node.behavior is not None
        behavior = self.database.get(node.behavior)
        try:
            precond, _ = behavior.signature.grounded(node.args)
        except PlanningError as exc:
            self._fail(path, str(exc))
            return
        missing = holds(self.facts, precond)
        self.emit(
            "node_started", node=path, kind="behavior", ref=node.behavior, args=list(node.args)
        )
        self._set_status(path, Status.RUNNING)
        if missing:
            if node.id in frame.planned:
                self._failed(
                    frame,
                    node,
                    path,
                    f"{node.behavior}'s preconditions {format_atoms(missing)} still do not hold",
                )
                return
            frame.planned.add(node.id)
            if self._push_plan(frame, node, path, list(precond), exclude=None, purpose="plan"):
                return
            self._failed(frame, node, path, self.failure)
            return
        frame.planned.discard(node.id)
        if behavior.body is None:
            self._failed(
                frame,
                node,
                path,
                f"behavior {behavior.name} has no body yet; wire one from primitives",
            )
            return
        values = self._inputs(frame, node, tuple(p.as_port() for p in behavior.body.inputs))
        if values is None:
            return
        try:
            self._check_robot(behavior.body, f"{path}/")
        except RunError as exc:
            self._fail(path, str(exc))
            return
        self.frames.append(
            Frame(behavior.body, f"{path}/", behavior, values, behavior.body.start, started=self.t)
        )

    def _push_plan(
        self,
        frame: Frame,
        node: Node,
        path: str,
        goal: list[Atom],
        *,
        exclude: str | None,
        purpose: str,
    ) -> bool:
        """Plan from the current state to ``goal`` and push the plan as a frame; False if none."""
        from repertoire.programs.planner import problem_from_facts, solve

        domain = self.database.domain()
        if exclude is not None:
            domain.actions = [a for a in domain.actions if a.name != exclude]
        try:
            problem = problem_from_facts(domain, self.facts, goal)
            result = solve(problem, planner=self.planner)
        except PlanningError as exc:
            self.failed_node, self.failure = path, f"no plan for {node.behavior}: {exc}"
            self.emit("fault", node=path, message=self.failure)
            return False
        steps = [(self.database.by_signature_name(s[0]).name, tuple(s[1:])) for s in result.steps]
        self.emit(
            "plan",
            node=path,
            purpose=purpose,
            goal=format_atoms(goal),
            plan=[list(s) for s in result.steps],
            valid=result.valid,
            planner=result.planner,
            seconds=round(result.seconds, 4),
        )
        if not result.valid:
            self.failed_node, self.failure = path, "the planner's plan did not validate"
            return False
        if not steps:
            return purpose != "replan"
        graph = plan_graph(steps)
        self.frames.append(
            Frame(
                graph,
                f"{path}@{purpose}/",
                None,
                {},
                graph.start,
                started=self.t,
                plan=steps,
                purpose="plan" if purpose == "plan" else "replan",
            )
        )
        return True

    # -- nodes' data -----------------------------------------------------------------------
    def _inputs(self, frame: Frame, node: Node, ports: tuple[Port, ...]) -> dict[str, Any] | None:
        """The node's input values; a missing wired value fails the node (None returned)."""
        values: dict[str, Any] = {}
        for port in ports:
            given = node.inputs.get(port.name)
            if given is not None and given.source is not None:
                src_node, src_port = split_source(given.source)
                if src_node == "$":
                    if src_port in frame.inputs and frame.inputs[src_port] is not None:
                        values[port.name] = frame.inputs[src_port]
                    continue
                if given.source not in frame.values:
                    self._failed(
                        frame,
                        node,
                        frame.path,
                        f"{given.source} has no value: {src_node} did not succeed before {node.id}",
                    )
                    return None
                values[port.name] = frame.values[given.source]
            elif given is not None and given.value is not None:
                values[port.name] = PORT_TYPES[port.type].parse(given.value)
            elif port.default is not None:
                values[port.name] = PORT_TYPES[port.type].parse(port.default)
        return values

    def _instance(self, path: str, node: Node, frame: Frame) -> ActionPrimitive:
        assert node.primitive is not None
        return primitive_class(node.primitive)(training_for(self.program, path, self.frames))

    def instance_for(self, path: str) -> ActionPrimitive:
        """The primitive at node path ``path`` (for training before, during or after a run)."""
        if self.frames and path.startswith(self.frames[-1].prefix):
            frame = self.frames[-1]
            node = frame.graph.nodes.get(path[len(frame.prefix) :])
            if node is not None and node.primitive is not None:
                return self._instance(path, node, frame)
        return find_primitive(self.program, self.database, path)

    def _check_robot(self, graph: Graph, prefix: str) -> None:
        def visit(path: str, node: Node) -> None:
            if node.primitive is None:
                return
            needed = primitive_class(node.primitive).robot
            if needed is not None and needed != self.kind:
                hint = "--task door|window" if needed == "manipulator" else "--world NAME"
                raise RunError(
                    f"node {prefix}{path} ({node.primitive}) needs the {needed} robot, but the "
                    f"program runs on the {self.kind}; run it with {hint}"
                )

        walk(graph, self.database, visit)


def frame_has_recovery(frame: Frame, node: Node) -> bool:
    return frame.graph.successor(node.id, FAILURE_EDGE) is not None


def _describe(value: Any) -> Any:
    """An output value as an event shows it: rounded numbers, text forms, array shapes."""
    from repertoire.programs.ports import Place, Pose

    if isinstance(value, bool | np.bool_ | str):
        return value if isinstance(value, str) else bool(value)
    if isinstance(value, int | float):
        return round(float(value), 4)
    if isinstance(value, Place):
        text = f"{value.x:.3f},{value.y:.3f},{value.theta:.3f}"
        return f"{value.name}:{text}" if value.name else text
    if isinstance(value, Pose):
        return ",".join(f"{v:.4f}" for v in (*value.position, *value.quaternion))
    if isinstance(value, np.ndarray):
        return {"array": list(value.shape), "dtype": str(value.dtype)}
    return type(value).__name__
