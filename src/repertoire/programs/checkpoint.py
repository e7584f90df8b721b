"""Save a paused run and rebuild it in another process.

A paused run is stored as its frames, the blackboard values (literal port types in their text
form, camera pictures as PNG and object models as their model file, both inline in base64),
the symbolic state, the training request and the actions sent so far. ``restore_run``
resets a fresh robot with the run's seed and replays those actions, which reproduces the
simulator's state exactly (both simulators are deterministic for a seed and an action
sequence), then goes on from the paused node. A program edited since (its body's hash differs)
is refused rather than resumed wrongly.
"""

from __future__ import annotations

import base64
import hashlib
from collections.abc import Callable
from typing import Any

import numpy as np

from repertoire.programs.database import BehaviorDatabase, Program, graph_element
from repertoire.programs.executor import ProgramRun, TrainingRequest
from repertoire.programs.frames import Frame, plan_graph
from repertoire.programs.instances import RunError
from repertoire.programs.ports import PORT_TYPES
from repertoire.programs.strips import format_atoms, parse_atoms
from repertoire.programs.xml_io import to_xml
from repertoire.validation import shown


def save_run(run: ProgramRun) -> dict[str, Any]:
    """The paused run as JSON-ready data (see the module docstring)."""
    if run.status != "paused":
        raise RunError(f"only a paused run can be saved (this one is {run.status})")
    frames = []
    for f in run.frames:
        frames.append(
            {
                "prefix": f.prefix,
                "behavior": f.behavior.name if f.behavior is not None else None,
                "inputs": {k: _store(v, k) for k, v in f.inputs.items()},
                "node": f.node,
                "attempts": f.attempts,
                "values": {k: _store(v, k) for k, v in f.values.items()},
                "started": f.started,
                "planned": sorted(f.planned),
                "replanned": sorted(f.replanned),
                "plan": [[n, list(a)] for n, a in f.plan] if f.plan is not None else None,
                "purpose": f.purpose,
            }
        )
    return {
        "program": run.program.name,
        "body": body_digest(run.program),
        "seed": run.seed,
        "kind": run.kind,
        "facts": format_atoms(run.facts),
        "frames": frames,
        "actions": [_action_row(a) for a in run.actions],
        "statuses": run.statuses,
        "request": run.request.to_json() if run.request else None,
        "planner": run.planner,
        "max_seconds": run.max_seconds,
    }


def restore_run(
    data: dict[str, Any],
    program: Program,
    robot: Any,
    *,
    database: BehaviorDatabase | None = None,
    on_event: Callable[[dict[str, Any]], None] | None = None,
    snapshots: bool = True,
) -> ProgramRun:
    """A paused run rebuilt from ``save_run`` data: the robot is replayed to its state.

    Data that is not a saved run (a missing key, a value of the wrong type) is a one-line
    RunError; the JSON itself was read through ``repertoire.validation`` (program_api).
    """

    try:
        run = ProgramRun(
            program,
            robot,
            database=database,
            seed=int(data["seed"]),
            state=parse_atoms(str(data["facts"])),
            max_seconds=float(data["max_seconds"]),
            planner=str(data["planner"]),
            on_event=on_event,
            snapshots=snapshots,
        )
        if data["body"] != body_digest(program):
            raise RunError(
                f"{program.name} was edited since its run paused; start it again (--restart)"
            )
        if data["kind"] != run.kind:
            raise RunError(f"the paused run was on the {data['kind']}, not the {run.kind}")
        run.obs = robot.reset(seed=run.seed)
        for row in data["actions"]:
            run.send(_action_from_row(row, run.kind))
        db = run.database
        for f in data["frames"]:
            behavior = db.get(f["behavior"]) if f["behavior"] else None
            if f["plan"] is not None:
                graph = plan_graph([(n, tuple(a)) for n, a in f["plan"]])
            elif behavior is not None and behavior.body is not None:
                graph = behavior.body
            else:
                graph = program.body
            frame = Frame(
                graph,
                f["prefix"],
                behavior,
                {k: _load(v) for k, v in f["inputs"].items()},
                f["node"],
                int(f["attempts"]),
                {k: _load(v) for k, v in f["values"].items()},
                float(f["started"]),
                set(f["planned"]),
                set(f["replanned"]),
                [(n, tuple(a)) for n, a in f["plan"]] if f["plan"] is not None else None,
                f["purpose"],
            )
            if frame.node not in graph.nodes:
                raise RunError("the program changed since the run paused; start it again")
            run.frames.append(frame)
        run.statuses = dict(data["statuses"])
        request = data["request"]
        run.request = TrainingRequest(**request) if request else None
    except (KeyError, TypeError, ValueError, IndexError, AttributeError, OverflowError) as exc:
        raise RunError(
            f"the saved run is not readable ({type(exc).__name__}: {shown(str(exc))}); "
            "start again (--restart)"
        ) from None
    run.status = "paused"
    if run.request is not None:
        run.instances[run.request.node] = run.instance_for(run.request.node)
    return run


