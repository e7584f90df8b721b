"""Which primitive instance sits at a node path, and whose training it runs with.

Training belongs to node instances, named by their path from the program's root (``left/arm``
and ``right/arm`` are two instances of one behavior's MOVE_ARM). An instance runs with the
program's record for its path, else with the record of a trained behavior it sits in (one stored
with its training, like PICK_UP.MILK).
"""

from __future__ import annotations

import os
from pathlib import Path

from repertoire.errors import RepertoireError
from repertoire.programs.actions import ActionPrimitive, Training
from repertoire.programs.database import BehaviorDatabase, Program
from repertoire.programs.frames import Frame
from repertoire.programs.graph import Node, walk
from repertoire.programs.ports import did_you_mean
from repertoire.programs.registry import primitive_class


class RunError(RepertoireError):
    """A run cannot start, resume or be trained as asked (wrong robot, unknown node, ...)."""


def training_for(program: Program, path: str, frames: list[Frame]) -> Training | None:
    """An instance's training: the program's record for its path, else the record of a
    trained behavior it sits in (one stored with its training, like PICK_UP.MILK)."""
    if path in program.training:
        return program.training[path]
    for frame in reversed(frames):
        if frame.behavior is not None and path.startswith(frame.prefix):
            found = frame.behavior.training.get(path[len(frame.prefix) :])
            if found is not None:
                return found
    return None


def node_paths(program: Program, database: BehaviorDatabase) -> list[str]:
    """Every node's path in the program, nested behaviors' nodes included."""
    found: list[str] = []

    def visit(path: str, node: Node) -> None:
        found.append(path)

    walk(program.body, database, visit)
    return found


def find_primitive(program: Program, database: BehaviorDatabase, path: str) -> ActionPrimitive:
    """A fresh instance of the primitive at node path ``path`` ("pp1/arm"), with its training."""
    frames = [Frame(program.body, "")]
    parts = path.split("/")
    node = None
    for depth, part in enumerate(parts):
        node = frames[-1].graph.nodes.get(part)
        if node is None:
            hint = did_you_mean(path, node_paths(program, database))
            raise RunError(f"the program has no node {path!r}{hint}")
        if depth < len(parts) - 1:
            behavior = database.behaviors.get(node.behavior or "")
            if behavior is None or behavior.body is None:
                raise RunError(f"node {'/'.join(parts[: depth + 1])} holds no nodes")
            frames.append(Frame(behavior.body, "/".join(parts[: depth + 1]) + "/", behavior))
    assert node is not None
    if node.primitive is None:
        raise RunError(f"node {path} is a {node.kind}, not a primitive; train one of its nodes")
    return primitive_class(node.primitive)(training_for(program, path, frames))


def train_node(
    program: Program, database: BehaviorDatabase, path: str, demonstration: str | os.PathLike[str]
) -> Training:
    """Teach the primitive at ``path`` outside a run; the program keeps the new training."""
    instance = find_primitive(program, database, path)
    training = instance.teach(Path(demonstration), program.workspace, key=path)
    program.training[path] = training
    return training
