"""The run's stack: one frame per body being run (the program, a nested behavior, a plan).

A frame knows where its body sits in the program (``prefix``: node paths inside node ``pp1``
start with ``pp1/``; inside a plan made for node ``pour``, with ``pour@plan/``), which node runs
now, and the body's blackboard (``values``: ``"node.port"`` -> the output's value).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field
from typing import Any

from repertoire.programs.database import Behavior
from repertoire.programs.graph import Edge, Graph, Node


@dataclass
class Frame:
    """One body being run: its graph, where it sits in the program, and its blackboard."""

    graph: Graph
    prefix: str  # node path prefix, "" for the program, "pp1/" inside node pp1
    behavior: Behavior | None = None  # whose body this is (None: the program or a plan)
    inputs: dict[str, Any] = field(default_factory=dict)  # the body's own input values
    node: str | None = None  # the node being run
    attempts: int = 0
    values: dict[str, Any] = field(default_factory=dict)  # "node.port" -> value
    started: float = 0.0  # [s] when the current node started
    planned: set[str] = field(default_factory=set)  # nodes whose preconditions were planned for
    replanned: set[str] = field(default_factory=set)
    plan: list[tuple[str, tuple[str, ...]]] | None = None  # a plan frame's steps
    purpose: str = "body"  # body | plan | replan

    @property
    def path(self) -> str:
        return f"{self.prefix}{self.node}" if self.node else self.prefix.rstrip("/")


def plan_graph(steps: list[tuple[str, tuple[str, ...]]]) -> Graph:
    """A plan as a body: one behavior node per step, in a success chain."""
    ids = [f"{i + 1}-{name}" for i, (name, _) in enumerate(steps)]
    nodes = {
        node_id: Node(node_id, behavior=name, args=args)
        for node_id, (name, args) in zip(ids, steps)
    }
    edges = [Edge(a, b) for a, b in itertools.pairwise(ids)]
    return Graph(ids[0], nodes, edges)