def body_digest(program: Program) -> str:
    """A hash of the program's body (not its training): whether a paused run still fits it."""
    return hashlib.sha256(to_xml(graph_element(program.body)).encode()).hexdigest()


def _store(value: Any, key: str) -> dict[str, str]:
    for type_name in ("Place", "Pose", "Bool", "Number", "Text"):
        port_type = PORT_TYPES[type_name]
        if port_type.check(value):
            return {"type": type_name, "text": port_type.format(value)}
    if PORT_TYPES["Image"].check(value):  # a camera picture: PNG, inline
        import cv2

        ok, png = cv2.imencode(".png", cv2.cvtColor(value, cv2.COLOR_RGB2BGR))
        if ok:
            return {"type": "Image", "png": base64.b64encode(png.tobytes()).decode("ascii")}
    if type(value).__name__ == "ObjectModel":  # a learnt object: its model file, inline
        from repertoire.vision.model_file import model_bytes

        return {"type": "ObjectModel", "model": base64.b64encode(model_bytes(value)).decode()}
    raise RunError(
        f"{key} holds a {type(value).__name__}, which a saved run cannot keep; resume this run "
        "in the same process (the API's ProgramRun.train and resume)"
    )


def _load(stored: dict[str, str]) -> Any:
    if stored["type"] == "Image":
        import cv2

        png = np.frombuffer(base64.b64decode(stored["png"]), np.uint8)
        bgr = cv2.imdecode(png, cv2.IMREAD_COLOR)
        if bgr is None:
            raise RunError("a saved run holds a damaged picture; run the program again")
        return cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)
    if stored["type"] == "ObjectModel":
        from repertoire.vision.model_file import load_model

        return load_model("saved run", base64.b64decode(stored["model"]))
    return PORT_TYPES[stored["type"]].parse(stored["text"])


def _action_row(action: Any) -> list[float | None]:
    if hasattr(action, "twist"):
        hand = action.hand_force
        head = getattr(action, "head", None)
        base = getattr(action, "base", None)
        return [
            *map(float, action.twist),
            None if action.gripper is None else float(action.gripper),
            *(map(float, hand) if hand is not None else [None] * 6),
            *(map(float, head) if head is not None else [None] * 2),
            *(map(float, base) if base is not None else [None] * 3),
        ]
    v, omega = action
    return [float(v), float(omega)]


def _action_from_row(row: list[Any], kind: str) -> Any:
    if kind == "mobile":
        from repertoire.world.observation import Command

        return Command(float(row[0]), float(row[1]))
    from repertoire.world.manipulator.observation import ManipAction

    hand = None if row[7] is None else np.asarray(row[7:13], dtype=float)
    extra: dict[str, Any] = {}
    if len(row) >= 18:  # runs saved before the pan-tilt head and base commands have 13
        if row[13] is not None:
            extra["head"] = (float(row[13]), float(row[14]))
        if row[15] is not None:
            extra["base"] = np.asarray(row[15:18], dtype=float)
    return ManipAction(
        twist=np.asarray(row[:6], dtype=float),
        gripper=None if row[6] is None else float(row[6]),
        hand_force=hand,
        **extra,
    )
