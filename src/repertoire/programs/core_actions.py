"""Primitives every robot has: waiting, and negating a decision."""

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


#: the primitives this module adds to the registry
BUILTINS: tuple[type[ActionPrimitive], ...] = (Wait, Not)
