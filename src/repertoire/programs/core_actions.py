"""Primitives every robot has: waiting, negating a decision, picking the better of two scores."""

from __future__ import annotations

from typing import ClassVar

from repertoire.programs.actions import ActionPrimitive, Status, Step, Tick
from repertoire.programs.ports import Port


class Wait(ActionPrimitive):
    """Hold still for a number of seconds."""

    name: ClassVar[str] = "WAIT"
    inputs: ClassVar[tuple[Port, ...]] = (
        Port("seconds", "Number", "how long to wait [s]", required=False, default="1.0"),
    )

    def run(self, tick: Tick) -> Step:
        seconds = float(tick.inputs.get("seconds", 1.0))
        if tick.elapsed + 1e-9 >= seconds:
            return Step(Status.SUCCESS)
        return Step(Status.RUNNING)


class Not(ActionPrimitive):
    """The opposite of a decision: true becomes false and false becomes true."""

    name: ClassVar[str] = "NOT"
    inputs: ClassVar[tuple[Port, ...]] = (Port("value", "Bool", "the decision to negate"),)
    outputs: ClassVar[tuple[Port, ...]] = (Port("result", "Bool", "not value"),)

    def run(self, tick: Tick) -> Step:
        return Step(Status.SUCCESS, outputs={"result": not bool(tick.inputs["value"])})


class MostSimilar(ActionPrimitive):
    """Which of two labelled scores is higher ("the most similar training image wins").

    Ties go to the first label; ``margin`` is how clear the decision was (a - b).
    """

    name: ClassVar[str] = "MOST_SIMILAR"
    inputs: ClassVar[tuple[Port, ...]] = (
        Port("a", "Number", "the first score (a similarity)"),
        Port("b", "Number", "the second score"),
        Port("label_a", "Text", "what the first score stands for", required=False, default="a"),
        Port("label_b", "Text", "what the second score stands for", required=False, default="b"),
    )
    outputs: ClassVar[tuple[Port, ...]] = (
        Port("label", "Text", "the label of the higher score"),
        Port("first", "Bool", "whether the first score won"),
        Port("margin", "Number", "a - b"),
    )

    def run(self, tick: Tick) -> Step:
        a, b = float(tick.inputs["a"]), float(tick.inputs["b"])
        first = a >= b
        label = str(tick.inputs.get("label_a", "a") if first else tick.inputs.get("label_b", "b"))
        return Step(Status.SUCCESS, outputs={"label": label, "first": first, "margin": a - b})


#: the primitives this module adds to the registry
BUILTINS: tuple[type[ActionPrimitive], ...] = (Wait, Not, MostSimilar)
